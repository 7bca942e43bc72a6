# expect: 2 base: cycle of bases:
# names base_cycle_b.yaml, which names this file
base: base_cycle_b.yaml
