# sweep_materials.yaml — the link materials of configs/materials.yaml
# compared on the paper's manipulator with the patch near the link tip
# (tip_patch.yaml).  Each row of sweep.csv has the material at the paper's
# cross-section (25 x 1.5 mm) and gains (Table III), and then, in the opt.*
# columns, the same material with its own best gains and cross-section
# (study_material_design.yaml re-optimized at that material, from the
# study's own start: materials are not chained by warm starts, so each row
# is what the study gives for that material alone, and the nine points are
# nine units of work for `mpirun`): a fair comparison, since a stiff, heavy
# link wants other gains and another section than a light one.
#
#   flexpm sweep configs/sweep_materials.yaml     # results/materials/
#   mpirun -n 2 flexpm sweep configs/sweep_materials.yaml -o results/materials2
#
# Paths are relative to this file.

sweep:
  name: materials
  system: tip_patch.yaml
  reoptimize: study_material_design.yaml

axes:
  - materials: [aluminium, aluminium_730, steel, titanium, magnesium, beryllium, cfrp_ud,
                silicon_carbide, alumina]
