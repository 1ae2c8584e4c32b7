site_name: fuzzyterrain
site_description: Fuzzy elevation maps from one ground-based 3D laser scan.
docs_dir: docs
strict: true
# Generated pages are included into others (pymdownx.snippets), not built on their own.
exclude_docs: |
  generated/*.md
  hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    scheme: default
    primary: teal
hooks:
  - docs/hooks.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_submodules: true
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - The method: method.md
      - Real scans and frames: real-scans.md
      - Simulated scans: simulation.md
      - File formats and exports: formats.md
      - Examples: examples.md
      - Command line: cli.md
  - Results:
      - Reproducing the paper: reproduce.md
      - Benchmarks: benchmarks.md
  - Development:
      - Architecture: architecture.md
      - Development: development.md
  - API reference:
      - api/index.md
      - api/scan.md
      - api/simulate.md
      - api/fuzzy.md
      - api/mapping.md
      - api/export.md
      - api/evaluation.md
