"""Property test (Hypothesis) of the command line: ``pdegran run`` with random
``--set`` names and values on the scenes of every model ends with status 0 or with
status 2 and one line, never a traceback."""

from __future__ import annotations

import contextlib
import io
import itertools

from hypothesis import event, given, settings
from hypothesis import strategies as st

from pdegran.cli import main
from pdegran.scenes import get_scene, registered_scenes

# one scene of each model (by its name's prefix), the smallest grids that fit
SCENES = ["squares", "hexagons", "ccm-stripes", "ta-squares"]
VALUES = [
    "",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e-308",
    "5e-324",
    "-0",
    "0",
    "-1",
    "1",
    "2",
    "3.5",
    "12",
    "1e6",
    "area",
    "lattice",
    "float32",
    "euler",
    "text",
    "1,2",
    "[1, 2]",
    "=",
    "é",
]


def names(scene_name: str) -> st.SearchStrategy[str]:
    """The scene's settable names, its conditions' fields (also of one condition),
    and text."""
    scene = get_scene(scene_name)
    known = sorted(scene.settable | scene.condition_fields)
    one = [f"conditions.{i}.{n}" for i in (0, 1, 5) for n in scene.condition_fields]
    junk = st.text(st.characters(codec="utf-8", exclude_characters="\0"), max_size=8)
    return st.one_of(
        *(st.sampled_from(sorted(keys)) for keys in (known, one) if keys), junk
    )


@st.composite
def command_lines(draw) -> list[str]:
    """``pdegran run SCENE --steps 2 --size 24 --set NAME=VALUE ...``."""
    scene = draw(st.sampled_from(SCENES))
    value = st.one_of(st.sampled_from(VALUES), st.floats().map(repr))
    sets = draw(st.lists(st.tuples(names(scene), value), min_size=1, max_size=3))
    argv = ["run", scene, "--steps", "2", "--size", "24", "--no-progress"]
    for name, text in sets:
        argv += ["--set", f"{name}={text}"]
    return argv


counter = itertools.count()


@settings(max_examples=max(10, settings().max_examples // 3))
@given(argv=command_lines())
def test_any_set_ends_with_status_0_or_one_line(tmp_path, argv):
    """Status 0, or status 2 with one line on stderr that starts 'pdegran: error'
    (exit codes of argparse included); anything else (a traceback) fails."""
    out = tmp_path / f"run-{next(counter)}"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = main([*argv, "--out", str(out)])
        except SystemExit as stop:
            status = stop.code
    lines = err.getvalue().strip().splitlines()
    event(f"{argv[1]}: status {status}")
    assert status in (0, 2), err.getvalue()
    if status == 2:
        assert len(lines) == 1, err.getvalue()
        assert lines[0].startswith("pdegran"), lines[0]


def test_every_model_has_a_scene_here():
    """The fuzzed scenes cover every model of the registry."""
    models = {type(get_scene(name).make_equation()) for name in SCENES}
    every = {type(get_scene(name).make_equation()) for name in registered_scenes()}
    assert models == every
