# The pre-commit hook omnicert provides (https://pre-commit.com): every staged gains file is
# checked, and a commit stops unless each one is certified (exit 0).
- id: omnicert-check
  name: omnicert check
  description: Certify, refute or fail to certify the controller gains in each gains.yaml
  entry: omnicert check
  language: python
  files: gains.*\.ya?ml$
