# The documentation site: `mkdocs build --strict` writes it into out/site/ (tests/test_docs.py
# builds it and fails on any warning); `mkdocs serve` shows it while editing. The pages are
# docs/*.md, which read the same on the repository's own pages.
site_name: vffnull
site_description: Torque control of redundant arms with a virtual force field in the null space
docs_dir: docs
site_dir: out/site            # out/ is not tracked
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Mathematics: maths.md
  - Scenario files: scenario.md
  - Run outputs: summary.md
  - Python API: api.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
