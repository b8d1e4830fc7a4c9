"""The scenes as a terminal shows them: a table of all, the details of one.

:func:`scene_table` is ``pdegran scenes``: a heading per model and one line per scene
(name, figure, what it shows, grid); :func:`scene_details` is ``pdegran scenes NAME``:
the description, the parameters by the names ``--set`` takes, the expected result,
the trackers and the command that reproduces the scene. No line is longer than
:data:`WIDTH`.

>>> print("\\n".join(scene_details(get_scene("squares"))))  # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import math
import shlex
import textwrap
from typing import TYPE_CHECKING, Any

from .base import SceneBase
from .registry import registered_scenes

if TYPE_CHECKING:
    from collections.abc import Iterable

WIDTH = 100
"""int: the most columns a line of a listing takes"""
SHOWS_WIDTH = 50
"""int: the most characters of :attr:`~pdegran.scenes.SceneBase.shows` that the table
of the scenes has room for (longer ones are shortened)"""
NAME_WIDTH = 20
"""int: the column of the names; a longer name has a line of its own"""
FIGURE_WIDTH = 10
"""int: the column of the figures; longer ones are shortened"""
INDENT = "  "
"""str: the indent of the lines below a heading"""
GAP = "  "
"""str: what separates the columns"""
RESULT_FIELDS = frozenset({"structure"})
"""frozenset: the fields of a model's scenes that belong to the expected result"""
BASE_FIELDS = frozenset(f.name for f in dataclasses.fields(SceneBase))
"""frozenset: the fields every scene has (the rest are its model's parameters)"""


def length_text(value: float) -> str:
    """A length as a short number, or as a fraction of pi where it is one (``π/3``)."""
    for denominator in range(1, 13):
        numerator = value * denominator / math.pi
        if round(numerator) >= 1 and math.isclose(numerator, round(numerator)):
            top = "π" if round(numerator) == 1 else f"{round(numerator)}π"
            return top if denominator == 1 else f"{top}/{denominator}"
    return f"{value:g}"


def grid_text(scene: SceneBase) -> str:
    """The scene's grid, e.g. ``64²`` or ``128², dx 0.5`` (dx 1 is left out)."""
    text = f"{scene.size}²"
    return text if scene.spacing == 1 else f"{text}, dx {length_text(scene.spacing)}"


def value_text(value: Any) -> str:
    """A parameter's value, short: numbers to 6 digits, scenes by name, a dataclass
    as ``Name(field=value, ...)`` without the fields left at None."""
    if isinstance(value, SceneBase):
        return value.name
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{round(value, 10) + 0.0:.6g}"
    if isinstance(value, (tuple, list)):
        one = "," if len(value) == 1 else ""  # as Python writes a 1-tuple
        return "(" + ", ".join(value_text(v) for v in value) + one + ")"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return f"{type(value).__name__}({fields_text(value, ', ')})"
    return str(value)


def fields_text(value: Any, sep: str = " ") -> str:
    """The fields of a dataclass instance that are not None, as ``name=value``."""
    return sep.join(
        f"{f.name}={value_text(getattr(value, f.name))}"
        for f in dataclasses.fields(value)
        if getattr(value, f.name) is not None
    )


def _shorten(text: str, width: int) -> str:
    """`text` on one line of at most `width` characters (cut at a word, with …)."""
    text = " ".join(text.split())
    if len(text) <= width:
        return text
    return textwrap.shorten(text, width, placeholder=" …")


def _row(scene: SceneBase, shows_width: int) -> list[str]:
    """The table's line of one scene (two where the name is too long)."""
    figure = _shorten(scene.figure, FIGURE_WIDTH)
    shows = _shorten(scene.summary(), shows_width)
    rest = f"{figure:<{FIGURE_WIDTH}}{GAP}{shows:<{shows_width}}{GAP}{grid_text(scene)}"
    if len(scene.name) > NAME_WIDTH:
        return [INDENT + scene.name, f"{INDENT}{'':<{NAME_WIDTH}}{GAP}{rest}"]
    return [f"{INDENT}{scene.name:<{NAME_WIDTH}}{GAP}{rest}"]


def scene_table(
    scenes: Iterable[SceneBase] | None = None, *, width: int = WIDTH
) -> list[str]:
    """The lines of ``pdegran scenes``: a heading per model, a line per scene.

    Args:
        scenes (iterable of :class:`~pdegran.scenes.SceneBase`, optional): The
            scenes, in order; the registered ones by default
        width (int): The most columns of a line

    Returns:
        list of str: the lines, the models in the order of their first scene, a blank
        line between them and a last line on ``pdegran scenes NAME``
    """
    scenes = list(registered_scenes().values() if scenes is None else scenes)
    groups: dict[str, list[SceneBase]] = {}
    for scene in scenes:
        groups.setdefault(scene.model_title, []).append(scene)
    grid_width = max((len(grid_text(s)) for s in scenes), default=0)
    fixed = len(INDENT) + NAME_WIDTH + FIGURE_WIDTH + grid_width + 3 * len(GAP)
    shows_width = min(SHOWS_WIDTH, width - fixed)
    lines = []
    for title, members in groups.items():
        lines += [title] + [line for s in members for line in _row(s, shows_width)]
        lines.append("")
    lines.append("pdegran scenes NAME: the description, parameters and run command")
    return [line.rstrip() for line in lines]


def _wrapped(label: str, text: str, label_width: int, width: int) -> list[str]:
    """`text` after `label` in a column, wrapped to `width`."""
    head = f"{INDENT}{label:<{label_width}}{GAP}"
    return textwrap.wrap(
        text,
        width,
        initial_indent=head,
        subsequent_indent=" " * len(head),
        break_on_hyphens=False,
    ) or [head.rstrip()]


def scene_parameters(scene: SceneBase) -> list[tuple[str, str]]:
    """The scene's parameters by the names ``--set`` takes, with their values.

    The grid, steps and seed come first, then each condition
    (``conditions.<i>``), the model's parameters (those left at None are the
    model's defaults and left out) and the initial condition.
    """
    unit = "collisions" if scene.discrete_time else "units of time"
    items = [
        ("size", f"{scene.size} ({grid_text(scene)})"),
        ("spacing", value_text(scene.spacing)),
        ("steps", f"{scene.steps} {unit}"),
        ("seed", str(scene.seed)),
    ]
    for i, condition in enumerate(scene.conditions):
        items.append((f"conditions.{i}", fields_text(condition)))
    for f in dataclasses.fields(scene):
        value = getattr(scene, f.name)
        if f.name not in BASE_FIELDS | RESULT_FIELDS and value is not None:
            items.append((f.name, value_text(value)))
    items.append(("initial", value_text(scene.initial)))
    return items


def scene_expectation(scene: SceneBase) -> list[tuple[str, str]]:
    """The result a run of the scene ends with, as the tests check it."""
    items = [("kind", f"{scene.expected} (as classify finds the final state)")]
    if scene.grows:
        items.append(("grows", "the area the pattern covers grows over the run"))
    structure = getattr(scene, "structure", None)
    if structure is not None:
        plural = "s" if structure.count != 1 else ""
        seeds = ", ".join(str(s) for s in structure.survives)
        if tuple(structure.survives) == (0, 1, 2, 3, 4):
            seeds = "0 to 4"
        text = (
            f"{structure.count} oscillon{plural} ({structure.arrangement}) over two "
            f"consecutive steps; it stays for seeds {seeds} (of 0 to 4)"
        )
        items.append(("structure", text))
    return items


def scene_commands(scene: SceneBase) -> list[tuple[str, list[str]]]:
    """The commands that run the scene (and on its smaller grid, if it has one).

    Returns:
        list: for each command a note (empty for the scene as it is) and its parts
        (the command and each option with its value), quoted for a POSIX shell
    """
    name = shlex.quote(scene.name)
    commands = [("", [f"pdegran run {name}", f"--out {name}"])]
    if scene.quick_size is not None:
        size = scene.quick_size
        out = shlex.quote(f"{scene.name}-{size}")
        parts = [f"pdegran run {name}", f"--size {size}", f"--out {out}"]
        commands.append((f"on {size}², which still shows it:", parts))
    return commands


def _command_lines(parts: list[str], width: int) -> list[str]:
    """A command's parts on lines of at most `width` columns where each part fits,
    continued with backslashes."""
    lines = [INDENT + parts[0]]
    for part in parts[1:]:
        if len(lines[-1]) + len(part) + 3 <= width:  # room for " \\" after it
            lines[-1] += f" {part}"
        else:
            lines[-1] += " \\"
            lines.append(2 * INDENT + part)
    return lines


def _settable(scene: SceneBase, label: str) -> bool:
    """Whether ``--set`` changes the parameter `label` of :func:`scene_parameters`."""
    return label in scene.settable or label.startswith("conditions.")


def _heading(scene: SceneBase, width: int) -> list[str]:
    """The name, model, figure and grid, then the wrapped description."""
    figure = f", {scene.figure}" if scene.figure else ""
    title = f"{scene.name}: {scene.model_title}{figure}, {grid_text(scene)}"
    lines = textwrap.wrap(title, width, subsequent_indent=2 * INDENT)
    return lines + textwrap.wrap(
        scene.description, width, initial_indent=INDENT, subsequent_indent=INDENT
    )


def _tables(scene: SceneBase, width: int) -> list[str]:
    """The sections parameters and expected result, their labels in a column."""
    parameters = scene_parameters(scene)
    expected = scene_expectation(scene)
    label_width = max(len(label) for label, _ in parameters + expected)
    fixed = [label for label, _ in parameters if not _settable(scene, label)]
    changes = f"all but {', '.join(fixed)}" if fixed else "each"
    lines = []
    for title, items in [
        (f"parameters (--set NAME=VALUE changes {changes})", parameters),
        ("expected result", expected),
    ]:
        lines += ["", *textwrap.wrap(title, width)]
        for label, text in items:
            lines += _wrapped(label, text, label_width, width)
    return lines


def scene_details(scene: SceneBase, *, width: int = WIDTH) -> list[str]:
    """The lines of ``pdegran scenes NAME``.

    Args:
        scene (:class:`~pdegran.scenes.SceneBase`): The scene
        width (int): The most columns of a line (a word longer than that, such as a
            long name in a command, is not broken)

    Returns:
        list of str: a title line, the wrapped description, and the sections
        parameters, expected result, trackers and run
    """
    trackers = ["mass (its drift in summary.json)"]
    trackers += [f"{name} ({name}.json)" for name in scene.trackers]
    lines = _heading(scene, width) + _tables(scene, width) + ["", "trackers"]
    lines += textwrap.wrap(", ".join(trackers), width, initial_indent=INDENT)
    lines += ["", "run"]
    for note, parts in scene_commands(scene):
        lines += textwrap.wrap(note, width, initial_indent=f"{INDENT}# ")
        lines += _command_lines(parts, width)
    return lines


__all__ = [
    "SHOWS_WIDTH",
    "WIDTH",
    "fields_text",
    "grid_text",
    "length_text",
    "scene_commands",
    "scene_details",
    "scene_expectation",
    "scene_parameters",
    "scene_table",
    "value_text",
]
