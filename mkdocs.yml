# The manual as a site: `make docs` builds it into results/site (ignored by git), --strict, so a
# broken link or a page missing from the nav fails the build. Every page reads as plain Markdown too.
site_name: nsbench
site_description: Novelty-guided evolution strategies on MuJoCo, reproducing and testing an IJCNN 2020 paper
docs_dir: docs
site_dir: results/site
use_directory_urls: false   # the built pages open from the file system too (results/site/index.html)

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

nav:
  - Home: index.md
  - Manual:
      - Running and configuring: manual/running.md
      - Config reference: manual/config.md
      - Sweeps and launchers: manual/sweeps.md
      - Figures and the claims report: manual/figures.md
      - What the runs show, in numbers: manual/findings.md
      - The replica and its validation: manual/replica.md
      - The deceptive maze: manual/maze.md
      - The paper's conjectures: manual/conjectures.md
      - Recordings: manual/recordings.md
      - Experiment trackers: manual/trackers.md
      - Equal tuning budgets: manual/tuning.md
      - Performance and the GPU path: manual/performance.md
      - Reliability: manual/reliability.md
      - Extending nsbench: manual/extending.md
      - Installing elsewhere: manual/installing.md
  - Claims reports:
      - quick budget: REPORT_quick.md
      - long budget: REPORT_long.md
      - paper budget (confirmatory, in progress): REPORT_paper.md
  - Architecture: ARCHITECTURE.md

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
