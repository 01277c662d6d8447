# The documentation site: `pip install ".[docs]" && mkdocs build --strict` (or `mkdocs serve`).
# The API, CLI and config references and the navigation are generated at build time
# (docs/gen_*.py); the examples under examples/ are executed at build time (mkdocs-gallery).
site_name: fiber
site_description: Finite-element muscle-fiber model of Meyer et al. (2010) and its reproduction pipeline
docs_dir: docs
strict: true

# the monolithic guides are being split into the pages of the site; the generator scripts and
# the griffe extension are build code, not pages
exclude_docs: |
  /model.md
  /pipeline.md
  /calibration.md
  /gen_*.py
  /griffe_rst.py
  /__pycache__/
  /examples/*.md5
  /examples/*.pickle

# warnings fail the build (strict): a link to a missing page or a missing heading anchor
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  links:
    not_found: warn
    anchors: warn

# the navigation is docs/SUMMARY.md, generated from the pages present (docs/gen_nav.py) and
# read by literate-nav, which takes it over this entry; mkdocs-gallery needs a nav to exist
nav:
  - index.md

theme:
  name: material
  # no web fonts: the site must load with no network (the browser test fails on any error)
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

plugins:
  - search
  # executed examples: plain Python files (ruff-checked, runnable with `python`), each page
  # rendered with its output and figures, and a download of the script and a notebook
  - gallery:
      examples_dirs: examples
      gallery_dirs: docs/examples
      filename_pattern: /plot_
      download_all_examples: false
      remove_config_comments: true
      show_memory: false
      show_signature: false
      # an example that raises fails the build; every build runs every example (a cached
      # page would hide what the code does now)
      abort_on_example_error: true
      run_stale_examples: true
  - gen-files:
      scripts:
        - docs/gen_api.py
        - docs/gen_cli.py
        - docs/gen_config.py
        - docs/gen_nav.py
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            # the docstrings are reST-flavoured prose (``code``, :class:`...` roles, doctest
            # blocks) without field lists; the extension turns the roles into links
            docstring_style: sphinx
            extensions:
              - docs/griffe_rst.py:RestructuredTextProse
            show_root_heading: true
            show_root_full_path: true
            heading_level: 1
            members_order: source
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            show_source: false
            merge_init_into_class: true
            filters: ["!^_"]
