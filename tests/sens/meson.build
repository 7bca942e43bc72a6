# Sensitivities: tangents of the model terms, sensitivity right-hand sides
# and metric gradients against central differences (white-box: the
# formulations' private headers, src/sim).
sim_private_inc = include_directories('../../src/sim')
foreach t : ['tangents', 'sens_rhs', 'jacobian', 'stability', 'gradients', 'servo_sens', 'kernels']
  test('sens_' + t,
    executable('test_sens_' + t, 'test_' + t + '.c', dependencies: [flexpm_dep, dependency('cmocka')],
      include_directories: sim_private_inc),
    suite: 'sens', timeout: 300)
endforeach
