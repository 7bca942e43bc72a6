# expect: 2 :5:12: pzt.enabled: expected true or false, got 'yes'
# YAML 1.1 yes is not a boolean here
base: ../../configs/paper.yaml
pzt:
  enabled: yes
