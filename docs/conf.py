"""Sphinx configuration of pdegran's documentation.

Build it (warnings are errors, every cross-reference checked, no network)::

    pip install -e ".[docs]"
    python -m sphinx -W --keep-going -n -b html docs docs/_build/html
"""

from __future__ import annotations

import os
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
    ("py:.*", r"(array-like|iterable|class|mapping|generator|path-like|collection)"),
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


def setup(app):
    """Resolve references to other import paths of a documented object."""
    app.connect("missing-reference", resolve_alias(ALIASES))
