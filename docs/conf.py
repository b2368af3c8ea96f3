"""Sphinx configuration of beamjump's documentation: the user guide (Markdown, docs/guide),
the gallery (docs/examples, executed at every build) and the API reference (numpydoc
docstrings). CI builds it with warnings as errors (.ci/run)."""
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

import cases  # noqa: E402
from compare import validation  # noqa: E402

# The validation page, generated from the reports' metrics.json when they are there (beamjump
# report --all writes reports/); otherwise a page that says how to make it. Never typed by hand.
_REPORTS = Path(os.environ.get("BEAMJUMP_REPORTS", ROOT / "reports"))
_PAGE = Path(__file__).parent / "validation.md"
if list(_REPORTS.glob("*/metrics.json")):
    validation.write(_REPORTS, _PAGE)
else:
    _PAGE.write_text(f"# {validation.TITLE}\n\nThis page is generated from the validation reports' "
                     "`metrics.json`. Run `beamjump report --all` (it writes `reports/`), then build the site "
                     "again; `reports/validation.md` is the same page.\n")

# The benchmarks page, made from the records benchmarks/record.py keeps (benchmarks/results).
_RECORDS = ROOT / "benchmarks" / "results"
_BENCH_PAGE = Path(__file__).parent / "benchmarks.md"
if list(_RECORDS.glob("*.txt")):
    validation.write_benchmarks(_RECORDS, _BENCH_PAGE)
else:
    _BENCH_PAGE.write_text(f"# {validation.BENCHMARKS_TITLE}\n\nThis page is made from the records of "
                           "`python benchmarks/record.py NAME`; none are kept in this checkout.\n")

project = "beamjump"
author = "the beamjump developers"
release = version = cases.__version__
extensions = ["myst_parser", "numpydoc", "sphinx.ext.autodoc", "sphinx.ext.autosummary",
              "sphinx_gallery.gen_gallery"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "examples/*", "guide/index.md", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip", "gallery/*.json"]
html_theme = "pydata_sphinx_theme"
html_title = f"beamjump {release}"
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2}
myst_heading_anchors = 3
numpydoc_show_class_members = False
# Every public function and method of the reference documents each parameter and what it
# returns; the dataclasses of the vocabulary document their fields as Attributes (their
# constructors take exactly those). Methods are held to it where the reference lists them
# (the method contract's and the prepared solver's); the others are not rendered.
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "RT01"}
numpydoc_validation_exclude = {r"^cases\.(Case|Beam|Segment|Load|Damping|Run|RunResult|EnvelopeResult)$",
                               r"^analytic\.modal\.ModeSet$", r"^analytic\.diagonal\.DiagonalForm$",
                               r"\.__init__$"}  # a dataclass's: its Attributes
autodoc_default_options = {"members": False}
autosummary_generate = True
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
}
