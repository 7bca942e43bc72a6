# expect: 2 :5:1: YAML syntax error
# a tab used for indentation
base: ../../configs/paper.yaml
control:
	kp: 1
