# materials.yaml — the link material library.  `link.material: NAME` in a
# config (or --set link.material=NAME) takes the link's density,
# youngs_modulus and yield_strength from the entry NAME; the explicit link
# keys of the same file (or later --set options) override them, and
# `material: custom` takes nothing from here (README "Configs").
#
# The file is built into flexpm (src/study/meson.build): edit it, then
# rebuild.  It is checked as strictly as a config: every entry has exactly
# the four keys below, the numbers are plain decimals > 0, and the source
# names where the values come from.
#
# yield_strength is the stress limit the design problems use
# (constraints.stress without `yield`, problems/).  For the metals it is the
# 0.2 % offset tensile yield strength; for the brittle ceramics, which do
# not yield, it is the flexural strength (modulus of rupture); for the
# composite it is the 0-degree compressive strength, the lower of its two
# strengths along the fibres.  Each entry's source says which.
# The values are typical (or, where noted, minimum) handbook and datasheet
# values at room temperature, not design allowables for a particular part.
#
# Units: density [kg/m^3], youngs_modulus [Pa], yield_strength [Pa].

aluminium:
  density: 2770                 # [kg/m^3] the paper's (Table II)
  youngs_modulus: 73e9          # [Pa] the paper's 73 GPa (Table II)
  yield_strength: 276e6         # [Pa] 6061-T6 tensile yield (ASM)
  source: "Kang & Mills (2002) Table II for density and E (the paper's aluminium alloy); tensile yield of 6061-T6, 276 MPa, ASM Aerospace Specification Metals / MatWeb (which give 2700 kg/m^3 and 68.9 GPa for 6061-T6)"

aluminium_730:
  density: 2770                 # [kg/m^3] as aluminium
  youngs_modulus: 730e9         # [Pa] 10 x 73 GPa
  yield_strength: 276e6         # [Pa] as aluminium
  source: "fictitious: the paper's ten times stiffer aluminium of Fig. 4 (E = 730 GPa), with the density and 6061-T6 tensile yield of aluminium"

steel:
  density: 7850                 # [kg/m^3]
  youngs_modulus: 205e9         # [Pa]
  yield_strength: 710e6         # [Pa] tensile yield, normalized
  source: "AISI 4340 steel, normalized: tensile yield 710 MPa; ASM / MatWeb"

titanium:
  density: 4430                 # [kg/m^3]
  youngs_modulus: 113.8e9       # [Pa]
  yield_strength: 880e6         # [Pa] tensile yield, annealed
  source: "Ti-6Al-4V (Grade 5), annealed: tensile yield 880 MPa; ASM Aerospace Specification Metals / MatWeb"

magnesium:
  density: 1770                 # [kg/m^3]
  youngs_modulus: 45e9          # [Pa]
  yield_strength: 220e6         # [Pa] tensile yield, H24 sheet
  source: "AZ31B-H24 sheet: tensile yield 220 MPa (its compressive yield is lower); ASM / MatWeb"

beryllium:
  density: 1850                 # [kg/m^3]
  youngs_modulus: 303e9         # [Pa]
  yield_strength: 241e6         # [Pa] minimum tensile yield
  source: "Materion S-200F (vacuum hot-pressed beryllium) datasheet: minimum tensile yield 241 MPa (35 ksi)"

cfrp_ud:
  density: 1540                 # [kg/m^3] 0.6 x 1760 fibre + 0.4 x 1200 epoxy
  youngs_modulus: 135e9         # [Pa] 0-degree tensile modulus
  yield_strength: 1470e6        # [Pa] 0-degree compressive strength
  source: "Toray T300 datasheet (CFA-001), unidirectional T300/epoxy at 60 % fibre volume, along the fibres: modulus 135 GPa, compressive strength 1470 MPa (tensile 1860 MPa); density by the rule of mixtures"

silicon_carbide:
  density: 3100                 # [kg/m^3]
  youngs_modulus: 410e9         # [Pa]
  yield_strength: 380e6         # [Pa] flexural strength (4-point)
  source: "Saint-Gobain Hexoloy SA (sintered alpha SiC) datasheet: flexural strength 380 MPa, brittle (no yield)"

alumina:
  density: 3900                 # [kg/m^3]
  youngs_modulus: 370e9         # [Pa]
  yield_strength: 379e6         # [Pa] flexural strength
  source: "CoorsTek AD-995 (99.5 % alumina) datasheet: flexural strength 379 MPa, brittle (no yield)"
