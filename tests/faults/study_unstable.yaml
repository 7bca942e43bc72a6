# study_unstable.yaml — the PZT placement study (problems/pzt_placement.yaml)
# on paper_unsaturated.yaml: without voltage saturation a placement where
# mode 3 is unstable makes the move fail, and the placements near the
# optimum border on that region (at 130/180 mm mode 3 is unstable).  The
# optimizer, given with --set optimizer.algorithm=..., must take failed
# evaluations as infeasible points, never see a NaN, and end at a design
# that runs (test_faults.sh).
study:
  name: unstable_placement
  system: paper_unsaturated.yaml
  problem: ../../problems/pzt_placement.yaml

optimizer:
  algorithm: LN_COBYLA
  xtol_rel: 1e-3
  max_evals: 60
