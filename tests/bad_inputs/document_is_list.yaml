# the document is a list
# expect: document_is_list.yaml:3:1: |the document must be a mapping
- robot
- gains
