# Model layer: assumed modes and their integrals, kinematics, Jacobians,
# energies, equations-of-motion terms and inputs (src/model).
# lapack_dep: the tests' own reference solutions call LAPACK directly.
model_test_deps = [flexpm_dep, dependency('cmocka'), lapack_dep]
foreach t : ['modes', 'kinematics', 'dynamics', 'inputs']
  exe = executable('test_model_' + t, 'test_' + t + '.c',
    dependencies: model_test_deps)
  test('model_' + t, exe, suite: 'model', timeout: 60)
endforeach
