"""Reading back what a sweep wrote, for the sweep tests."""

from __future__ import annotations

import csv


def files(out) -> dict[str, bytes]:
    """Every file of a sweep directory by its relative path."""
    return {
        str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()
    }


def table(out, name: str) -> list[dict[str, str]]:
    """The rows of a CSV table of a sweep."""
    with open(out / name) as f:
        return list(csv.DictReader(f))
