"""The listing of the scenes: the table of all, the details of one, their widths."""

from __future__ import annotations

import dataclasses
import math

import pytest

import pdegran
from pdegran.scenes import (
    FinalStateOf,
    GranularScene,
    NoisyFlat,
    get_scene,
    registered_scenes,
)
from pdegran.scenes.listing import (
    SHOWS_WIDTH,
    WIDTH,
    grid_text,
    length_text,
    scene_details,
    scene_parameters,
    scene_table,
    value_text,
)

USER_SCENE = GranularScene(
    name="a-users-scene-with-a-rather-long-name",
    description=(
        "a user's scene: nothing is shown, but the description is long enough to "
        "need wrapping onto several lines, which the details do within the width"
    ),
    conditions=(pdegran.Condition(alpha=1, epsilon=0, radius=4),),
    figure="a very long figure name",
    steps=5,
    size=32,
    spacing=2 * math.pi / 3,
    initial=FinalStateOf(get_scene("squares"), steps=4),
)


@pytest.mark.parametrize("name", sorted(registered_scenes()))
def test_every_scene_says_in_a_few_words_what_it_shows(name):
    """Each registered scene has a summary that the table shows whole."""
    scene = get_scene(name)
    assert 0 < len(scene.shows) <= SHOWS_WIDTH
    assert scene.summary() == scene.shows
    assert scene.model_title != "other models"


def test_summary_without_shows_is_the_first_clause_of_the_description():
    """A scene without `shows` is summarised by its description up to ':' or ';'."""
    assert USER_SCENE.summary() == "a user's scene"


def test_table_fits_long_names_and_summaries():
    """A name longer than its column gets a line of its own; long texts are cut at a
    word with an ellipsis; no line is longer than the width."""
    scene = dataclasses.replace(USER_SCENE, shows="word " * 30, size=1024)
    lines = scene_table([get_scene("squares"), scene], width=WIDTH)
    assert max(len(line) for line in lines) <= WIDTH
    assert lines[0] == "Ko-Jeong-Moon map"
    assert lines[1].split()[0] == "squares"
    assert lines[2] == f"  {scene.name}"
    assert lines[3].endswith("1024², dx 2π/3")
    assert "a very …" in lines[3]
    assert "word word … " in lines[3]
    assert lines[-1].startswith("pdegran scenes NAME")


def test_details_of_a_users_scene_fit_the_width():
    """Title and description are wrapped, condition fields that are None left out, a
    source scene is named, not printed whole, and a command too long for a line is
    continued with a backslash."""
    lines = scene_details(USER_SCENE, width=60)
    assert max(len(line) for line in lines) <= 60
    text = " ".join(" ".join(lines).split())
    name = USER_SCENE.name
    assert text.startswith(f"{name}: Ko-Jeong-Moon map, a very long figure name, 32²")
    assert USER_SCENE.description in text
    assert "conditions.0 alpha=1 epsilon=0 radius=4 " in text
    assert "initial FinalStateOf(source=squares, steps=4)" in text
    assert "spacing 2.0944 " in text
    run = lines[lines.index("run") + 1 :]
    assert run == [f"  pdegran run {name} \\", f"    --out {name}"]
    quick = dataclasses.replace(USER_SCENE, name="mine", quick_size=16)
    assert scene_details(quick)[-3:] == [
        "  pdegran run mine --out mine",
        "  # on 16², which still shows it:",
        "  pdegran run mine --size 16 --out mine-16",
    ]


def test_details_name_the_parameters_as_overrides_take_them():
    """Each printed parameter but the fixed ones is a key of ``--set``; a scene with
    its own values again is the same scene."""
    for scene in registered_scenes().values():
        for label, _ in scene_parameters(scene):
            if label in scene.settable:
                value = getattr(scene, label)
                assert scene.with_overrides(**{label: value}) == scene
            elif label.startswith("conditions."):
                condition = scene.conditions[int(label.split(".")[1])]
                for field in scene.condition_fields:
                    value = getattr(condition, field)
                    assert scene.with_overrides(**{f"{label}.{field}": value}) == scene
            else:
                assert label in {"initial", "solver", "backend"}


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (1.0, "1"),
        (0.5, "0.5"),
        (math.pi / 3, "π/3"),
        (2 * math.pi / 3, "2π/3"),
        (math.pi, "π"),
        (0.7, "0.7"),
    ],
)
def test_lengths_are_short(value, text):
    """Spacings print as numbers, or as fractions of pi where they are one."""
    assert length_text(value) == text


def test_grids_and_values():
    """Grids as N² with dx unless it is 1; values short, None fields left out."""
    assert grid_text(get_scene("squares")) == "64²"
    assert grid_text(get_scene("ccm-stripes")) == "128², dx 0.5"
    assert grid_text(get_scene("ta-stripes")) == "36², dx π/3"
    assert value_text(NoisyFlat()) == "NoisyFlat(mean=10, noise=0.001)"
    assert value_text(-4.999999999999997) == "-5"
    assert value_text(6.123233995736766e-16) == "0"
    assert value_text(((0.0, 1.0), (2, 3))) == "((0, 1), (2, 3))"
    assert value_text(((0.0, 0.0),)) == "((0, 0),)"
    assert value_text(FinalStateOf("tetramer")) == "FinalStateOf(source=tetramer)"
