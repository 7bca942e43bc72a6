# paper_unsaturated.yaml — the paper's manipulator (PZT at the paper's
# patch, where mode 3 violates Eq. 34) with the voltage NOT clamped: for
# k_f above a few hundred V s/m the L-type loop pumps mode 3 until a slider
# leaves its rail, so the simulation fails (exit 1).  The failing region
# for test_faults.sh.
base: ../../configs/paper.yaml

pzt:
  saturate: false
