"""The one parser of overrides: ``KEY=VALUE``, ``conditions.<i>.<field>``."""

from __future__ import annotations

import re

import pytest

from pdegran.scenes import get_scene
from pdegran.scenes.overrides import (
    condition_key,
    parse_assignment,
    parse_value,
    split_overrides,
    unknown_parameter,
)


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("5", 5),
        ("-3", -3),
        ("5.0", 5.0),
        ("0.5", 0.5),
        ("1e-3", 0.001),
        ("2e3", 2000),  # a whole number, as for steps=2e3
        ("area", "area"),
        ("float32", "float32"),
    ],
)
def test_values_are_numbers_or_names(text, value):
    """Whole numbers without a point are ints, other numbers floats, the rest names."""
    parsed = parse_value(text)
    assert parsed == value
    assert type(parsed) is type(value)


def test_assignments():
    """KEY=VALUE splits at the first '='; key, '=' and value are needed."""
    assert parse_assignment("epsilon=-3") == ("epsilon", -3)
    assert parse_assignment("conditions.1.alpha=6") == ("conditions.1.alpha", 6)
    for text in ("alpha", "=3", "alpha=", ""):
        with pytest.raises(ValueError, match="expected KEY=VALUE"):
            parse_assignment(text)


def test_condition_keys():
    """conditions.<i>.<field> gives index and field; other keys None."""
    assert condition_key("conditions.1.alpha") == (1, "alpha")
    assert condition_key("conditions.0.r", count=1) == (0, "r")
    for key in ("alpha", "conditions.1", "conditions.1.", "a.1.b", "conditions.1.a.b"):
        assert condition_key(key) is None
    with pytest.raises(ValueError, match="index of a condition"):
        condition_key("conditions.x.alpha")
    with pytest.raises(ValueError, match=r"conditions 0\.\.1"):
        condition_key("conditions.2.alpha", count=2)


def test_split_overrides_for_a_sweep():
    """Settings and per-condition fields; conditions up to the highest index."""
    settings, conditions = split_overrides(
        [("radius", 4), ("conditions.2.epsilon", 3), ("radius", 5)], {"radius", "c"}
    )
    assert settings == {"radius": 5}
    assert conditions == ({}, {}, {"epsilon": 3})
    assert split_overrides([], {"radius"}) == ({}, ())
    with pytest.raises(ValueError, match=r"'foo'; known: c, radius, conditions\.<i>"):
        split_overrides([("foo", 1)], {"radius", "c"})


def test_scenes_refuse_with_the_same_message():
    """Scenes name the unknown key and what they know, as the sweep does."""
    scene = get_scene("ta-stripes")  # no conditions: none may be set
    expected = str(unknown_parameter("foo", scene.settable, conditions=False))
    assert expected.startswith("Unknown parameter 'foo'; known: alpha, b, beta, dt")
    assert "conditions.<i>" not in expected
    with pytest.raises(ValueError, match=re.escape(expected)):
        scene.with_overrides(foo=1)
    with pytest.raises(ValueError, match=r"Unknown parameter 'conditions\.0\.r'"):
        scene.with_overrides(**{"conditions.0.r": 1})
    with pytest.raises(ValueError, match=r"alpha, c, .*conditions\.<i>\.<field>"):
        get_scene("hexagons").with_overrides(**{"conditions.0.foo": 1})
