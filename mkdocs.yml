site_name: smc_offboard
site_description: Cascade sliding-mode flight controller for quadrotors, offboard over MAVLink, with a pure-Python SITL mock
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
nav:
  - Home: index.md
  - Guides:
      - Real vehicles: guides/real-vehicles.md
      - Companion computer: guides/companion-computer.md
      - Links and signing: guides/links-and-signing.md
      - Watch: guides/watch.md
      - Rerun: guides/rerun.md
      - Campaigns: guides/campaigns.md
      - Python API and pytest: guides/python-api.md
      - Onboard C: guides/onboard-c.md
      - Adding a controller: guides/adding-a-controller.md
  - Results:
      - The paper's experiment: results/paper.md
      - Comparisons: results/comparisons.md
      - Tuning: results/tuning.md
      - Faults: results/faults.md
      - Speed: results/speed.md
      - Mock against SITL: results/mock-vs-sitl.md
  - Reference:
      - CLI: reference/cli.md
      - Configuration: reference/configuration.md
      - Commands in depth: reference/commands.md
  - Contributing: contributing.md
validation:
  links:
    anchors: warn
