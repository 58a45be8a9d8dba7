"""Sphinx configuration: the pages of docs/ (Markdown, through MyST) and an API reference
generated from the numpy-style docstrings (autodoc + autosummary + napoleon).

Build, warnings as errors (what CI runs)::

    python -m sphinx -W -b html docs /tmp/exleaf-docs

Needs the ``docs`` extra (``pip install -e '.[docs]'``).  autodoc imports every module, the
Exudyn adapter included, so Exudyn must be installed (it is a dependency of exleaf).
"""

import sys
from pathlib import Path

# Document the tree these pages sit in, whichever exleaf the environment has installed.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import exleaf  # noqa: E402

project = "exleaf"
author = "the exleaf authors"
release = exleaf.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
templates_path = ["_templates"]

# The API pages are generated at build time into docs/api/generated (not committed).
autosummary_generate = True
autosummary_imported_members = False
# Each object is documented once, in the module that defines it (a package's re-exports in
# ``__all__`` are not documented again).
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autoclass_content = "class"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False

myst_heading_anchors = 3
# "ref.python" is only the ambiguity warning: words of a numpy-style type description (a
# field named ``name``, ``spring``, ``radius``) match attributes of several classes, and Sphinx
# then links none of them.  Missing targets are not warned about either way (nitpicky is off).
suppress_warnings = ["ref.python"]

html_theme = "alabaster"
html_title = f"exleaf {release}"
