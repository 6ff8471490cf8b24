site_name: hexa_sym
site_description: Symbolic model, generated-C evaluator and multi-objective design optimisation of the 6-RUS Hexa parallel robot
repo_name: hexa_sym
docs_dir: docs
strict: true

theme:
  name: material
  font: false            # no web fonts: nothing is fetched at build time, and the pages load none
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow

# The build is offline: the hooks render the CLI reference from argparse and serve the study figures.
hooks:
  - docs/hooks/build_hooks.py

exclude_docs: |
  hooks/
  figures/*.py

validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

markdown_extensions:
  - toc:
      permalink: true
  - attr_list
  - admonition
  - tables
  - footnotes
  - md_in_html
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.arithmatex:
      generic: true

# MathJax renders the equations in the reader's browser (loaded when a page is viewed, not at build time).
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/hooks/griffe_rst_roles.py:RstRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            filters: ["!^_"]

nav:
  - Home: index.md
  - Installation: installation.md
  - Units and conventions: units.md
  - Tutorial: tutorial.md
  - Robots:
      - The Hexa robot: robots/hexa.md
      - The Gough–Stewart platform: robots/gough-stewart.md
  - Problem suite: problems.md
  - Architecture and adding a robot: architecture.md
  - Task workspaces with orientation: workspaces.md
  - Interpretation decisions: decisions.md
  - Optimisers:
      - optimisers/index.md
      - Bees Algorithm: optimisers/bees-algorithm.md
      - ε-constraint reference: optimisers/eps-constraint.md
      - Benchmark: optimisers/benchmark.md
  - Design explorer: explorer.md
  - Compiled evaluator: evaluator.md
  - Scale-out on Dask: distributed.md
  - C API: c-api.md
  - Command line: cli.md
  - Pictures and MuJoCo export: export.md
  - Paper study: paper-study.md
  - API reference: api.md
