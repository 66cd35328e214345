"""Sphinx configuration of mvrank's documentation site (MyST markdown and MyST-NB notebooks).

    pip install -e '.[docs]' && sphinx-build -W --keep-going -n -b html docs build/site

The generated pages (the ledger from ledger.json, the command-line reference from the parser, the API reference,
the committed notebooks) are written into docs/_generated/ by tools/site_pages.py before each build.
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tools")]

import site_pages  # noqa: E402

site_pages.generate(ROOT / "docs" / "_generated")

project = "mvrank"
author = "the mvrank authors"
copyright = "2026, the mvrank authors"
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.mathjax"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "ledger/ledger.md", "ideals/ideals.md", "ideals/five-views/*.md", "ideals/six-views/*.md", "ideals/six-views-degree-2/ideals.md", "ideals/six-views-points-degree-2/*.md", "claims.md", "testruns", "**/README.md"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "off"          # the committed outputs are rendered; the tests execute the notebooks
nb_output_stderr = "remove"
autodoc_member_order = "bysource"
autodoc_default_options = {"undoc-members": True}
# types of other libraries in signatures (no intersphinx: the build needs no network)
nitpick_ignore_regex = [(r"py:.*", r"(numpy|np|sympy|sp|mpmath|pathlib|random|flint|pycolmap|matplotlib|collections|"
                         r"typing|argparse|concurrent|multiprocessing|dataclasses|enum|fractions|io|json)(\..*)?")]
html_theme = "furo"
html_title = "mvrank"
# MathJax from the project's own copy where tools/fetch_mathjax.sh has put one (CI, the browser test: no CDN there)
_STATIC = ROOT / "build" / "static"
html_static_path = [str(_STATIC)] if (_STATIC / "mathjax" / "tex-chtml.js").exists() else []
if html_static_path:
    mathjax_path = "mathjax/tex-chtml.js"

