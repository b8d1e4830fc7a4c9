"""Overrides ``NAME=VALUE``: the one parser of the command line's ``--set`` and of
:meth:`~pdegran.scenes.SceneBase.with_overrides`.

An override names a field of a scene (or of a sweep), a condition field that applies
to every condition (``alpha=5``), or one field of one condition
(``conditions.<i>.<field>``, 0-based). Values are numbers where they read as one and
names otherwise (the field's own check says whether it takes a name, e.g.
``disc=area``).

>>> parse_assignment("conditions.1.alpha=6")
('conditions.1.alpha', 6)
>>> condition_key("conditions.1.alpha")
(1, 'alpha')
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Collection, Iterable

CONDITION_KEY = "conditions.<i>.<field>"
"""str: how an override names one field of one condition"""


def parse_value(text: str) -> float | int | str:
    """`text` as an int, a float or, where it is no number, the name itself.

    Args:
        text (str): The value as written (``5``, ``-3``, ``0.5``, ``1e-3``, ``area``)

    Returns:
        int, float or str: an int where `text` is a whole number written without a
        decimal point (``5``, not ``5.0``), else a float, else `text`
    """
    try:
        number = float(text)
    except ValueError:
        return text
    return int(number) if number.is_integer() and "." not in text else number


def parse_assignment(text: str) -> tuple[str, float | int | str]:
    """The key and the value of ``KEY=VALUE`` (the value as :func:`parse_value`).

    Args:
        text (str): The assignment, e.g. ``epsilon=-3`` or ``conditions.0.alpha=6``

    Returns:
        tuple: the key and the parsed value

    Raises:
        ValueError: where the key, the ``=`` or the value is missing
    """
    key, sep, value = text.partition("=")
    if not sep or not key or not value:
        msg = f"expected KEY=VALUE, not {text!r}"
        raise ValueError(msg)
    return key, parse_value(value)


def condition_key(key: str, count: int | None = None) -> tuple[int, str] | None:
    """The index and the field of a key ``conditions.<i>.<field>``.

    Args:
        key (str): The override's key
        count (int, optional): The number of conditions, which the index must be
            below; not checked where None

    Returns:
        tuple: the index and the field name, or None where `key` is not of this form

    Raises:
        ValueError: where the index is not a whole number below `count`
    """
    parts = key.split(".")
    if len(parts) != 3 or parts[0] != "conditions" or not parts[2]:
        return None
    index = parts[1]
    if not index.isdigit():
        msg = f"conditions.{index}: the index of a condition is 0, 1, 2, ..."
        raise ValueError(msg)
    if count is not None and int(index) >= count:
        msg = f"conditions.{index}: the scene has conditions 0..{count - 1}"
        raise ValueError(msg)
    return int(index), parts[2]


def unknown_parameter(
    key: str, known: Iterable[str], *, conditions: bool
) -> ValueError:
    """The error for an override of a parameter that is not there.

    Args:
        key (str): The override's key
        known (iterable of str): The names that may be set
        conditions (bool): Whether single conditions may be set
            (:data:`CONDITION_KEY`)

    Returns:
        ValueError: naming `key` and what is known, on one line
    """
    names = sorted(known) + ([CONDITION_KEY] if conditions else [])
    return ValueError(f"Unknown parameter {key!r}; known: {', '.join(names)}")


def split_overrides(
    overrides: Iterable[tuple[str, Any]], settable: Collection[str]
) -> tuple[dict[str, Any], tuple[dict[str, Any], ...]]:
    """The settings and the per-condition fields among `overrides`.

    Conditions are numbered by their indices: ``conditions.2.epsilon=3`` alone gives
    three, the first two setting nothing. The condition fields are not checked here
    (the model that builds the conditions does).

    Args:
        overrides (iterable): ``(key, value)`` pairs, later ones winning
        settable (collection of str): The keys that are settings

    Returns:
        tuple: the settings (a dict) and one dict of fields per condition (empty where
        no condition is set)

    Raises:
        ValueError: for a key that is neither a setting nor ``conditions.<i>.<field>``
    """
    settings: dict[str, Any] = {}
    fields: dict[int, dict[str, Any]] = {}
    for key, value in overrides:
        target = condition_key(key)
        if target is not None:
            fields.setdefault(target[0], {})[target[1]] = value
        elif key in settable:
            settings[key] = value
        else:
            raise unknown_parameter(key, settable, conditions=True)
    count = max(fields, default=-1) + 1
    return settings, tuple(fields.get(i, {}) for i in range(count))


__all__ = [
    "CONDITION_KEY",
    "condition_key",
    "parse_assignment",
    "parse_value",
    "split_overrides",
    "unknown_parameter",
]
