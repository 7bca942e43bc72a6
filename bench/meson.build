# Benchmarks (not tests): build/bench/bench_sim, or meson test --benchmark.
bench_sim = executable('bench_sim', 'bench_sim.c', dependencies: flexpm_dep)
benchmark('sim', bench_sim, args: ['1'], timeout: 600)
bench_sens = executable('bench_sens', 'bench_sens.c', dependencies: flexpm_dep)
benchmark('sens', bench_sens, args: ['1'], timeout: 600)
bench_optimize = executable('bench_optimize', 'bench_optimize.c', dependencies: flexpm_dep)
benchmark('optimize', bench_optimize, args: [meson.project_source_root()], timeout: 600)
bench_servo = executable('bench_servo', 'bench_servo.c', dependencies: flexpm_dep)
benchmark('servo', bench_servo, args: [meson.project_source_root(), '1'], timeout: 600)
# The integrator tolerance's convergence study (not a timing): build/bench/tolerance .
tolerance = executable('tolerance', 'tolerance.c', dependencies: flexpm_dep)
