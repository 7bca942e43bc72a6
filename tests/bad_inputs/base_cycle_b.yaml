# expect: 2 base: cycle of bases:
# names base_cycle_a.yaml, which names this file
base: base_cycle_a.yaml
