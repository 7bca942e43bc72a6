# Physics checks of docs/model.md §6 (energy, constraints, formulations,
# frequencies, limits), run on the library from C.
cmocka_dep = dependency('cmocka')
foreach t : ['energy', 'formulations', 'modes', 'limits', 'servo', 'sample_thread', 'restart_jacobian']
  test('physics_' + t,
    executable('test_' + t, 'test_' + t + '.c', dependencies: [flexpm_dep, cmocka_dep, lapack_dep], # LAPACK: test_modes' references
      include_directories: include_directories('../../src/sim')),
    suite: 'physics', timeout: 300)
endforeach
