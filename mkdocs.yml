site_name: omnicert
site_description: >-
  Stability certificates for the passivity-based (ETEDPOF) trajectory-tracking controller of a
  three-wheel omnidirectional robot.
repo_name: omnicert
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
    - navigation.top
    - toc.follow
  palette:
    - scheme: default

# Strict mode turns every warning into an error; these make broken links and missing anchors
# warnings in the first place (MkDocs 1.6 validation).
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

exclude_docs: |
  hooks.py
  griffe_roles.py

hooks:
  - docs/hooks.py

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial: tutorial.md
  - Input (gains.yaml): input.md
  - Verdicts and JSON: verdicts.md
  - What the paper gets wrong: paper-errata.md
  - Methods:
      - Closed forms: methods/closed-forms.md
      - Common-P LMI: methods/common-lmi.md
      - Periodic P(t): methods/periodic.md
      - Floquet cross-check: methods/floquet.md
      - Simulation: methods/simulation.md
      - Robust accuracy: methods/robust.md
  - How-to guides:
      - Gate gain files in CI: howto/ci.md
      - pre-commit hook: howto/pre-commit.md
      - Design-space sweeps: howto/sweeps.md
      - From a notebook: howto/notebook.md
      - Tune gains: howto/tune.md
  - Trust:
      - Threat model: threat-model.md
      - Input limits: input-limits.md
  - API reference: api.md

markdown_extensions:
  - attr_list
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
  # Maths: $...$ and $$...$$ in LaTeX, typeset by MathJax in the browser (mkdocs-material's
  # "Math" setup; docs/javascripts/mathjax.js configures it).
  - pymdownx.arithmatex:
      generic: true

extra_javascript:
  - javascripts/mathjax.js
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/griffe_roles.py
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
