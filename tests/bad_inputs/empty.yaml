# nothing but comments
# expect: empty.yaml: |is empty
