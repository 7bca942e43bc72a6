# expect: 2 :5:13: link.material: expected one of the materials in configs/materials.yaml (aluminium, aluminium_730,
# a material that the built-in library (configs/materials.yaml) does not have
base: ../../configs/paper.yaml
link:
  material: unobtainium
