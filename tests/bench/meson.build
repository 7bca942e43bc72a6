# The benchmark scripts parse (bash -n): they are run by hand, not by the
# suite, so a quoting slip would otherwise show only to the next person who
# measures (an apostrophe in bench_speed.sh's awk program did, 2026-12-25).
foreach s : ['bench_parallel.sh', 'bench_robust.sh', 'bench_speed.sh', 'bench_sweep.sh']
  test('parse_' + s.split('.')[0], find_program('bash'),
    args: ['-n', meson.project_source_root() / 'bench' / s],
    suite: 'bench')
endforeach
