# Sensitivities: tangents of the model terms, sensitivity right-hand sides
# and metric gradients against central differences.
foreach t : ['tangents', 'sens_rhs', 'stability', 'gradients']
  test('sens_' + t,
    executable('test_sens_' + t, 'test_' + t + '.c', dependencies: [flexpm_dep, dependency('cmocka')]),
    suite: 'sens', timeout: 300)
endforeach
