# tip_patch.yaml — the paper's manipulator (paper.yaml) with the PZT patch
# slid toward the link tip, a1 = 145 mm, a2 = 195 mm (the same 50 mm patch,
# xi 0.725 ... 0.975).  There, in the verified model, the L-type feedback
# damps every modelled mode: `flexpm modes configs/tip_patch.yaml` gives a
# smallest closed-loop damping ratio of 0.15 at k_f = 1500, where the
# paper's placement makes mode 3 unstable (-0.40).  The placement matters
# to a few mm: at a1 = 130 mm, a2 = 180 mm mode 3 is unstable again.
# The system of the gains and cross-section studies, which keep the patch
# where it is.
base: paper.yaml

pzt:
  a1: 0.145                                # [m] patch start from B_i
  a2: 0.195                                # [m] patch end from B_i (50 mm patch, Table II)
