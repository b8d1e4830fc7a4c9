"""The phase diagram of a sweep in the style of the paper's Fig. 4."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

if TYPE_CHECKING:
    import matplotlib as mpl

    from .spec import SweepSpec
    from .transitions import Transition

KIND_COLORS = {
    "flat": "#ffffff",
    "squares": "#4477aa",
    "stripes": "#ee6677",
    "hexagons": "#228833",
    "localized": "#ccbb44",
    "disordered": "#bbbbbb",
}
"""dict: the color of each pattern kind"""


def _kind_grids(
    records: list[dict[str, Any]], spec: SweepSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Kind indices per (alpha, epsilon) cell on the up and the down ramp (-1 where
    nothing ran)."""
    kinds = list(KIND_COLORS)
    shape = (len(spec.alphas), len(spec.epsilons))
    up, down = np.full(shape, -1), np.full(shape, -1)
    row = {a: j for j, a in enumerate(spec.alphas)}
    col = {e: i for i, e in enumerate(spec.epsilons)}
    for record in records:
        grid = up if record["direction"] == "up" else down
        grid[row[record["alpha"]], col[record["epsilon"]]] = kinds.index(record["kind"])
    flat = kinds.index("flat")
    for i in range(shape[1]):  # a down ramp ends at its first flat point
        ended = np.flatnonzero(down[:, i] == flat)
        if len(ended):
            down[: ended[-1], i] = flat
        # below the first pattern, a refined sweep's skipped points are flat
        onset = np.flatnonzero(up[:, i] > flat)
        below = up[: onset[0] if len(onset) else shape[0], i]
        below[below < 0] = flat
    return up, down


def _shade_band(ax, band: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    """Hatch each column's runs of cells in the hysteresis band."""
    for i in range(band.shape[1]):
        rows = np.flatnonzero(band[:, i])
        if not len(rows):
            continue
        runs = np.split(rows, np.flatnonzero(np.diff(rows) > 1) + 1)
        for run in runs:
            ax.add_patch(
                Rectangle(
                    (x[i], y[run[0]]),
                    x[i + 1] - x[i],
                    y[run[-1] + 1] - y[run[0]],
                    fill=False,
                    hatch="//",
                    edgecolor="0.35",
                    linewidth=0,
                )
            )


def _edges(values: tuple[float, ...]) -> np.ndarray:
    """Cell edges around the values (half way between neighbours)."""
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def phase_diagram(
    records: list[dict[str, Any]],
    transitions: list[Transition],
    *,
    spec: SweepSpec,
) -> mpl.figure.Figure:
    """Transition points against epsilon, regions colored by pattern (Fig. 4).

    Each epsilon's column shows the kind on the up ramp in its left half and on the
    down ramp in its right half (below the end of a down ramp, flat, and so are the
    flat up points below the onset that a refined sweep did not run); cells where
    the up ramp is flat and the down ramp patterned (the hysteresis band) are
    hatched. Closed squares mark the onset (transition from flat, at the first
    patterned alpha), open squares the extinction (transition from patterns, at the
    last patterned alpha), triangles (up ramp) and circles (down ramp) the changes of
    kind; bars span each bracket and the numbers are its alpha values. A missing side
    (no change within the range) is an arrow pointing out of the range.

    Args:
        records (list): The point records
        transitions (list): The transitions found in them
        spec (:class:`~pdegran.sweeps.SweepSpec`): The sweep's settings

    Returns:
        :class:`matplotlib.figure.Figure`: the figure
    """
    import matplotlib.pyplot as plt  # not at import: Dask workers need no pyplot

    kinds = list(KIND_COLORS)
    fig, ax = plt.subplots(figsize=(8.5, 5.5), layout="constrained")
    x, y = _edges(spec.epsilons), _edges(spec.alphas)
    halves = np.sort(np.concatenate([x, (x[1:] + x[:-1]) / 2]))
    if spec.realizations > 1:
        band, present, mixed = _draw_ensemble(ax, records, spec, halves, y)
    else:
        up, down = _kind_grids(records, spec)
        flat = kinds.index("flat")
        band = (up == flat) & (down > flat)
        cells = np.empty((len(spec.alphas), 2 * len(spec.epsilons)), dtype=int)
        cells[:, 0::2], cells[:, 1::2] = up, down
        cmap = ListedColormap(list(KIND_COLORS.values())).with_extremes(under="#f4f4f4")
        ax.pcolormesh(halves, y, cells, cmap=cmap, vmin=0, vmax=len(kinds) - 1e-9)
        present, mixed = {k for k in kinds if (cells == kinds.index(k)).any()}, False
    ax.vlines(x[1:-1], y[0], y[-1], color="0.6", lw=0.5)
    _shade_band(ax, band, x, y)
    width = np.min(np.diff(x)) if len(x) > 2 else 1.0
    styles = {
        "onset": ("s", "black", "black"),
        "extinction": ("s", "white", "black"),
        "up": ("^", "black", "black"),
        "down": ("o", "white", "black"),
    }
    for t in transitions:
        key = t.transition.split(":")[0]
        marker, face, edge = styles[key]
        shift = {"onset": -0.12, "extinction": 0.12, "up": -0.12, "down": 0.12}[
            key
        ] * width
        if spec.realizations > 1:
            _mark_half(ax, t, t.epsilon + shift, marker, face, edge, (y[0], y[-1]))
        else:
            _mark(ax, t, t.epsilon + shift, marker, face, edge)
    handles = [
        Patch(facecolor=KIND_COLORS[k], edgecolor="gray", label=k)
        for k in kinds
        if k in present
    ]
    if band.any():
        handles.append(
            Patch(facecolor="white", edgecolor="0.35", hatch="//", label="hysteresis")
        )
    if mixed:
        handles.append(
            Patch(
                facecolor="white",
                edgecolor="0.35",
                hatch="..",
                label="realizations differ\n(colors mixed by probability)",
            )
        )
    for label, (marker, face, edge) in {
        "onset (from flat)": styles["onset"],
        "extinction (from pattern)": styles["extinction"],
        "change of kind, up": styles["up"],
        "change of kind, down": styles["down"],
    }.items():
        handles.append(
            Line2D([], [], ls="", marker=marker, mfc=face, mec=edge, label=label)
        )
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1),
        fontsize="small",
        title="columns: up | down ramp",
        title_fontsize="small",
    )
    ax.set_xlabel("ε")
    ax.set_ylabel("α")  # noqa: RUF001
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    conditions = "alternating conditions, " if spec.period > 1 else ""
    ensemble = f"{spec.realizations} realizations, " if spec.realizations > 1 else ""
    ax.set_title(
        f"{conditions}R = {spec.radius:g}, D t_d = {spec.diffusion:g}, c = {spec.c:g}, "
        f"{spec.size}², {ensemble}{spec.steps} steps per point"
    )
    return fig


def _draw_ensemble(
    ax, records: list[dict[str, Any]], spec: SweepSpec, halves, y
) -> tuple[np.ndarray, set[str], bool]:
    """Draw an ensemble's cells in the colors of their kinds mixed by probability
    (a down ramp that ended counts as flat), dotted where the realizations differ.

    Returns:
        tuple: the hysteresis band (the up ramp flat and the down ramp patterned in
        more than half the realizations), the kinds present, whether any cell is mixed
    """
    from matplotlib.colors import to_rgb

    from .ensemble import ensemble_points

    shape = (len(spec.alphas), 2 * len(spec.epsilons))
    probs: dict[str, np.ndarray] = {}
    row = {a: j for j, a in enumerate(spec.alphas)}
    col = {e: i for i, e in enumerate(spec.epsilons)}
    for point in ensemble_points(records, spec):
        cell = row[point.alpha], 2 * col[point.epsilon] + (point.direction == "down")
        for kind, count in point.counts.items():
            probs.setdefault(kind, np.zeros(shape))[cell] = count / spec.realizations
    patterned = sum((p for k, p in probs.items() if k != "flat"), np.zeros(shape))
    probs["flat"] = 1 - patterned  # also where a down ramp ended
    rgb = sum(p[..., None] * np.array(to_rgb(KIND_COLORS[k])) for k, p in probs.items())
    ax.pcolormesh(halves, y, rgb)
    differ = np.max(list(probs.values()), axis=0) < 1 - 1e-12
    for i, j in zip(*np.nonzero(differ.T), strict=True):
        ax.add_patch(
            Rectangle(
                (halves[i], y[j]),
                halves[i + 1] - halves[i],
                y[j + 1] - y[j],
                fill=False,
                hatch="..",
                edgecolor="0.35",
                linewidth=0,
            )
        )
    band = (probs["flat"][:, 0::2] >= 0.5) & (patterned[:, 1::2] > 0.5)
    present = {k for k, p in probs.items() if (p > 0).any()}
    return band, present, bool(differ.any())


def _mark_half(
    ax, t, x: float, marker: str, face: str, edge: str, ends: tuple[float, float]
) -> None:
    """An ensemble's transition: its marker where the probability crosses one
    half, a bar over the interval (dotted to the range's end where a side is open);
    none where it does not cross within the range."""
    if t.alpha_half is None:
        return
    for side, end in ((t.alpha_half_low, ends[0]), (t.alpha_half_high, ends[1])):
        if side is None:  # open: dotted to the end of the range
            ax.plot([x, x], [t.alpha_half, end], color=edge, lw=0.6, ls=":")
        else:
            ax.plot([x, x], [t.alpha_half, side], color=edge, lw=1)
    ax.plot(x, t.alpha_half, marker=marker, mfc=face, mec=edge, ms=6, ls="")
    ax.annotate(
        f"{t.alpha_half:.3g}",
        (x, t.alpha_half),
        xytext=(4, 0),
        textcoords="offset points",
        fontsize="x-small",
        va="center",
    )


def _mark(ax, t: Transition, x: float, marker: str, face: str, edge: str) -> None:
    """One transition: its marker at the patterned side, a bar over its bracket."""
    low, high = t.alpha_low, t.alpha_high
    if low is not None and high is not None:
        change = ":" in t.transition  # a change of kind: at the bracket's middle
        at = (low + high) / 2 if change else high  # else at the patterned side
        ax.plot([x, x], [low, high], color=edge, lw=1)
        ax.plot(x, at, marker=marker, mfc=face, mec=edge, ms=6, ls="")
        label = f"{low:g}-{high:g}" if change else f"{high:g}"
        ax.annotate(
            label,
            (x, at),
            xytext=(4, 0),
            textcoords="offset points",
            fontsize="x-small",
            va="center",
        )
        return
    # one side missing: the change lies beyond the range, past the known side
    known = high if low is None else low
    outward = -1 if low is None else 1
    ax.plot(x, known, marker=marker, mfc=face, mec=edge, ms=6, ls="", alpha=0.6)
    ax.annotate(
        "",
        (x, known),
        xytext=(0, 18 * outward),
        textcoords="offset points",
        arrowprops={"arrowstyle": "<-", "color": edge},
    )
    ax.annotate(
        f"{'<' if outward < 0 else '>'}{known:g}",
        (x, known),
        xytext=(4, 9 * outward),
        textcoords="offset points",
        fontsize="x-small",
        va="center",
    )
