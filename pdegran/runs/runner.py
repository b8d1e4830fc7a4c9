"""Run a scene and write what a researcher looks at: data, figures, summary, movie."""

from __future__ import annotations

import dataclasses
import logging
from typing import TYPE_CHECKING, Any

import pde
from pde.trackers.base import TrackerBase

from .._version import __version__
from ..analysis import classify
from ..core.budget import WriteBudget
from ..core.io import json_native
from ..core.storage import DurableFileStorage
from ..ffmpeg import matplotlib_ffmpeg
from ..plotting import movie, perspective, shadowgraph
from ..trackers import PhaseSnapshotTracker, TrackedSeries
from ..trackers.checkpoint import CheckpointTracker, check_resumable
from .directory import RunDirectory

if TYPE_CHECKING:
    from pathlib import Path

    from ..scenes import SceneBase

_logger = logging.getLogger(__name__)

MOVIE_FRAMES = 100
"""int: about how many frames a movie of one phase has"""
STORED_FRAMES = 50
"""int: about how many frames the HDF5 trajectory keeps (and checkpoints are saved)"""
WRITE_SHARE = 0.1
"""float: largest share of a run's time spent writing frames, and again checkpoints:
writes wait until the run has computed ten times as long as the last one took, so a
killed run loses about that much computing, which ``--resume`` redoes"""
TRAJECTORY = "trajectory.h5"
"""str: the file of the stored frames"""
MOVIE = "movie.mp4"
"""str: the file of the movie of one phase"""
USER_INTERRUPT = "User interrupted simulation"
"""str: py-pde's stop reason after Ctrl-C"""


def run_scene(
    scene: SceneBase,
    out_dir: str | Path,
    *,
    make_movie: bool = False,
    progress: bool = True,
    resume: bool = False,
    overwrite: bool = False,
    write_share: float | None = WRITE_SHARE,
) -> dict[str, Any]:
    """Run `scene` and write its results into `out_dir`.

    Writes ``run.json`` (the settings), ``trajectory.h5`` (a
    :class:`~pdegran.DurableFileStorage`, read it with :class:`~pde.FileStorage`),
    ``shadowgraph.png`` and ``perspective.png`` of both phases of the pattern (the last
    two states of a map model, +Re psi and -Re psi of the final state of the
    order-parameter model), ``NAME.json`` with the series of each tracker the scene
    names (e.g. ``mobility.json``), with `make_movie` ``movie.mp4`` of the final phase,
    and last ``summary.json`` (parameters, classification of each phase, mass drift,
    Case-2 fraction, runtime). Until the run finishes, ``checkpoint/`` holds what it
    needs to continue exactly after it was killed (`resume`). Bad input leaves nothing
    behind (a directory created for the run is removed again), and a directory that
    holds a run is refused unless `resume` or `overwrite` is given: nothing is
    overwritten by accident.

    Args:
        scene (:class:`~pdegran.scenes.SceneBase`): The scene, overrides applied
        out_dir (str or :class:`~pathlib.Path`): Output directory (created)
        make_movie (bool): Whether to write a movie (needs ffmpeg, found up front)
        progress (bool): Whether to show a progress bar
        resume (bool): Continue the unfinished run in `out_dir` from its checkpoint
            (its settings must be the same); a finished one is left as it is, and
            where nothing was saved yet the run starts
        overwrite (bool): Replace the results of an earlier run in `out_dir`
        write_share (float): Largest share of the run's time spent writing frames,
            and again checkpoints (:data:`WRITE_SHARE`); None writes each frame and
            checkpoint when it comes

    Returns:
        dict: the summary that ``summary.json`` holds

    Raises:
        ValueError: for bad input, an output directory that holds a run (without
            `resume` or `overwrite`) or cannot be written, or a resumed run with other
            settings
        DirectoryBusyError: if another live process writes into `out_dir` (a
            :class:`ValueError`)
        OSError: if a write fails during the run (a full disk, a file-size limit),
            naming the file; what was complete before stays complete, and `resume`
            continues once there is room
        KeyboardInterrupt: if the run was interrupted (continue it with `resume`)
    """
    if resume and overwrite:
        msg = "Give either resume or overwrite, not both"
        raise ValueError(msg)
    WriteBudget(write_share)  # checked before anything is written
    if make_movie:
        matplotlib_ffmpeg()
    run_dir = RunDirectory(
        out_dir,
        settings=_settings(scene, make_movie=make_movie),
        files=_files(scene, make_movie=make_movie),
    )
    with run_dir.locked():  # one writer at a time
        return _run(
            scene,
            run_dir,
            make_movie=make_movie,
            progress=progress,
            resume=resume,
            overwrite=overwrite,
            write_share=write_share,
        )


def _run(
    scene: SceneBase,
    run_dir: RunDirectory,
    *,
    make_movie: bool,
    progress: bool,
    resume: bool,
    write_share: float | None,
    overwrite: bool,
) -> dict[str, Any]:
    """:func:`run_scene` in its locked directory."""
    status = run_dir.status(resume=resume, overwrite=overwrite)
    if status == "complete":
        run_dir.clean_up()
        return run_dir.summary()

    with run_dir.creating():  # undone if the checks fail: bad input writes nothing
        run = _SceneRun(scene, run_dir, make_movie=make_movie, write_share=write_share)
        saved = run.checkpoint.resume() if status == "resume" else None
        if saved is None:
            (state, eq), t_start = scene.create(), 0
        else:  # the initial state is not made again (it may be another run's end)
            state, eq, t_start = saved.state, scene.make_equation(), saved.t
        scene.check(state, eq)  # validates grid, state and parameters
    if saved is None:
        run_dir.start()

    trackers = run.trackers + (["progress"] if progress else [])
    _, info = eq.solve(
        state,
        t_range=(t_start, scene.steps),
        tracker=trackers,
        ret_info=True,
        **scene.solve_arguments(),
    )
    runtime = run.checkpoint.runtime  # of the simulation, earlier sessions included
    if info["controller"]["stop_reason"] == USER_INTERRUPT:
        msg = f"Interrupted at t={info['controller']['t_final']:g}"
        raise KeyboardInterrupt(msg)
    summary = run.write_results(eq, info, runtime=runtime)
    run_dir.finish(summary)
    _logger.info("Wrote results of scene %s to %s", scene.name, run_dir.path)
    return summary


class _SceneRun:
    """The trackers of a scene run, and the results written from them."""

    def __init__(
        self,
        scene: SceneBase,
        run_dir: RunDirectory,
        *,
        make_movie: bool,
        write_share: float | None,
    ):
        self.scene, self.run_dir = scene, run_dir
        steps = scene.steps
        interval = max(1, steps // STORED_FRAMES)
        # file storages start afresh unless the checkpoint resumes them
        trajectory = DurableFileStorage(
            run_dir.path / TRAJECTORY, write_mode="truncate", max_overhead=write_share
        )
        # a map's phases are its last two states, a continuous model's the final one
        last = max(steps - 1, 0) if scene.discrete_time else steps
        self.last_pair = PhaseSnapshotTracker(pde.FixedInterrupts([last]))
        self.mass = scene.mass_tracker(interval)
        saved = [trajectory.tracker(interval), self.last_pair, self.mass]
        self.frames = None  # both phases, in memory (saved by the checkpoint)
        if make_movie:
            self.frames = PhaseSnapshotTracker(max(2, steps // MOVIE_FRAMES))
            saved.append(self.frames)
        # the scene's own trackers (by name); their series go to NAME.json
        self.extra = [TrackerBase.from_data(name) for name in scene.trackers]
        self.unsaved = []  # trackers a checkpoint cannot restore: no checkpoints then
        for tracker in self.extra:
            try:
                check_resumable(tracker)
            except ValueError as err:
                self.unsaved.append(tracker)
                _logger.warning("This run cannot be resumed: %s", err)
        self.checkpoint = CheckpointTracker(
            run_dir.checkpoint,
            saved + [t for t in self.extra if t not in self.unsaved],
            interrupts=[] if self.unsaved else interval,
            max_overhead=write_share,
        )

    @property
    def trackers(self) -> list:
        """list: the trackers to pass to ``solve``"""
        return self.checkpoint.trackers + self.unsaved

    def write_results(
        self, eq, info: dict[str, Any], *, runtime: float
    ) -> dict[str, Any]:
        """Write figures, movie and tracker series; return the summary."""
        scene, out = self.scene, self.run_dir.path
        # the last two states, in time order: both phases of an f/2 pattern
        pair = sorted(
            (
                (stored.times[-1], stored[-1])
                for stored in self.last_pair.storages
                if len(stored)
            ),
            key=lambda item: item[0],
        )
        fields = [f for _, f in pair]
        titles = [_phase_title(eq, t, f, scene) for t, f in pair]
        inside = _container(eq, fields[0]) if fields else None
        pictures = {"titles": titles, "inside": inside}
        shadowgraph(fields, filename=out / "shadowgraph.png", **pictures)
        perspective(fields, filename=out / "perspective.png", **pictures)
        if self.frames is not None:
            phase = scene.steps % 2 if scene.discrete_time else 0
            movie(self.frames.storages[phase], out / MOVIE, inside=inside)
        for tracker in self.extra:
            if isinstance(tracker, TrackedSeries):
                tracker.to_file(out / f"{tracker.name}.json")
        return {
            "scene": scene.name,
            "description": scene.description,
            "steps": scene.steps,
            "size": scene.size,
            "spacing": scene.spacing,
            "seed": scene.seed,
            "model": eq.parameters,
            "phases": [
                {
                    "t": t,
                    "after": _previous_condition(eq, t, scene),
                    **_classification(f, inside),
                }
                for t, f in pair
            ],
            "expected": scene.expected,
            "mass_drift": float(abs(self.mass.data["drift"]).max()),
            "case2_fraction": info["solver"].get("case2_fraction"),
            "runtime_s": runtime,
            # py-pde's split of this session's time: the steps against the trackers
            "profiler": {
                key: info["controller"]["profiler"].get(key)
                for key in ("solver", "tracker")
            },
            "stop_reason": info["controller"]["stop_reason"],
        }


def _settings(scene: SceneBase, *, make_movie: bool) -> dict[str, Any]:
    """What the results of a run depend on (a resumed run must have the same)."""
    return {
        "pdegran": __version__,
        "scene": {"type": type(scene).__name__, **dataclasses.asdict(scene)},
        "initial": type(scene.initial).__name__,
        "movie": make_movie,
    }


def _files(scene: SceneBase, *, make_movie: bool) -> list[str]:
    """The names of the files a run writes (besides run.json and summary.json)."""
    files = [TRAJECTORY, "shadowgraph.png", "perspective.png"]
    files += [f"{name}.json" for name in scene.trackers]
    return [*files, MOVIE] if make_movie else files


def _previous_condition(eq, t: float, scene: SceneBase) -> dict[str, float] | None:
    """The scene's condition fields of the step that produced the state at `t`."""
    if t < 1 or not scene.discrete_time:
        return None
    cond = eq.condition_at(t - 1)
    return {name: getattr(cond, name) for name in sorted(scene.condition_fields)}


def _phase_title(eq, t: float, field: pde.ScalarField, scene: SceneBase) -> str:
    """A panel title naming the time and the condition (or phase) that led to it."""
    if not scene.discrete_time:
        return f"t = {t:g}, {field.label}"
    cond = _previous_condition(eq, t, scene)
    if cond is None:
        return f"t = {t:g}"
    values = ", ".join(f"{name} = {value:g}" for name, value in cond.items())
    return f"t = {t:g}, after {values}"


def _container(eq, field: pde.ScalarField):
    """The model's container on the field's grid (None for models without one)."""
    inside = getattr(eq, "inside", None)
    return None if inside is None else inside(field.grid)


def _classification(field: pde.ScalarField, inside=None) -> dict[str, Any]:
    """The verdict of :func:`~pdegran.analysis.classify` (inside the container, if
    any) as JSON-native values."""
    result = classify(field, inside=inside)
    values = dataclasses.asdict(result) | {"phase": result.phase}
    return {key: json_native(value) for key, value in values.items()}
