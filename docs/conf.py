"""Sphinx configuration of pdegran's documentation.

Build it (warnings are errors, every cross-reference checked, no network)::

    pip install -e ".[docs]"
    python -m sphinx -W --keep-going -n -b html docs docs/_build/html
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS))  # _apidoc.py, _gallery.py

os.environ.setdefault("MPLBACKEND", "agg")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # 2 shared cores: one thread each

from _apidoc import _modules, build, resolve_alias, shadowed  # noqa: E402

import pdegran  # noqa: E402

project = "pdegran"
author = "the pdegran developers"
copyright = "2025-2026, the pdegran developers"
release = pdegran.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "examples_gallery/*.ipynb"]
templates_path = ["_templates"]
nitpicky = True

# --- MyST: the README, the changelog and the studies' READMEs are CommonMark/GFM
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # "[text](page.md#a-heading)" links resolve

# --- API reference
autosummary_generate = True
autosummary_imported_members = False
DOCUMENTED, ALIASES = build("pdegran")  # each object once, where users import it
autosummary_context = {
    "documented": DOCUMENTED,
    "shadowed": shadowed(_modules("pdegran")),
}
autodoc_default_options = {"show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented_params"
autodoc_inherit_docstrings = False  # py-pde's docstrings hold references to its docs
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False

# No intersphinx: these machines reach no documentation hosts and the repository keeps
# no inventories, so names of other packages cannot resolve. They are listed here by
# pattern; every name inside pdegran must resolve.
nitpick_ignore_regex = [
    # py-pde: grids, fields, PDEs, solvers, trackers, storages
    ("py:.*", r"pde(\..*)?"),
    # NumPy, SciPy, matplotlib, numba, Dask, h5py, tqdm, ffmpeg-python
    ("py:.*", r"(numpy|np|scipy|matplotlib|mpl|numba|dask|distributed)(\..*)?"),
    ("py:.*", r"(h5py|tqdm|ffmpeg|imageio_ffmpeg)(\..*)?"),
    # the standard library (no inventory of Python's docs either)
    (
        "py:.*",
        r"(pathlib|collections|typing|argparse|enum|dataclasses|abc|json)(\..*)?",
    ),
    ("py:.*", r"(os|io|subprocess|contextlib|concurrent|importlib|logging)(\..*)?"),
    (
        "py:.*",
        r"(Path|Callable|Iterator|Iterable|Sequence|Mapping|Any|IO|TextIO|BinaryIO)",
    ),
    ("py:.*", r"(ClassVar|Literal|TypeAlias|Self|NamedTuple|Generator|Enum)"),
    ("py:.*", r"(DeprecationWarning|RuntimeError|ValueError|TypeError|KeyError)"),
    ("py:.*", r"(OSError|FileNotFoundError|KeyboardInterrupt|SystemExit|Exception)"),
    ("py:.*", r"(bool|int|float|str|bytes|dict|list|tuple|set|frozenset|type|object)"),
    ("py:.*", r"(None|callable|sequence|optional|array|array_like|function|round)"),
    ("py:.*", r"(array-like|iterable|class|mapping|generators?|path-like|collection)"),
    # attributes that py-pde's base classes define (SolverBase.info)
    ("py:attr", r"info"),
    # type aliases of third-party packages as they appear in signatures
    ("py:.*", r"(ArrayLike|DTypeLike|NDArray|InterruptData|TrackerCollectionDataType)"),
    ("py:.*", r"(FieldBase|ScalarField|FieldCollection|CartesianGrid|GridBase)"),
    ("py:.*", r"(PDEBase|SolverBase|TrackerBase|StorageBase|FileStorage|Controller)"),
    ("py:.*", r"(Client|LocalCluster|Future|Figure|Axes|Generator|Interrupts)"),
]

# --- the examples gallery, built from examples/ (each section has a README.txt)
sphinx_gallery_conf = {
    "examples_dirs": [str(ROOT / "examples")],
    "gallery_dirs": ["examples_gallery"],
    # every script runs (about 35 s in all on two cores) except the four models'
    # comparison, shown but not run: it takes minutes (it compiles the
    # order-parameter model several times and runs Swift-Hohenberg in NumPy);
    # scripts that make movies or run long (movie*.py, *_slow.py) are left out
    "filename_pattern": r"/(?!four_models)[^/]+\.py$",
    "ignore_pattern": r"(__init__|movie[^/]*|[^/]*_slow)\.py$",
    "image_scrapers": ("matplotlib", "_gallery.png_scraper"),
    "reset_modules": ("matplotlib", "_gallery.reset_example_dir"),
    "reset_modules_order": "both",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "capture_repr": (),
    "matplotlib_animations": False,
}

# --- HTML
html_theme = "furo"
html_title = f"pdegran {release}"
html_static_path: list[str] = []
html_show_sourcelink = True

# --- results pages: each study's README.md (studies/<name>/) where it exists
STUDIES = ROOT / "studies"
STUDY_PAGES = {
    "results/phase_diagram": "phase_diagram",
    "results/speed_accuracy": "speed_accuracy",
    "results/stability_map": "stability_map",
    "results/float32_drift": "float32_drift",
    "results/oscillon_search": "oscillon_search",
    "results/walls": "walls",
    "results/period4": "period4",
    "results/kinks": "kinks",
    "results/ensembles": "ensembles",
}


LINK = re.compile(r"(!?\[[^\]]*\])\(([^)\s]+)\)")
"""a Markdown link or image: ``[text](target)``, ``![alt](target)``"""


def _study_link(study: str, match: re.Match) -> str:
    """A link of a study's README, as the results page that shows it needs it."""
    label, target = match.groups()
    if re.match(r"[a-z]+:|#|/", target):  # a URL, an anchor or an absolute path
        return match.group(0)
    path, _, anchor = target.partition("#")
    file = (STUDIES / study / path).resolve()
    anchor = f"#{anchor}" if anchor else ""
    pages = {STUDIES / name / "README.md": page for page, name in STUDY_PAGES.items()}
    if file in pages:  # another study: its results page
        return f"{label}(/{pages[file]}.md{anchor})"
    if file.suffix == ".md" and file.is_relative_to(DOCS):  # a page of these docs
        return f"{label}(/{file.relative_to(DOCS).with_suffix('.md')}{anchor})"
    relative = os.path.relpath(file, DOCS / "results")
    if label.startswith("!"):  # an image, copied into the site
        return f"{label}({relative})"
    if file.is_file() and file.suffix != ".md":  # a result file: a download
        return f"{label}(path:{relative})"
    return match.group(0)


def include_study(app, docname, source):
    """Show a study's own README.md as its results page, once the study has one.

    The README is written for a code host, with links relative to its folder; they
    are rewritten for the page: images and result files (downloads) by their path,
    other studies and pages of these docs as references.
    """
    study = STUDY_PAGES.get(docname)
    readme = STUDIES / study / "README.md" if study else None
    if readme is None or not readme.exists():
        return
    text = readme.read_text(encoding="utf-8")
    source[0] = LINK.sub(lambda match: _study_link(study, match), text)


def studies_outdated(app, env, added, changed, removed):
    """Read the study pages again in every build (their READMEs may have appeared)."""
    return [name for name in STUDY_PAGES if name in env.found_docs]


def setup(app):
    """Resolve references to other import paths of a documented object; show the
    studies' READMEs as their results pages."""
    app.connect("missing-reference", resolve_alias(ALIASES))
    app.connect("source-read", include_study)
    app.connect("env-get-outdated", studies_outdated)
