"""Command line: ``pdegran scenes``, ``pdegran run SCENE ...`` and ``pdegran sweep``,
thin over the API."""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import sys
from typing import TYPE_CHECKING, NoReturn

from .core.io import WriteError
from .scenes import get_scene
from .scenes.listing import scene_details, scene_table
from .scenes.overrides import parse_assignment, split_overrides

if TYPE_CHECKING:
    from collections.abc import Sequence

EPILOG = """\
parameters (--set KEY=VALUE, repeatable):
  alpha=5, epsilon=-3       every condition of the scene
  conditions.1.alpha=5      one condition (0-based index)
  conditions.1.radius=4     one condition's own R (also diffusion, c)
  radius=6 diffusion=3.65 c=0.7 steps=200 size=64 spacing=1 seed=3   the scene's
  disc=area diffusion_method=euler diffusion_steps=16 dtype=float32   how the map is
                            computed (granular scenes; docs/guide/accuracy.md)
  walls=box container=circle   walls (periodic, box, channel) and a container
                            (circle, none) of a granular scene (docs/guide/walls.md)
  r=1.4 beta=4              coupled map (ccm-*): every condition's r, the filter's beta
  gamma=2.8 omega=3 alpha=0.2 rho0=0.5 dt=0.05   order-parameter model (ta-*)
negative values work as written: --set epsilon=-3
--steps counts collisions of a map model and units of time of the order-parameter
model (which py-pde's solver integrates in steps of dt)

examples:
  pdegran scenes
  pdegran scenes hexagons   # description, parameters, expected result, command
  pdegran run squares --out out/squares
  pdegran run hexagons --steps 400 --size 96 --set conditions.0.alpha=6 --movie
  pdegran run hexagons --steps 4000 --out out/hex --resume   # after a kill

an output directory that holds a run is refused unless --resume (continue it, from
its last checkpoint, with the same settings) or --overwrite (replace it) is given
"""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit status 2."""

    def error(self, message: str):
        """Print `message` on one line and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def _assignment(text: str) -> tuple[str, float | int | str]:
    """Parse KEY=VALUE as :func:`~pdegran.scenes.overrides.parse_assignment` does."""
    try:
        return parse_assignment(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


WRITE_FAILED = 74
"""int: the exit status when a write fails during a run (BSD's EX_IOERR); 2 is kept
for bad arguments and for an output directory found unwritable before the run"""


CLUSTER_LOST = 75
"""int: the exit status when a sweep loses its Dask cluster (BSD's EX_TEMPFAIL): the
scheduler went away or cannot be reached, or a point killed every worker it ran on"""


def _write_failure(err: OSError) -> str:
    """One line naming the file and the cause of a failed write."""
    reason = err.strerror or str(err)
    where = f"cannot write {err.filename}" if err.filename else "a write failed"
    return (
        f"{where}: {reason}; what was written before is complete, continue with "
        "--resume once there is room"
    )


def _positive_int(text: str) -> int:
    """Parse a positive integer."""
    if not text.isdigit() or int(text) < 1:
        msg = f"expected a positive integer, not {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return int(text)


def _seed(text: str) -> int:
    """Parse a non-negative integer."""
    if not text.isdigit():
        msg = f"expected a non-negative integer, not {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return int(text)


def _add_shared_options(
    parser: argparse.ArgumentParser, *, resume: str, overwrite: str
) -> None:
    """--set, --resume or --overwrite and --no-progress, as `run` and `sweep` have."""
    parser.add_argument(
        "--set",
        type=_assignment,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change a parameter (see below)",
    )
    existing = parser.add_mutually_exclusive_group()
    existing.add_argument("--resume", action="store_true", help=resume)
    existing.add_argument("--overwrite", action="store_true", help=overwrite)
    parser.add_argument(
        "--no-progress", action="store_true", help="hide the progress bar"
    )


def make_parser() -> argparse.ArgumentParser:
    """The parser of the ``pdegran`` command."""
    parser = _Parser(
        prog="pdegran",
        description=(
            "Patterns of vibrated granular layers with py-pde: the Ko-Jeong-Moon map, "
            "the continuum coupled map and the order-parameter model"
        ),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    scenes = sub.add_parser(
        "scenes", help="list the registered scenes, or describe one"
    )
    scenes.add_argument(
        "name",
        nargs="?",
        help="the scene to describe: parameters, expected result, command",
    )
    run = sub.add_parser(
        "run",
        help="run a scene and write its results",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("scene", help="name of the scene (see 'pdegran scenes')")
    run.add_argument(
        "--steps",
        type=_positive_int,
        help="collisions of a map model, units of time of a continuous one",
    )
    run.add_argument(
        "--size", type=_positive_int, help="N for an N x N grid at the scene's spacing"
    )
    run.add_argument("--seed", type=_seed, help="seed of the initial noise")
    run.add_argument("--out", default=None, help="output directory (default: SCENE)")
    run.add_argument("--movie", action="store_true", help="also write movie.mp4")
    run.add_argument(
        "--write-every-frame",
        action="store_true",
        help="write each stored frame and checkpoint when it comes (by default "
        "writes wait so that each kind takes at most a tenth of the run's time)",
    )
    _add_shared_options(
        run,
        resume="continue the run in --out from its last checkpoint (same settings)",
        overwrite="replace the results of an earlier run in --out",
    )
    _add_sweep_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit status."""
    parser = make_parser()
    args = parser.parse_args(argv)
    if args.command == "scenes":
        return _scenes(parser, args.name)
    if args.command == "sweep":
        return _sweep(parser, args)

    from .runs import run_scene
    from .runs.runner import WRITE_SHARE

    overrides = dict(args.set)
    for key in ("steps", "size", "seed"):
        if getattr(args, key) is not None:
            overrides[key] = getattr(args, key)
    try:
        scene = get_scene(args.scene).with_overrides(**overrides)
        summary = run_scene(
            scene,
            args.out or scene.name,
            make_movie=args.movie,
            progress=not args.no_progress,
            resume=args.resume,
            overwrite=args.overwrite,
            write_share=None if args.write_every_frame else WRITE_SHARE,
        )
    except (ValueError, RuntimeError, FloatingPointError) as err:
        parser.exit(2, f"pdegran: error: {err}\n")
    except WriteError as err:
        parser.exit(WRITE_FAILED, f"pdegran: error: {_write_failure(err)}\n")
    except KeyboardInterrupt as err:
        parser.exit(130, f"pdegran: {err or 'interrupted'}; continue with --resume\n")
    kinds = ", ".join(f"t={p['t']:g}: {p['kind']}" for p in summary["phases"])
    print(f"{scene.name}: {kinds}; results in {args.out or scene.name}")
    return 0


def _scenes(parser: argparse.ArgumentParser, name: str | None) -> int:
    """Print the table of the scenes, or the details of the scene `name`."""
    if name is None:
        return _print_lines(scene_table())
    try:
        scene = get_scene(name)
    except ValueError as err:
        parser.exit(2, f"pdegran: error: {err}\n")
    return _print_lines(scene_details(scene))


def _print_lines(lines: Sequence[str]) -> int:
    """Print `lines` and return 0, also where a pipe (``| head``) closed early."""
    try:
        print("\n".join(lines), flush=True)
    except BrokenPipeError:  # Python's advice: no second error when stdout closes
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


SWEEP_EPILOG = """\
The defaults are the paper's Fig. 4 at 128^2: seven epsilon values from -3 to 3, alpha
from 0.1 to 12 in steps of 0.1, at most 300 collisions per point, R = 6, D t_d = 3.65,
c = 0.7. For each epsilon the up ramp starts each alpha from fresh noise until a
pattern forms, then carries it on; the down ramp carries the top pattern down until it
is flat. By default (--refine) the onset from noise is found by a coarse scan and a
bisection on the alpha grid, assuming the state from noise is flat below it: the flat
points in between are not run (fewer rows in points.csv), every other point is the
dense scan's; --no-refine runs every point. Negative ranges need '=': --eps=-3:3:7.

parameters (--set KEY=VALUE, repeatable):
  radius=6 diffusion=3.65 c=0.7 spacing=1 mean=10 noise=0.001 settle_rtol=0.001
  check_every=20
  carry_up=0                start every up point from fresh noise (default 1:
                            carry a pattern on to the next alpha)
  walls=box container=circle   every point in a box (or walls=channel) and a
                            circular cell (docs/guide/walls.md)
  conditions.1.epsilon=3    alternate the swept condition with one at epsilon 3
                            (conditions.N.KEY fixes KEY of condition N; alpha and
                            epsilon not fixed are the point's)

--realizations N runs every ramp for N noise realizations (realization 0 is the
sweep of one); ensemble.csv then holds each kind's probability per point with its 95%
Wilson interval, and transitions.csv the alpha where each transition's probability
crosses one half.

output (in --out): sweep.json, points.csv, transitions.csv, phase_diagram.png and
points/ (one record per point, the states carried on). An interrupted sweep continues
with --resume; a directory holding another sweep is refused unless --overwrite.

examples:
  pdegran sweep --out fig4 --workers 2
  pdegran sweep --eps=0.5:1:2 --alpha=10:100:10 --size 64 --out wide --set c=1.0
"""


def _float_range(text: str, *, integer_count: bool) -> tuple[float, float, float]:
    """Parse START:STOP:STEP (or START:STOP:COUNT)."""
    parts = text.split(":")
    last = "COUNT" if integer_count else "STEP"
    if len(parts) != 3:
        msg = f"expected START:STOP:{last}, not {text!r}"
        raise argparse.ArgumentTypeError(msg)
    try:
        start, stop, third = (float(p) for p in parts)
    except ValueError:
        msg = f"expected numbers in START:STOP:{last}, not {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    if integer_count and not third.is_integer():
        msg = f"COUNT must be a whole number, not {parts[2]!r}"
        raise argparse.ArgumentTypeError(msg)
    return start, stop, third


def _eps_range(text: str) -> tuple[float, float, float]:
    """Parse the epsilon range START:STOP:COUNT."""
    return _float_range(text, integer_count=True)


def _alpha_range(text: str) -> tuple[float, float, float]:
    """Parse the alpha range START:STOP:STEP."""
    return _float_range(text, integer_count=False)


def _add_sweep_parser(sub) -> None:
    """The ``sweep`` subcommand."""
    sweep = sub.add_parser(
        "sweep",
        help="phase diagram: ramps in alpha up and down for each epsilon (Fig. 4)",
        description="Run (or resume) a phase-diagram sweep on Dask.",
        epilog=SWEEP_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sweep.add_argument(
        "--eps",
        type=_eps_range,
        default=(-3.0, 3.0, 7.0),
        metavar="START:STOP:COUNT",
        help="epsilon values, both ends included (default: -3:3:7)",
    )
    sweep.add_argument(
        "--alpha",
        type=_alpha_range,
        default=(0.1, 12.0, 0.1),
        metavar="START:STOP:STEP",
        help="alpha values start + i*step up to stop (default: 0.1:12:0.1)",
    )
    sweep.add_argument(
        "--steps",
        type=_positive_int,
        default=300,
        help="step cap per point, in collisions (default: 300)",
    )
    sweep.add_argument(
        "--size", type=_positive_int, default=128, help="N x N grid (default: 128)"
    )
    sweep.add_argument("--out", required=True, help="output directory")
    sweep.add_argument(
        "--workers",
        type=_positive_int,
        help="worker processes of the local Dask cluster (default: the cores)",
    )
    sweep.add_argument(
        "--scheduler", metavar="ADDRESS", help="use the Dask cluster at ADDRESS instead"
    )
    sweep.add_argument(
        "--seed", type=_seed, default=0, help="seed of the sweep (default: 0)"
    )
    sweep.add_argument(
        "--realizations",
        type=_positive_int,
        default=1,
        metavar="N",
        help="independent noise realizations, each with its own ramps; N > 1 adds "
        "ensemble.csv (default: 1)",
    )
    sweep.add_argument(
        "--refine",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="find each onset from noise by a coarse scan and bisection instead of "
        "running every flat point (default); --no-refine: the dense scan",
    )
    _add_shared_options(
        sweep,
        resume="continue the sweep in --out",
        overwrite="replace the sweep in --out",
    )


def _sweep_spec(args):
    """The sweep the arguments describe (a ValueError names what is wrong)."""
    from .sweeps import SweepSpec, alpha_range, epsilon_range

    settings, conditions = split_overrides(args.set, sweep_settable())
    if conditions:
        settings["conditions"] = conditions
    start, stop, count = args.eps
    return SweepSpec(
        epsilons=epsilon_range(start, stop, int(count)),
        alphas=alpha_range(*args.alpha),
        steps=args.steps,
        size=args.size,
        seed=args.seed,
        realizations=args.realizations,
        refine=args.refine,
        **settings,
    )


SWEEP_OPTIONS = {
    "epsilons": "--eps",
    "alphas": "--alpha",
    "steps": "--steps",
    "size": "--size",
    "seed": "--seed",
    "realizations": "--realizations",
    "refine": "--refine",
}
"""dict: the :class:`~pdegran.sweeps.SweepSpec` fields that options of their own set"""


def sweep_settable() -> frozenset[str]:
    """The :class:`~pdegran.sweeps.SweepSpec` fields that ``--set`` changes: all but
    those of :data:`SWEEP_OPTIONS` and the conditions (``conditions.<i>.<field>``)."""
    from .sweeps import SweepSpec

    names = {f.name for f in dataclasses.fields(SweepSpec)}
    return frozenset(names - set(SWEEP_OPTIONS) - {"conditions"})


def _sweep(parser: argparse.ArgumentParser, args) -> int:
    """Run the ``sweep`` subcommand."""
    import distributed  # its import sets the levels of its loggers

    from .sweeps import ClusterError, SweepStore, run_sweep

    # a lost scheduler is reported in one line below, not by the client's traceback
    logging.getLogger(distributed.client.__name__).setLevel(logging.CRITICAL)
    try:
        spec = _sweep_spec(args)
        spec.check()
        with SweepStore(args.out, spec).locked():  # one writer, before any check
            result = run_sweep(
                spec,
                args.out,
                scheduler=args.scheduler,
                workers=args.workers,
                resume=args.resume,
                overwrite=args.overwrite,
                progress=not args.no_progress,
            )
    except ValueError as err:  # a SweepDirectoryError or DirectoryBusyError too
        parser.exit(2, f"pdegran: error: {err}\n")
    except WriteError as err:
        parser.exit(WRITE_FAILED, f"pdegran: error: {_write_failure(err)}\n")
    except ClusterError as err:
        line = f"{err}; the finished points are kept, continue with --resume"
        parser.exit(CLUSTER_LOST, f"pdegran: error: {line}\n")
    except KeyboardInterrupt:
        parser.exit(130, "pdegran: interrupted; continue with --resume\n")
    for t in result.transitions:
        print(f"eps {t.epsilon:g}: {t.transition} {_where(t.alpha_low, t.alpha_high)}")
        if spec.realizations > 1:
            where = _where(t.alpha_half_low, t.alpha_half_high)
            half = (
                "not within the range" if t.alpha_half is None else f"{t.alpha_half:g}"
            )
            print(
                f"  found in {t.count} of {spec.realizations}; probability 1/2 at "
                f"alpha {half}, 95% {where}"
            )
    print(
        f"{result.computed} points computed in {result.wall_time:.1f} s; "
        f"{len(result.records)} points in {args.out}"
    )
    return 0


def _where(low: float | None, high: float | None) -> str:
    """Where a bracket lies, in words (a side is None outside the range)."""
    if low is None and high is None:
        return "not bracketed within the range"
    if low is None:
        return f"below alpha {high:g} (not within the range)"
    if high is None:
        return f"above alpha {low:g} (not within the range)"
    return f"between alpha {low:g} and {high:g}"


def console() -> NoReturn:
    """The ``pdegran`` command: :func:`main`, then exit with its status.

    After a failed write the process ends without Python's shutdown, before the
    error's traceback is freed: HDF5 (1.14) crashes when it frees a file whose write
    failed (with the traceback that holds it, or at exit), which would turn the
    status into a segmentation fault. Every file that matters was closed or renamed
    before.
    """
    try:
        status = main()
    except SystemExit as stop:
        if stop.code != WRITE_FAILED:
            raise
        _exit_at_once(WRITE_FAILED)  # here: leaving the block frees the traceback
    if status == WRITE_FAILED:
        _exit_at_once(status)
    sys.exit(status)


def _exit_at_once(status: int) -> NoReturn:
    """End the process without freeing anything (see :func:`console`)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    console()
