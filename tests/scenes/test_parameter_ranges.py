"""The table of valid parameter ranges in the docs is what the validation enforces:
its rows are built here from the bounds in the code, and each bound is tried on both
sides through the overrides that ``pdegran run --set`` uses."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from pdegran.scenes import get_scene

PAGE = Path(__file__).parents[2] / "docs" / "guide" / "robustness.md"
SCENES = ["squares", "ccm-stripes", "ta-squares"]
"""list: a scene of each model"""
NAMED = {"disc", "dtype", "diffusion_method", "walls", "container"}
"""set: parameters that take names (listed below the table)"""


def range_text(bounds: dict | None, *, integer_minimum: int | None = None) -> str:
    """The range as the table writes it."""
    if integer_minimum is not None:
        return f"integer >= {integer_minimum}"
    if not bounds or bounds.get("minimum") is None:
        return "finite"
    minimum = bounds["minimum"]
    shown = int(minimum) if float(minimum).is_integer() else minimum
    return f"{'>' if bounds.get('strict') else '>='} {shown}"


def code_rows() -> dict[tuple[str, str], tuple[str, str]]:
    """(model, parameter) -> (range, override key), from the code's bounds."""
    rows = {}
    for name in SCENES:
        scene = get_scene(name)
        model = scene.model_title
        for field in sorted(scene.settable - NAMED):
            if field in scene.integer_fields:
                text = range_text(None, integer_minimum=0 if field == "seed" else 1)
            else:
                text = range_text(scene.field_bounds.get(field))
            rows[model, f"`{field}`"] = (text, field)
        if scene.conditions:
            bounds = type(scene.conditions[0]).bounds
            for field in sorted(bounds):
                key = f"`{field}` (each condition)"
                rows[model, key] = (range_text(bounds[field]), f"conditions.0.{field}")
    return rows


def page_rows() -> dict[tuple[str, str], str]:
    """(model, parameter) -> range, from the table in the docs."""
    text = PAGE.read_text().split("tests/scenes/test_parameter_ranges.py -->", 1)[1]
    rows = {}
    for line in text.splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0] not in ("model", "---"):
            rows[cells[0], cells[1]] = cells[2]
        elif rows and not line.startswith("|"):
            break
    return rows


def test_the_table_is_built_from_the_code():
    """Every row of the docs' table is the code's bound, and every bound has its row
    (on a mismatch, the message holds the rows the code gives)."""
    expected = {key: text for key, (text, _) in code_rows().items()}
    table = "\n".join(f"| {m} | {p} | {r} |" for (m, p), r in sorted(expected.items()))
    assert page_rows() == expected, f"the table should read:\n{table}"


def _sides(text: str) -> tuple[list, list]:
    """Values inside and outside a range as the table writes it."""
    if text == "finite":
        return [0.0, -1e300, 1e300], [math.nan, math.inf, "text"]
    found = re.fullmatch(r"(integer )?(>=?) (\S+)", text)
    integer, relation, bound = found.group(1), found.group(2), float(found.group(3))
    if integer:
        return [int(bound), int(bound) + 7], [int(bound) - 1, bound + 0.5, "text"]
    inside, outside = [bound + 1e-9, bound + 1e6], [bound - 1e-9, math.nan, "x"]
    (inside if relation == ">=" else outside).append(bound)
    return inside, outside


@pytest.mark.parametrize(("model", "parameter"), sorted(code_rows()))
def test_each_bound_is_enforced(model, parameter):
    """Values inside the range are taken, values outside refused naming the
    parameter."""
    text, key = code_rows()[model, parameter]
    scene = get_scene(next(n for n in SCENES if get_scene(n).model_title == model))
    inside, outside = _sides(text)
    for value in inside:
        scene.with_overrides(**{key: value})
    name = key.rsplit(".", 1)[-1]
    for value in outside:
        with pytest.raises(ValueError, match=name):
            scene.with_overrides(**{key: value})
