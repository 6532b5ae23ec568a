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

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: true

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline   # MathJax served from _static: math renders offline
  config:
    # widgets are live in a kernel only; the static page shows the PNG that the
    # explorer puts beside its widget view (and no widget script is loaded)
    nb_mime_priority_overrides: [["html", "application/vnd.jupyter.widget-view+json", null]]
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
