# `make docs`: mkdocs build --strict (every warning an error). Offline: no web font
# (theme.font: false), no plugin that fetches anything; search is Material's built-in one.
site_name: quad-trajectory
site_description: Puls & Hein (IROS 2010) 3D trajectory control for quadrocopters - a MAVLink vehicle simulator and a ground station
docs_dir: docs
site_dir: site
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            show_root_heading: false
            show_root_toc_entry: false
            show_source: false
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Ground station:
      - The gcs command: gcs.md
      - gcs tui: tui.md
      - CLI reference: cli.md
  - File formats: formats.md
  - The vehicle:
      - vehicle-sim: vehicle.md
      - Manual control: px4-manual-control.md
      - Paper reproduction: paper.md
  - Sweeps and tuning: sweeps.md
  - Python API: api.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md
  - Tests: tests.md
