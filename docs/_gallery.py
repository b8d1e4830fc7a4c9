"""The gallery's helpers: show the PNG files an example writes, leave no files behind.

The examples save their figures (``squares.png``, ...) into the working directory, as
a user running them would see them, and close them. sphinx-gallery runs each example
in its source folder; :class:`PNGScraper` moves every PNG file a code block wrote from
there into the gallery, and :func:`reset_example_dir` removes what else the example
wrote (``run.h5``), so the source tree stays as it was.
"""

from __future__ import annotations

from pathlib import Path

from sphinx_gallery.scrapers import figure_rst

_BEFORE: dict[str, set[Path]] = {}
"""dict: the files of each example's folder before it ran"""


def _folder(src_file: str) -> Path:
    return Path(src_file).resolve().parent


class PNGScraper:
    """Put the PNG files that a code block wrote into the gallery, in name order."""

    def __repr__(self) -> str:
        return "PNGScraper"  # sphinx-gallery caches its configuration by repr

    def __call__(self, block, block_vars, gallery_conf) -> str:
        folder = _folder(block_vars["src_file"])
        before = _BEFORE.get(str(folder), set())
        images = []
        for png in sorted(folder.glob("*.png")):
            if png in before:
                continue
            target = Path(next(block_vars["image_path_iterator"]))
            png.replace(target)
            images.append(str(target))
        return figure_rst(images, gallery_conf["src_dir"])


png_scraper = PNGScraper()
"""PNGScraper: the instance the configuration names (by name, so Sphinx can cache it)"""


def reset_example_dir(gallery_conf, fname, when=None) -> None:
    """Before an example: note its folder's files; after it: remove the new ones."""
    if fname is None:  # entering a folder of examples
        return
    folder = _folder(fname) if Path(fname).is_absolute() else None
    if folder is None:  # sphinx-gallery passes the file name without its folder
        examples = Path(gallery_conf["src_dir"], gallery_conf["examples_dirs"][0])
        matches = sorted(examples.resolve().glob(f"*/{Path(fname).name}"))
        if not matches:
            return
        folder = matches[0].parent
    key = str(folder)
    if when == "before" or key not in _BEFORE:
        _BEFORE[key] = set(folder.iterdir())
        return
    for path in set(folder.iterdir()) - _BEFORE.pop(key):
        if path.is_file() and path.suffix not in {".py", ".txt", ".rst", ".md"}:
            path.unlink()
