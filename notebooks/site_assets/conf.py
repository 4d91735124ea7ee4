# The course site's Sphinx configuration: notebooks/build_site.py copies it next to the
# sources with site.json, which gives the version and the title.
import json as _json
from pathlib import Path as _Path

_SITE = _json.loads((_Path(__file__).parent / "site.json").read_text(encoding="utf-8"))
project = "Zhang & Huang (1985): a feedback tracking system for robots, the course"
author = "the project"
extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
myst_enable_extensions = ["dollarmath", "amsmath", "tasklist"]
nb_execution_mode = "off"                # executed once by notebooks/build_site.py
nb_output_stderr = "show"                # a warning is a fault (tests/test_notebooks.py)
html_show_copyright = False
html_theme = "classic"
html_static_path = ["_static"]
html_js_files = ["site_checks.js"]
html_css_files = ["course.css"]
templates_path = ["_templates"]
mathjax_path = "mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full"
# myst-nb marks a notebook's section tex2jax_ignore and expects the math spans to be
# processed by class (its MathJax 3 setting); the same for MathJax 2
mathjax2_config = {"messageStyle": "none", "tex2jax": {
    "processClass": "math|output_area|tex2jax_process|mathjax_process",
    "ignoreClass": "tex2jax_ignore|mathjax_ignore|document",
    "inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]]},
    # the package ships the STIX-Web fonts only (not MathJax's default TeX fonts)
    "HTML-CSS": {"availableFonts": [], "preferredFont": None, "webFont": "STIX-Web",
                 "imageFont": None}}
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
autodoc_member_order = "bysource"
suppress_warnings = ["myst.header", "mystnb.unknown_mime_type", "misc.highlighting_failure"]
exclude_patterns = ["_build"]
html_title = _SITE["title"]
html_copy_source = False
html_context = {"course_version": _SITE["version"]}
