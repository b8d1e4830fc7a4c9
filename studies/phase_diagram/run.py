"""The phase diagrams of Fig. 4 and of the stripes -> squares transition, rerun.

Each sweep's settings are its ``results/<name>/sweep.json`` (written by the
``pdegran sweep`` commands of the README beside this script); this script runs them
again with :func:`pdegran.sweeps.run_sweep` into ``--out/<name>`` on one Dask
cluster, each a resumable sweep of its own (``--resume`` continues them and
recomputes nothing that was finished). ``--tiny`` shrinks every sweep to its extreme
epsilons, three alphas, 32^2 and 40 steps per point (a check that runs in seconds).

Run: ``python studies/phase_diagram/run.py --out phase-diagrams [--sweeps fig4]``
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

from pdegran.sweeps import SweepDirectoryError, SweepSpec, connect, run_sweep

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
SWEEPS = ("fig4", "wide-c0.7", "noise-c0.7", "wide-c1.0", "noise-c1.0")
"""tuple: the sweeps, by the name of their folder in ``results/``"""

_logger = logging.getLogger("phase_diagram")


def stored_spec(name: str) -> SweepSpec:
    """The settings of a sweep as its ``sweep.json`` holds them."""
    settings = json.loads((RESULTS / name / "sweep.json").read_text())
    return SweepSpec.from_dict(settings["sweep"])


def tiny(spec: SweepSpec) -> SweepSpec:
    """The sweep at its extreme epsilons, three alphas, 32^2 and 40 steps."""
    alphas = spec.alphas
    values = spec.to_dict() | {
        "epsilons": (spec.epsilons[0], spec.epsilons[-1]),
        "alphas": (alphas[0], alphas[len(alphas) // 2], alphas[-1]),
        "size": 32,
        "steps": 40 * spec.period,
    }
    return SweepSpec.from_dict(values)


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments and run the sweeps."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("phase-diagrams"))
    parser.add_argument("--sweeps", nargs="+", choices=SWEEPS, default=list(SWEEPS))
    parser.add_argument("--workers", type=int, help="local workers (default: cores)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler")
    parser.add_argument("--resume", action="store_true", help="continue the sweeps")
    parser.add_argument("--tiny", action="store_true", help="a check in seconds")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    specs = {name: stored_spec(name) for name in args.sweeps}
    if args.tiny:
        specs = {name: tiny(spec) for name, spec in specs.items()}
    with connect(scheduler=args.scheduler, workers=args.workers) as client:
        for name, spec in specs.items():
            try:
                result = run_sweep(
                    spec,
                    args.out / name,
                    client=client(),
                    resume=args.resume,
                    progress=False,
                )
            except SweepDirectoryError as err:
                parser.error(str(err))
            _logger.info(
                "%s: %d points computed in %.1f s",
                name,
                result.computed,
                result.wall_time,
            )


if __name__ == "__main__":
    main()
