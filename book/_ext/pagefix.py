"""Sphinx extension of the course book: a clean browser console on every page.

Under Jupyter Book 1.0.4 with Sphinx 7.4 the inline configuration scripts of
sphinx-thebe and sphinx-togglebutton end up twice in each page; the second copy of
``const THEBE_JS_URL = ...`` is a SyntaxError in the browser. This extension drops
exact duplicates from the page's script list (the first copy keeps its place).
The browser test (tests/test_browser.py) checks that no page logs an error.

Enabled in _config.yml:
    sphinx:
      local_extensions: {pagefix: book/_ext}
"""

from __future__ import annotations


def _key(script):
    # the same file or inline body with the same attributes (the priority may differ)
    attributes = getattr(script, "attributes", {}) or {}
    filename = getattr(script, "filename", script) or ""  # inline: None or ""
    return str(filename), tuple(sorted((k, str(v)) for k, v in attributes.items()))


def dedupe_scripts(app, pagename, templatename, context, doctree):
    """Keep the first of identical <script> entries in the page context."""
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, unique = set(), []
    for script in scripts:
        key = _key(script)
        if key not in seen:
            seen.add(key)
            unique.append(script)
    context["script_files"] = unique


def setup(app):
    app.connect("html-page-context", dedupe_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "0.1"}
