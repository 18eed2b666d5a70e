"""Sphinx configuration of the raildyn documentation site.

Build (warnings are errors, as in CI)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The theory pages are Markdown (MyST), the API reference is generated from the
NumPy docstrings (autosummary + numpydoc), and the example gallery runs the
scripts of ``examples/`` at build time (sphinx-gallery).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
# Document the source tree beside this file, not whatever raildyn is installed.
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import raildyn  # noqa: E402

project = "raildyn"
author = "raildyn developers"
copyright = "raildyn developers, Apache-2.0"
release = raildyn.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "raildyn_xref",  # docs/_ext: re-exported and short names in docstrings
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "auto_examples/*.ipynb"]
templates_path = ["_templates"]

# -- MyST ---------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# -- API reference ------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
# Submodules hidden behind a function of the same name that their package imports
# (``raildyn.railway.vehicles.wheelset_in_bogie``): autosummary would take them for
# the function; _templates/autosummary/base.rst documents them as modules.
autosummary_context = {"shadowed_modules": ["raildyn.railway.vehicles.wheelset_in_bogie"]}
autodoc_default_options: dict[str, object] = {}  # members: per module, see _templates
autodoc_typehints = "none"  # the numpydoc sections carry types and units
autodoc_member_order = "bysource"
# The existing docstrings are NumPy style but not all of them complete: render
# them, do not validate them (broken cross-references still fail the -W build).
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False

intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "numpy": ("https://numpy.org/doc/stable", None),
    "scipy": ("https://docs.scipy.org/doc/scipy", None),
    "xarray": ("https://docs.xarray.dev/en/stable", None),
    "matplotlib": ("https://matplotlib.org/stable", None),
}
# The build must not need the network: intersphinx is used only when asked for.
if not os.environ.get("RAILDYN_DOCS_INTERSPHINX"):
    intersphinx_mapping = {}

# -- Example gallery ----------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_|/five_lines\.py",
    "ignore_pattern": r"__init__\.py",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": False,
    "only_warn_on_example_error": False,
    "matplotlib_animations": False,
    # pyplot figures, and the files raildyn's own plotting functions write
    "image_scrapers": ("matplotlib", "gallery_scrapers"),
    "show_memory": False,
    "min_reported_time": 1,
}

# -- HTML ---------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"raildyn {release}"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "navbar_align": "left",
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_static_path: list[str] = []
# Every cross-reference must resolve (with -W a broken one fails the build); only
# the other libraries' objects are let through when their inventories are not loaded.
nitpicky = True
nitpick_ignore_regex: list[tuple[str, str]] = []
if not intersphinx_mapping:
    external = r"(numpy|scipy|xarray|matplotlib|collections|os|pathlib|typing|dask|distributed"
    external += r"|pydantic|rich|numba|PIL)(\..*)?"
    nitpick_ignore_regex.append((r"py:.*", external))
