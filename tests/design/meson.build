# The design problem behind flexpm optimize: objective and constraint
# gradients against central differences.
test('design', executable('test_design', 'test_design.c',
                          dependencies: [flexpm_dep, dependency('cmocka')]),
     suite: 'design', timeout: 300)
