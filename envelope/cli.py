"""The ``envelope`` command line (also ``python -m envelope``).

Subcommands register themselves with :func:`command`: a function that receives the argparse
subparser to configure and returns the handler ``handler(args) -> int`` (exit status). To add one,
write such a function here (or in another module imported before ``build_parser``) and decorate it::

    @command("show", help="summarise an envelope store")
    def _show(parser):
        parser.add_argument("store")
        def handler(args):
            ...
            return 0
        return handler

Conventions: a user error (bad input, a missing or damaged file, an unreachable scheduler) prints one
line ``envelope: error: ...`` and exits with status 2; the traceback only with ``-v`` or
``AEROKIT_DEBUG=1``.  ``-v`` / ``-vv`` show the diagnostics (``logging``, INFO / DEBUG), ``-q`` only
errors and no progress bar.  Negative numbers and lists are accepted as option values
(``--gamma0 -30,-60``).  Results go to stdout, diagnostics and progress to stderr.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import sys
import traceback
from pathlib import Path
from typing import Callable

#: name -> (help, configure(parser) -> handler)
_COMMANDS: dict[str, tuple[str, Callable]] = {}

#: loggers the command line configures (its own and the aerodynamics')
_LOGGERS = ("envelope", "aerokit")
#: an option value that argparse would take for an option: a negative number or list of them
_NEGATIVE = re.compile(r"^-(\d|\.\d)")


def command(name: str, help: str):
    """Register a subcommand (see the module docstring)."""

    def register(configure):
        if name in _COMMANDS:
            raise ValueError(f"envelope command {name!r} is registered twice")
        _COMMANDS[name] = (help, configure)
        return configure

    return register


def _floats(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected comma-separated numbers") from None


def _names(text: str) -> list[str]:
    return [o.strip() for o in text.split(",") if o.strip()]


@command("verify", help="run the dynamics/propagator verification cases and draw their plots")
def _verify(parser: argparse.ArgumentParser):
    parser.add_argument("-o", "--output", default="out/verify", metavar="DIR",
                        help="directory for the plots, summary.json and summary.md (default: out/verify)")
    parser.add_argument("--flat-plate", action="store_true",
                        help="use the Newtonian flat plate instead of the vehicle's AeroModel in the entry cases")

    def handler(args) -> int:
        from envelope.checks import run_all

        cases = run_all(args.output, aero=None if args.flat_plate else True)
        failed = [c.name for c in cases if not all(c.passed().values())]
        print(f"wrote {len(cases)} cases to {args.output}" + (f"; FAILED: {', '.join(failed)}" if failed else "; all passed"))
        return 1 if failed else 0

    return handler


@command("run", help="sweep entry states: min/max downrange for each, resumable, with figures and a report")
def _run(parser: argparse.ArgumentParser):
    from envelope.bisection import Bisection

    parser.add_argument("vehicle", help="built-in vehicle name or TOML path")
    parser.add_argument("--v0", type=_floats, required=True, help="entry speeds, m/s (comma-separated)")
    parser.add_argument("--gamma0", type=_floats, required=True,
                        help="entry flight-path angles, deg, positive up (e.g. --gamma0 0,-30,-60)")
    parser.add_argument("--h0", type=_floats, default=[80e3],
                        help="entry altitudes, m (comma-separated, e.g. 60e3,70e3,80e3; default 80e3)")
    parser.add_argument("--objectives", type=_names, default=["min", "max"], help="min,max (default both)")
    parser.add_argument("--store", required=True, help="SQLite store (created or resumed)")
    parser.add_argument("--out", default=None, help="folder for envelope.csv, figures and report.md")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    group.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://host:8786)")
    parser.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                        help="seconds to reach the Dask scheduler (default 10)")
    parser.add_argument("--worker-timeout", type=float, default=60.0, metavar="S",
                        help="seconds the Dask cluster may have no worker before the sweep fails (default 60)")
    parser.add_argument("--retry-failed", action="store_true", help="solve again the cases that failed before")
    parser.add_argument("--refine-levels", type=int, default=0, metavar="N",
                        help="bisect the solved grid where neighbouring edges differ, down to 1/2^N of its spacing "
                             "(default 0: no bisection; envelope.bisection)")
    parser.add_argument("--refine-rel-tol", type=float, default=Bisection.rel_tol, metavar="F",
                        help=f"relative downrange difference that is bisected (default {Bisection.rel_tol:g})")
    parser.add_argument("--refine-abs-km", type=float, default=Bisection.abs_tol_km, metavar="KM",
                        help=f"absolute downrange difference that is bisected, km (default {Bisection.abs_tol_km:g})")
    parser.add_argument("--improve", action=argparse.BooleanOptionalAction, default=True,
                        help="after the grid, re-solve each case from its solved neighbours until nothing improves "
                             "(envelope.improve; default on)")
    _portfolio_option(parser)

    def handler(args) -> int:
        from envelope.sweep import generate

        refine = Bisection(rel_tol=args.refine_rel_tol, abs_tol_km=args.refine_abs_km, max_levels=args.refine_levels)
        env = generate(args.vehicle, v0=args.v0, gamma0_deg=args.gamma0, h0=args.h0, objectives=args.objectives,
                       store=args.store, workers=args.workers, executor=args.scheduler or "local",
                       retry_failed=args.retry_failed, out_dir=args.out, progress=not args.quiet,
                       connect_timeout=args.connect_timeout, worker_timeout=args.worker_timeout,
                       refine=refine if refine.max_levels else None, settings=_portfolio_settings(args),
                       improve=None if args.improve else False)
        print(env.summary_markdown())
        if args.out:
            print(f"\nwrote {args.out}/report.md, envelope.csv and figures")
        return 0

    return handler


def _portfolio_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--portfolio", type=_names, default=None, metavar="NAMES",
                        help="starts solved per case, best verified answer kept (comma-separated guess families, "
                             "e.g. descent or descent,glide-then-burn@max; default the vehicle kind's portfolio, "
                             "docs/optimal-control.md)")


def _portfolio_settings(args) -> dict | None:
    """The ``settings=`` of ``--portfolio`` (None: the defaults); its names are checked by solver_settings."""
    return None if args.portfolio is None else {"portfolio": list(args.portfolio)}


def _group_folder(env, several_settings: bool) -> str:
    from envelope.outputs import safe_name

    tail = f"-{env.settings_hash[:8]}" if several_settings else ""
    return f"{safe_name(env.vehicle)}-{env.vehicle_hash[:12] or 'nohash'}{tail}"


@command("show", help="summarise an envelope store (every vehicle in it, told apart by vehicle hash)")
def _show(parser: argparse.ArgumentParser):
    parser.add_argument("store")
    parser.add_argument("--csv", default=None, help="also write the tidy table (all rows, with vehicle_hash) to this CSV")
    parser.add_argument("--out", default=None, help="redraw figures and the report into this folder")

    def handler(args) -> int:
        from envelope.outputs import path_under, write_text
        from envelope.region import Envelope
        from envelope.report import csv_text, rows
        from envelope.store import Store

        if not Path(args.store).is_file():
            raise FileNotFoundError(f"store '{args.store}' does not exist")
        with Store(args.store) as db:
            envs = Envelope.split(db.solutions(), store=Path(args.store))
        if not envs:
            print(f"{args.store}: empty")
        hashes: dict[str, set[str]] = {}
        for env in envs:
            hashes.setdefault(env.vehicle, set()).add(env.vehicle_hash)
        for name, hs in hashes.items():
            if len(hs) > 1:
                print(f"note: {args.store} holds {len(hs)} different vehicles named '{name}' (vehicle hashes "
                      f"{', '.join(sorted(h[:12] for h in hs))}); each is shown apart\n")
        vehicle_keys = [(e.vehicle, e.vehicle_hash) for e in envs]
        for env in envs:
            several_settings = vehicle_keys.count((env.vehicle, env.vehicle_hash)) > 1
            settings = f", settings {env.settings_hash[:8]}" if several_settings else ""
            print(f"## {env.vehicle} (vehicle hash {env.vehicle_hash[:12] or '-'}{settings})\n")
            print(env.summary_markdown())
            print()
            if args.out:
                folder = Path(args.out) if len(envs) == 1 else path_under(args.out, _group_folder(env, several_settings))
                env.write_outputs(folder)
        if args.csv:
            write_text(args.csv, csv_text([r for env in envs for r in rows(env)]))
        return 0

    return handler


@command("solve", help="solve one entry state (min or max downrange) and plot its trajectory")
def _solve(parser: argparse.ArgumentParser):
    parser.add_argument("vehicle")
    parser.add_argument("--v0", type=float, required=True, help="entry speed, m/s")
    parser.add_argument("--gamma0", type=float, required=True, help="entry flight-path angle, deg (positive up)")
    parser.add_argument("--h0", type=float, default=80e3, help="entry altitude, m (default 80e3)")
    parser.add_argument("--objective", choices=("min", "max"), default="max")
    parser.add_argument("--model", default=None, help="dynamics model (default: the vehicle's)")
    parser.add_argument("--out", default=None, help="folder for the trajectory plots and solution.json")
    _portfolio_option(parser)

    def handler(args) -> int:
        from envelope.downrange import solve_downrange
        from envelope.outputs import path_under, write_text
        from envelope.region import Envelope

        sol = solve_downrange(args.vehicle, args.v0, args.gamma0, args.h0, args.objective, model=args.model,
                              settings=_portfolio_settings(args))
        km = "-" if sol.downrange_km is None else f"{sol.downrange_km:.2f} km ({sol.downrange_deg:.4f} deg)"
        print(f"{sol.vehicle}: v0 {sol.v0:g} m/s, gamma0 {sol.gamma0_deg:g} deg, h0 {sol.h0:g} m, "
              f"{sol.objective} downrange: {sol.status}; {km}")
        if sol.reason:
            print(f"  reason: {sol.reason}")
        if sol.converged:
            print(f"  tf {sol.tf:.1f} s, iterations {sol.iterations}, solve {sol.solve_seconds:.2f} s, "
                  f"verified: {sol.verified}")
            for k, v in sol.verification.items():
                if isinstance(v, dict) and k not in ("limits", "flown"):
                    print(f"  {k}: " + ", ".join(f"{a}={b:.3g}" if isinstance(b, float) else f"{a}={b}"
                                                 for a, b in v.items() if not isinstance(b, (list, dict))))
        for line in _flown_lines(sol):
            print(f"  {line}")
        if args.out:
            write_text(path_under(args.out, "solution.json"), sol.to_json())
            if sol.converged:
                env = Envelope(vehicle=sol.vehicle, solutions=[sol])
                for f in env.plot_trajectories(Path(args.out), picks=[(sol.v0, sol.gamma0_deg, sol.h0, sol.objective)]):
                    print(f"  wrote {f}")
        return 0 if sol.status != "failed" else 1

    return handler


def _flown_lines(sol) -> list[str]:
    """What `envelope solve` prints of the limits: the peaks flown, the touchdown, the active limits, the
    limit check; for an infeasible entry the limit that binds."""
    from envelope.report import flown_columns

    if sol.status == "infeasible":
        return [f"binds: {sol.verification.get('binding', '-')}"]
    if sol.peak_load_factor is None:
        return []
    c = {k: ("-" if v is None else v) for k, v in flown_columns(sol).items()}
    fmt = {k: (f"{v:.3g}" if isinstance(v, float) else str(v)) for k, v in c.items()}
    lim = sol.verification.get("limits") or {}
    out = [f"flown: load factor {fmt['peak_load_factor_g']} g, dynamic pressure {fmt['peak_dynamic_pressure_kPa']} kPa, "
           f"heat rate {fmt['peak_heat_rate_kW_m2']} kW/m^2, alpha {fmt['alpha_min_deg']}..{fmt['alpha_max_deg']} deg, "
           f"propellant left {fmt['propellant_left_kg']} kg",
           f"touchdown: attitude {fmt['touchdown_attitude_deg']} deg above the horizon, flight-path angle "
           f"{fmt['touchdown_gamma_deg']} deg",
           f"limits: active {', '.join(sol.active_limits) or 'none'}; check "
           f"{'passed' if lim.get('passed') else 'FAILED: ' + ', '.join(lim.get('failed', []))}"]
    out += [f"  {note}" for note in lim.get("notes", [])]
    return out


@command("check-table", help="fidelity of the optimiser's B-spline surrogate of a table against direct evaluation")
def _check_table(parser: argparse.ArgumentParser):
    parser.add_argument("table", help="a table file written by `aerokit table` (.npz or .json)")
    parser.add_argument("--vehicle", help="vehicle (default: the one recorded in the table)")

    def handler(args) -> int:
        from envelope.checks.table import check_table

        report = check_table(args.table, args.vehicle)
        print(report.format())
        return 0 if report.passed else 1

    return handler


def _version() -> str:
    import aerokit

    return f"envelope (aerokit {aerokit.__version__})"


def _common(default_verbose, default_quiet) -> argparse.ArgumentParser:
    """-v / -q, accepted before and after the subcommand."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="count", default=default_verbose,
                        help="more diagnostics (-v info, -vv debug) and tracebacks of errors")
    common.add_argument("-q", "--quiet", action="store_true", default=default_quiet,
                        help="only errors; no progress bar")
    return common


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="envelope", parents=[_common(0, False)],
                                     description="Flight envelopes of reusable launch vehicles")
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    after = _common(argparse.SUPPRESS, argparse.SUPPRESS)  # absent after the subcommand: keep the value before it
    for name, (help_text, configure) in _COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text, parents=[after])
        p.set_defaults(_handler=configure(p))
    return parser


def _value_options(parser: argparse.ArgumentParser) -> set[str]:
    """Long options of every subcommand that take a value."""
    out = set()
    for action in parser._actions:  # argparse has no public walk over subparsers
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out |= _value_options(sub)
        elif action.nargs != 0:
            out |= {o for o in action.option_strings if o.startswith("--")}
    return out


def join_negative_values(argv: list[str], value_options: set[str]) -> list[str]:
    """``--gamma0 -30,-60`` -> ``--gamma0=-30,-60`` (argparse would read ``-30,-60`` as an option)."""
    out: list[str] = []
    for tok in argv:
        if out and _NEGATIVE.match(tok) and out[-1] in value_options:
            out[-1] = f"{out[-1]}={tok}"
        else:
            out.append(tok)
    return out


def _configure_logging(verbose: int, quiet: bool):
    """Send the ``envelope`` and ``aerokit`` loggers to stderr at the level -v/-q set; returns the function
    that restores them as they were.  Regression: the handler outlived ``main`` (called in-process by tests
    or by a program embedding the CLI), bound to a stderr that was later closed, and every later log
    record of the process printed a "Logging error" traceback."""
    level = logging.ERROR if quiet else max(logging.DEBUG, logging.WARNING - 10 * verbose)
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(name)s: %(levelname)s: %(message)s"))
    loggers = [logging.getLogger(name) for name in _LOGGERS]
    saved = [logger.level for logger in loggers]
    for logger in loggers:
        logger.addHandler(handler)
        logger.setLevel(level)

    def restore() -> None:
        for logger, old_level in zip(loggers, saved):
            logger.removeHandler(handler)
            logger.setLevel(old_level)

    return restore


def _user_errors() -> tuple[type[BaseException], ...]:
    from aerokit.errors import AerokitError

    from envelope.executors import SweepError

    return (ValueError, OSError, AerokitError, SweepError)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(join_negative_values(list(sys.argv[1:] if argv is None else argv), _value_options(parser)))
    if not getattr(args, "_handler", None):
        parser.print_help()
        return 2
    restore_logging = _configure_logging(args.verbose, args.quiet)
    try:
        return _run_handler(args)
    finally:
        restore_logging()


def _run_handler(args) -> int:
    """The command's handler; user errors, interrupts and a closed pipe become one line and an exit status."""
    debug = args.verbose > 0 or os.environ.get("AEROKIT_DEBUG", "") not in ("", "0")
    try:
        return int(args._handler(args) or 0)
    except BrokenPipeError:  # `envelope show s.sqlite | head`: the reader left; say nothing more
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        print("envelope: interrupted (the finished solves are in the store)", file=sys.stderr)
        return 130
    except _user_errors() as err:
        if debug:
            traceback.print_exc()
        text = " ".join(line.strip() for line in str(err).splitlines() if line.strip()) or type(err).__name__
        print(f"envelope: error: {text}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
