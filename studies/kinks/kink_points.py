"""The points of the kink study: one Dask task per (alpha, eps, seed).

A point is the ``kink`` scene at another condition: straight stripes grown at
(alpha, eps) from a plane wave (its source scene, 200 collisions) cut into two domains
of opposite phase (:class:`~pdegran.scenes.KinkOf`), then run at the same condition
with the kink tracker. A point of squares is the ``kink-squares`` scene the same
way, its source a square lattice (cosines along both axes, four or five wavelengths
across the box), and the pattern classified along the run too: kinks of squares end
where the squares turn into stripes. Every task is a plain function of plain values,
which Dask workers import from this module (``run.py`` imports it by name).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from pdegran.analysis import classify
from pdegran.scenes import FinalStateOf, get_scene
from pdegran.trackers import KinkTracker, PatternTracker

LENGTH = 64
"""int: side of the kink scene's box (its fronts start at 0 and 32)"""
SPEED_LIMIT = 0.01
"""float: below this speed (cells per collision, 1 cell in 100) a front stays"""
MEET = 12.8
"""float: fronts closer than a wavelength when lost have met"""
JUMP = MEET / 2
"""float: a front that moves farther between two records is not followed on (another
front took its place)"""
LOOKS = 10
"""int: collisions between two classifications of a run of squares"""
FATES = (
    "no stripes",
    "no squares",
    "turned into stripes",
    "stay",
    "drift",
    "annihilate (met)",
    "annihilate (in place)",
    "broke up",
    "faded",
)
"""tuple: what the two kinks do (no squares: the square lattice did not grow squares
in the source; turned into stripes: the squares became stripes while the kinks were
followed)"""


def scene_at(
    alpha: float, epsilon: float, seed: int, steps: int, *, squares: int | None = None
):
    """The kink scene at (alpha, eps): its source's stripes grown there too; or the
    kink-squares scene, its square lattice of `squares` wavelengths across the box."""
    scene = get_scene("kink" if squares is None else "kink-squares")
    source = scene.initial.source.with_overrides(alpha=alpha, epsilon=epsilon)
    if squares is not None:
        lattice = dataclasses.replace(source.initial, wavelengths=squares)
        source = dataclasses.replace(source, initial=lattice)
    scene = scene.with_overrides(alpha=alpha, epsilon=epsilon, seed=seed, steps=steps)
    return dataclasses.replace(
        scene, initial=dataclasses.replace(scene.initial, source=source)
    )


def unwrap(series: list, start: tuple[float, float]) -> np.ndarray:
    """Positions of the two fronts over the records, each followed to its nearest
    position at the next record across the periodic box (NaN from the first record
    without two fronts, or where one moved farther than :data:`JUMP`)."""
    tracks = np.full((len(series), 2), np.nan)
    last = np.array(start, dtype=float)
    for n, positions in enumerate(series):
        if len(positions) != 2:
            break
        found = np.asarray(positions, dtype=float)
        step = np.empty(2)
        for i in range(2):
            near = found + LENGTH * np.round((last[i] - found) / LENGTH)
            step[i] = near[np.argmin(np.abs(near - last[i]))] - last[i]
        if n > 0 and np.abs(step).max() > JUMP:
            break
        last += step
        tracks[n] = last
    return tracks


def fate(tracks: np.ndarray, data: dict, speed: float) -> str:
    """What the kinks did over the run (see :data:`FATES`).

    Faded: the pattern's amplitude at the end is below half its first (it decayed,
    or changed: squares, bent stripes). Met: the
    fronts were less than a wavelength apart when lost. Broke up: other fronts took
    their place (the pattern's amplitude still above half its first). Annihilated in
    place: otherwise (no fronts, or the demodulation's amplitude dipped while the
    domains' stripes reconnected).
    """
    alive = ~np.isnan(tracks[:, 0])
    if alive.all():
        return "stay" if speed < SPEED_LIMIT else "drift"
    first = data["amplitude"][0]
    if data["amplitude"][-1] < first / 2:
        return "faded"
    lost = int(np.argmin(alive))
    if lost == 0:
        return "broke up"
    gap = abs(tracks[lost - 1, 1] - tracks[lost - 1, 0])
    if min(gap, LENGTH - gap) < MEET:
        return "annihilate (met)"
    if data["count"][lost] != 0 and data["amplitude"][lost] >= first / 2:
        return "broke up"
    return "annihilate (in place)"


def run_point(
    alpha: float,
    epsilon: float,
    seed: int,
    steps: int,
    every: int,
    squares: int | None = None,
):
    """Run the kink scene at (alpha, eps) and follow its two fronts.

    Args:
        alpha (float): alpha of the condition
        epsilon (float): eps of the condition
        seed (int): Noise seed of the source's layer
        steps (int): Collisions to run the kinks
        every (int): Collisions between the tracker's looks
        squares (int, optional): Kinks of squares, from a square lattice of this many
            wavelengths across the box (None: of stripes)

    Returns:
        dict: ``{"record": ...}``: the kinds of the first and the last state and the
        tracker's series (see :func:`summarize` for what they did); for squares also
        the kind and wavelength of the source's state before the cut, the kind found
        every :data:`LOOKS` collisions and the final wavelength
    """
    scene = scene_at(alpha, epsilon, seed, steps, squares=squares)
    state, eq = scene.create()
    start_kind = classify(state).kind
    tracker = KinkTracker(interrupts=every)
    trackers = [tracker]
    if squares is not None:
        trackers.append(PatternTracker(interrupts=LOOKS))
    final = eq.solve(state, t_range=steps, tracker=trackers)
    data = tracker.to_dict()
    record = {
        "alpha": alpha,
        "epsilon": epsilon,
        "seed": seed,
        "steps": steps,
        "start_kind": start_kind,
        "final_kind": classify(final).kind,
        "time": [float(t) for t in data["time"]],
        "count": [int(c) for c in data["count"]],
        "positions": [[float(x) for x in p] for p in data["positions"]],
        "widths": [[float(w) for w in ws] for ws in data["widths"]],
        "amplitude": [float(a) for a in data["amplitude"]],
    }
    if squares is not None:
        record |= _squares_record(scene, trackers[1], classify(final).wavelength)
    return {"record": record}


def _squares_record(scene, pattern: PatternTracker, final_wavelength: float) -> dict:
    """What a run of squares keeps besides the fronts: the source's own state (the
    same run as :class:`~pdegran.scenes.KinkOf` cuts), classified before the cut,
    the kinds along the run and the final wavelength."""
    source = scene.initial.source
    uncut = classify(FinalStateOf(source).make(scene.make_grid(), scene.seed))
    data = pattern.to_dict()
    return {
        "pattern": "squares",
        "wavelengths": int(source.initial.wavelengths),
        "source_kind": uncut.kind,
        "source_wavelength": _finite(uncut.wavelength),
        "kind_time": [float(t) for t in data["time"]],
        "kinds": list(data["kind"]),
        "final_wavelength": _finite(final_wavelength),
    }


def _finite(value: float) -> float | None:
    """A number for the record's JSON (None for the wavelength of a flat state)."""
    return float(value) if np.isfinite(value) else None


def summarize(record: dict) -> dict:
    """The fronts' tracks, velocities, speed, lifetime and fate from a record.

    Returns:
        dict: the record with ``tracks``, ``velocities`` (a linear fit of each
        front's position while both are followed, cells per collision; None with
        fewer than three records), ``speed`` (the mean of their magnitudes),
        ``lifetime`` (the time of the first record without them, None if they last)
        ``fate``, ``width`` (the mean of the first record's widths) and ``formed``
        (whether the source grew the pattern: the domains are of it)
    """
    if record.get("pattern") == "squares":
        return _summarize_squares(record)
    return _summarize_fronts(record) | {"formed": record["start_kind"] == "stripes"}


SUMMARY = ("tracks", "velocities", "speed", "lifetime", "fate", "width")
"""tuple: what :func:`summarize` adds to a record (with ``formed``)"""


def _summarize_squares(record: dict) -> dict:
    """:func:`summarize` for kinks of squares: the fronts followed until the first
    look that finds stripes; turned into stripes where they were still followed then
    (their lifetime: that look's time)."""
    change = next(
        (t for t, k in zip(record["kind_time"], record["kinds"], strict=True)
         if k == "stripes"),
        None,
    )  # fmt: skip
    times = record["time"]
    n = len(times) if change is None else int(np.searchsorted(times, change))
    if n:
        series = ("time", "count", "positions", "widths", "amplitude")
        summary = _summarize_fronts(record | {key: record[key][:n] for key in series})
    else:  # stripes at the first look: no record of fronts between squares
        summary = dict.fromkeys(SUMMARY) | {"tracks": np.zeros((0, 2))}
        summary["velocities"] = [None, None]
    summary = record | {key: summary[key] for key in SUMMARY}
    formed = record["source_kind"] == "squares"
    if not formed:
        summary["fate"] = "no squares"
    elif change is not None and summary["lifetime"] is None:
        summary |= {"fate": "turned into stripes", "lifetime": float(change)}
    return summary | {"formed": formed} | _last_fronts(record)


def _last_fronts(record: dict) -> dict:
    """The fronts of the last record, followed or not: ``final_fronts`` (their
    number) and ``final_gap`` (the distance of two across the periodic box)."""
    last = record["positions"][-1] if record["positions"] else []
    gap = None
    if len(last) == 2:
        gap = abs(last[1] - last[0])
        gap = float(min(gap, LENGTH - gap))
    return {"final_fronts": len(last), "final_gap": gap}


def _summarize_fronts(record: dict) -> dict:
    """The fronts' part of :func:`summarize`."""
    times = np.asarray(record["time"], dtype=float)
    tracks = unwrap(record["positions"], (0.0, LENGTH / 2))
    amplitude = np.asarray(record["amplitude"])
    faded = np.flatnonzero(amplitude < amplitude[0] / 2)
    if faded.size:  # fronts found then belong to another carrier: not followed on
        tracks[faded[0] :] = np.nan
    alive = ~np.isnan(tracks[:, 0])
    lost = None if alive.all() else int(np.argmin(alive))
    n = len(times) if lost is None else lost
    velocities = [np.nan, np.nan]
    if n >= 3:
        velocities = [float(np.polyfit(times[:n], tracks[:n, i], 1)[0]) for i in (0, 1)]
    speed = float(np.mean(np.abs(velocities)))
    if record["start_kind"] == "flat":
        kinks = "no stripes"  # the plane wave decayed in the source: nothing to cut
    else:
        kinks = fate(tracks, record, speed if n >= 3 else np.inf)
    widths = record["widths"][0] if record["count"][0] else []
    return record | {
        "tracks": tracks,
        "velocities": [None if np.isnan(v) else v for v in velocities],
        "speed": None if np.isnan(speed) else speed,
        "lifetime": None if lost is None else float(times[lost]),
        "fate": kinks,
        "width": float(np.mean(widths)) if widths else None,
    }
