# expect: 2 does_not_exist.yaml': No such file or directory
# a base file that does not exist
base: does_not_exist.yaml
