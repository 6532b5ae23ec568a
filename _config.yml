# Jupyter Book 1 configuration of the robodyn course.
title: "Robot dynamics by Lagrange–Euler"
author: "The robodyn course team"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [".venv/*", "_build/*", ".pytest_cache/*", ".ruff_cache/*", "**.ipynb_checkpoints", "README.md", "lectures/README.md", "src/*", "tests/*", "tools/*"]

# The notebooks are committed with their outputs (nbval checks that they are
# exactly what a fresh run produces), so the book renders them as they are.
execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions: [amsmath, dollarmath, colon_fence, deflist]

# References: cite with {cite:t}`spong2020` or {cite:p}`spong2020`; book/references.md lists them.
bibtex_bibfiles: ["book/references.bib"]

# INSTRUCTOR: set this to the public repository that holds the course. The
# Binder and Colab launch buttons and the repository button point to it (they are
# links only; nothing is loaded from there when a page opens).
repository:
  url: https://github.com/robodyn-course/robodyn   # placeholder: the instructor sets it
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: classic
  binderhub_url: "https://mybinder.org"
  colab_url: "https://colab.research.google.com"
  thebe: false

html:
  use_repository_button: true
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: true   # each lecture page offers its .ipynb (and the page as .md/.pdf)

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline   # MathJax served from _static: math renders offline
  local_extensions:
    solutions: book/_ext      # cells tagged `solution` folded behind "Show solution"
    pagefix: book/_ext        # drops duplicated inline scripts (a console error otherwise)
  config:
    html_static_path: ["book/_static"]
    html_css_files: ["robodyn.css"]   # long formulas and outputs scroll on their own
    # widgets are live in a kernel only; the static page shows the PNG that the
    # explorer puts beside its widget view (and no widget script is loaded)
    nb_mime_priority_overrides: [["html", "application/vnd.jupyter.widget-view+json", null]]
    html_show_copyright: false
    # light by default: the figures are drawn on white (and an empty mode is a console error)
    html_context: {default_mode: light}
    suppress_warnings: ["mystnb.unknown_mime_type"]
    bibtex_reference_style: author_year
    # equations are numbered page by page, (1), (2), ... in each lecture: every label
    # is a lecture's own (l01-..., lec04-...), so no reference crosses a page
    math_numfig: false
    numfig: true
