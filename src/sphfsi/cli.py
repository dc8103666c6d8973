"""The ``sphfsi`` command line: run, list, check and report cases.

``sphfsi run [CASE] [-o OUT] [--set KEY=VALUE ...] [--overwrite] [--quiet] [--restart OUT]``
    Run a case (a .toml path or a built-in name, default ``tank-impact``) into OUT (default
    ``./<case name>``). With ``--restart OUT`` the run in OUT continues from its last checkpoint; the
    case is then, unless named, the ``case.toml`` the run wrote into OUT.
``sphfsi cases``
    List the built-in cases.
``sphfsi check CASE [--set ...]``
    Validate a case and show its particle counts, smoothing length and stable time step.
``sphfsi report OUT``
    Plot the history of the run in OUT.
``sphfsi sweep CASE --vary KEY=START:STOP:COUNT[ UNIT] [--set ...] [-o OUT] [--workers N] [--scheduler ADDRESS]``
    Run the case over a range of one value (:mod:`sphfsi.sweep`), in parallel processes or on a Dask
    cluster; an interrupted sweep resumes. Writes sweep.csv, sweep.json and sweep.png into OUT
    (default ``./<case name>-sweep``).

A mistake in a case or on the command line (:class:`~sphfsi.errors.CaseError`) is printed as one line
``error: KEY: REASON`` on stderr, with exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from sphfsi.errors import CaseError, InstabilityError

DEFAULT_CASE = "tank-impact"
# The resolved case that a run writes into its output folder; --restart reads it back.
RUN_CASE_FILE = "case.toml"
# The largest node spacing, in bending lengths of a curved shell, that still resolves its edge layers,
# by MLS order (measured on a closed tank, tests/shell/test_tank_junction.py).
BENDING_RESOLUTION = {1: 0.5, 2: 1.0}
PLASTIC_THICKNESS_POINTS = 5  # through-thickness points below which plastic bending is noted as coarse
# largest over smallest node spacing above which a shell's cells are noted as too elongated: the MLS
# supports follow the largest, and a clamped strip 2.4 times finer across than along relaxes to several
# times its deflection (tests/shell/test_rectangular_tube.py)
SPACING_RATIO = 1.5


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sphfsi", description="SPH fluid-structure interaction solver.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = commands.add_parser("run", help="run a case")
    run.add_argument("case", nargs="?", metavar="CASE", help=f"case file or built-in (default {DEFAULT_CASE})")
    run.add_argument("-o", "--out", type=Path, help="output folder (default ./<case name>)")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a case value")
    _variant_argument(run)
    run.add_argument("--overwrite", action="store_true", help="write into a non-empty output folder")
    run.add_argument("--quiet", action="store_true", help="print nothing while running")
    run.add_argument("--restart", type=Path, metavar="OUT", help="continue the run in OUT from its checkpoint")

    commands.add_parser("cases", help="list the built-in cases")

    check = commands.add_parser("check", help="validate a case and show its size and time step")
    check.add_argument("case", metavar="CASE")
    check.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a case value")
    _variant_argument(check)

    report = commands.add_parser("report", help="plot the history of a finished run")
    report.add_argument("out", type=Path, metavar="OUT")

    sweep = commands.add_parser("sweep", help="run a case over a range of one value")
    sweep.add_argument("case", metavar="CASE")
    sweep.add_argument("--vary", required=True, metavar="KEY=START:STOP:COUNT", help="the value swept, e.g. "
                       "'rigid_bodies.0.velocity.2=-50:-400:8 m/s'")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a case value")
    _variant_argument(sweep)
    sweep.add_argument("-o", "--out", type=Path, help="output folder (default ./<case name>-sweep)")
    sweep.add_argument("--workers", type=int, help="parallel processes (default: the number of CPUs)")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster of this scheduler")
    sweep.add_argument("--quiet", action="store_true", help="print nothing while running")
    return parser


def _variant_argument(command) -> None:
    # --variant NAME is --set case.variant=NAME put first, so that the loader sees one way of choosing.
    command.add_argument("--variant", dest="set", action=_PrependVariant, metavar="NAME",
                         help="the variant of a case that has several (see `sphfsi cases`)")


class _PrependVariant(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, [f"case.variant={values}", *(getattr(namespace, self.dest) or [])])


def _is_empty(folder: Path) -> bool:
    return not folder.exists() or (folder.is_dir() and not any(folder.iterdir()))


def _run(args) -> int:
    from sphfsi.case.loader import load_case
    from sphfsi.run import run_case

    if args.restart is not None:
        if args.out is not None and args.out.resolve() != args.restart.resolve():
            raise CaseError("-o", "with --restart the output folder is the one restarted; leave out -o")
        out = args.restart
        if not out.is_dir():
            raise CaseError("--restart", f"{out} is not the folder of an earlier run")
        if args.case is None and not (out / RUN_CASE_FILE).is_file():
            raise CaseError("--restart", f"{out} holds no {RUN_CASE_FILE} of an earlier run; name the CASE")
        case = load_case(args.case if args.case is not None else out / RUN_CASE_FILE, args.set)
    else:
        case = load_case(args.case if args.case is not None else DEFAULT_CASE, args.set)
        out = args.out if args.out is not None else Path.cwd() / case.name
        if out.exists() and not out.is_dir():
            raise CaseError("OUT", f"{out} is not a folder")
        if not args.overwrite and not _is_empty(out):
            raise CaseError("OUT", f"{out} is not empty; use --overwrite or another -o")
    summary = run_case(case, out, restart=args.restart is not None, quiet=args.quiet)
    if not args.quiet:
        status = "done" if summary["completed"] else "interrupted, checkpoint written"
        rates = [f"{summary['particle_steps_per_s']:.3g} particle-steps/s"] if summary.get("total_particles", 1) else []
        if summary.get("node_steps_per_s"):
            rates.append(f"{summary['node_steps_per_s']:.3g} shell node-steps/s")
        print(
            f"{case.name}: {status}: {summary['steps']} steps to t = {summary['end_time']:.6g} s "
            f"in {summary['wall_time_s']:.1f} s ({', '.join(rates)}), results in {out}"
        )
    if summary["completed"]:
        return 0
    # Interrupted by a signal: checkpoint and outputs are written; report it as shells expect.
    return 128 + int(summary["interrupted_by_signal"] or 0)


def _cases() -> None:
    from sphfsi.case.loader import list_builtin_cases

    cases = list_builtin_cases()
    width = max(len(name) for name, _ in cases)
    for name, description in cases:
        print(f"{name:<{width}}  {description}")


def _check(args) -> None:
    from sphfsi.case.loader import load_case
    from sphfsi.run import check_case

    case = load_case(args.case, args.set)
    info = check_case(case)
    if case.has_particles:
        print(f"case {case.name}: {case.dim}D, dx = {case.discretisation.dx:.6g} m, h = {info['h']:.6g} m")
    else:
        print(f"case {case.name}: {case.dim}D, shells{' and rigid bodies' if case.rigid_bodies else ''} only")
    width = max((len(name) for name in [*info["particles"], *info["shells"], *info["rigid_bodies"], "total"]),
                default=5)
    if case.has_particles:
        for name, count in info["particles"].items():
            print(f"  {name:<{width}}  {count:>10d} particles")
        print(f"  {'total':<{width}}  {info['total_particles']:>10d} particles")
    for name, shell in info["shells"].items():
        print(
            f"  {name:<{width}}  {shell['nodes']:>10d} nodes, {shell['stress_points']} stress points, "
            f"stable step {shell['stable_dt']:.6g} s, rotary inertia scaled by {shell['rotary_inertia_scaling']:.3g}"
        )
        if shell["material"] != "elastic":
            print(f"  {'':<{width}}  {shell['material']}, {shell['thickness_points']} thickness points")
            if shell["thickness_points"] < PLASTIC_THICKNESS_POINTS:
                print(
                    f"  note: {name}: {shell['thickness_points']} thickness points integrate plastic bending "
                    f"coarsely (the yield front crosses the thickness); give thickness_points >= "
                    f"{PLASTIC_THICKNESS_POINTS} where the shell bends plastically"
                )
        if shell["spacing_ratio"] > SPACING_RATIO:
            print(
                f"  note: {name}: node spacings differ by a factor {shell['spacing_ratio']:.3g}: the MLS supports "
                f"follow the largest, which smooths the finer direction and makes bending too soft; make the "
                f"cells near square (factor <= {SPACING_RATIO})"
            )
        order = next(s.mls_order for s in case.shells if s.name == name)
        if shell["spacing_over_bending_length"] > BENDING_RESOLUTION[order]:
            print(
                f"  note: {name}: node spacing = {shell['spacing_over_bending_length']:.2g} bending lengths "
                f"({shell['bending_length']:.3g} m): bending layers at edges and junctions are not resolved, "
                f"expect an odd-even ripple along the shell (aim for <= {BENDING_RESOLUTION[order]} with "
                f"mls_order = {order}{'' if order == 2 else ', or use mls_order = 2'})"
            )
    for name, body in info["rigid_bodies"].items():
        print(f"  {name:<{width}}  rigid, {body['mass']:.4g} kg, {body['motion']}")
    print(f"stable time step {info['stable_dt']:.6g} s")


def _sweep(args) -> None:
    from sphfsi.case.loader import load_case
    from sphfsi.sweep import run_sweep

    if args.workers is not None and args.workers < 1:
        raise CaseError("--workers", f"must be at least 1, got {args.workers}")
    name = load_case(args.case, args.set).name
    out = args.out if args.out is not None else Path.cwd() / f"{name}-sweep"
    result = run_sweep(args.case, args.vary, args.set, out, workers=args.workers, scheduler=args.scheduler,
                       quiet=args.quiet)
    if not args.quiet:
        print(f"{out / 'sweep.csv'}")
        if "recht_ipson" in result:
            fit = result["recht_ipson"]
            print(f"ballistic limit {fit['ballistic_limit']:.4g} m/s (Recht-Ipson a = {fit['a']:.4g}, p = {fit['p']:.3g})")


def _report(args) -> None:
    from sphfsi.report.plots import make_report

    for path in make_report(args.out):
        print(path)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exit_:
        # argparse exits on --help (0) and on usage errors (2); main reports that as its status.
        return int(exit_.code or 0)
    try:
        if args.command == "run":
            return _run(args)
        elif args.command == "cases":
            _cases()
        elif args.command == "check":
            _check(args)
        elif args.command == "sweep":
            _sweep(args)
        else:
            _report(args)
    except CaseError as err:
        # One line, so that scripts and users see the key and the reason together.
        print("error: " + str(err).replace("\n", " "), file=sys.stderr)
        return 2
    except InstabilityError as err:
        print(f"error: unstable: {err} (its last state is in the output folder)", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
