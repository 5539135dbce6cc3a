"""The ``capbem`` command line: a thin layer over :mod:`capbem.api`.

Exit codes: 0 success, 1 refused output (a file exists; pass --force), a
missing extra or another I/O failure, 2 scene error, 3 no equilibrium, 4
numerical failure (out of memory too): every CapbemError exits with its ``exit_code``.
"""

import argparse
import json
import sys

from capbem.apps.output import MissingDependency, refuse_existing, write_text
from capbem.api.result import above_tol_text
from capbem.apps.sweepout import curve_csv, force_csv, force_summary, short_number, tol_notes
from capbem.errors import CapbemError

__all__ = ["main"]


def _solution_table(d):
    lines = []
    for i, s in enumerate(d["solutions"]):
        bridge = d["method"] == "bem" and not s["rings"]
        how = ("separated liquid bridge, explicit in its meniscus radius" if bridge
               else f"{s['rings']} rings, degree {s['degree']}, {s['iterations']} Newton iterations")
        lines.append(f"equilibrium {i + 1} of {len(d['solutions'])}  "
                     f"({'stable' if s['stable'] else 'unstable' if s['stable'] is not None else 'stability n/a'}, "
                     f"{how})")
        for block, unit in (("si", "SI"), ("paper", "paper units")):
            if block in s:
                lines.append(f"  {unit}:")
                for k, v in s[block].items():
                    lines.append(f"    {k:>7} = {short_number(v)}")
        if s["error_estimate"]:
            lines.append("  relative error estimate: " + ", ".join(f"{k} {v:.1e}" for k, v in s["error_estimate"].items()))
        if s["tol_met"] is False:
            lines.append(f"  above tol = {d['scene']['numerics']['tol']:g}: {above_tol_text(s['above_tol'])}")
        if s["residuals"]:
            lines.append("  residuals (finer points): " + ", ".join(f"{k} {v:.1e}" for k, v in s["residuals"].items()))
    lines.append(f"method {d['method']}, {d['elapsed_s']:.3f} s")
    return "\n".join(lines)


def _cmd_solve(args):
    from capbem.api.run import solve

    refuse_existing(args.output, force=args.force)
    result = solve(args.scene, fields=args.fields, map_tasks=_table_map(args), store=_table_store(args))
    if type(result).__name__ == "RoughCurve":
        return _cmd_rough(args, result)
    d = result.to_dict()
    _say_notes(tol_notes(d))
    text = json.dumps(d, indent=2) if args.json else _solution_table(d)
    if args.output:
        write_text(args.output, text + "\n", args.force)
    else:
        print(text)
    return 0


def _pulloff_block(result):
    """The pull-off values of a Curve in the scene's units (the SI block when there is one)."""
    from capbem.api.result import solution_dict

    p = solution_dict(result.pulloff, result.scene)
    return p["si"] if "si" in p else p["paper"]


def _plot_or_say(draw):
    """Run ``draw()``; without matplotlib say so on stderr and go on (the plot is an extra)."""
    try:
        draw()
    except MissingDependency as exc:
        print(f"capbem: {exc}", file=sys.stderr)
        return False
    return True


def _cmd_force_sweep(args, result):
    from capbem.apps.plots.forceplot import plot_force_distance

    write_text(args.output, force_csv(result), args.force)
    if args.plot:
        _plot_or_say(lambda: plot_force_distance(result, args.plot, args.force))
    d = result.to_dict()
    _say_notes(tol_notes(d))
    print(json.dumps(d, indent=2) if args.json else force_summary(result, args.output))
    return 0


def _cmd_quantity_sweep(args, result):
    from capbem.apps.plots.sweepplot import plot_quantity_sweep
    from capbem.apps.sweepout import quantity_csv, quantity_summary

    write_text(args.output, quantity_csv(result), args.force)
    if args.plot:
        _plot_or_say(lambda: plot_quantity_sweep(result, args.plot, args.force))
    print(json.dumps(result.to_dict(), indent=2) if args.json else quantity_summary(result, args.output))
    return 0 if result.complete else _incomplete(f"{result.failed} of {len(result.rows)} rows failed; the status "
                                                 "column of each says why")


def _table_map(args):
    """Where a [surface] scene's asperity tables are built (--workers, --scheduler; default here, serially)."""
    from capbem.apps.roughout import table_map

    return table_map(args.workers, args.scheduler)


def _table_store(args):
    """The directory of --tables, where a [surface] scene's law families are kept between runs (default: none)."""
    from capbem.apps.roughout import TableStore

    return TableStore(args.tables) if args.tables else None


def _cmd_rough(args, result):
    """A rough surface (a curve or a humidity sweep): the CSV (SI, one block of rows per law), warnings, pull-off."""
    from capbem.apps.roughout import rough_output

    text, summary, plot = rough_output(result)
    as_json = getattr(args, "json", False)
    for w in result.warnings:
        print(f"capbem: warning: {w}", file=sys.stderr)
    if getattr(args, "plot", None):
        _plot_or_say(lambda: plot(result, args.plot, args.force))
    if args.output:
        write_text(args.output, text, args.force)
    if as_json:  # as every other command: the CSV to -o, the JSON on stdout
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    if not args.output:
        print(text, end="")
    for line in summary:
        print(line, file=sys.stdout if args.output else sys.stderr)
    return 0


def _cmd_sweep(args):
    from capbem.api.result import ForceCurve, QuantitySweep
    from capbem.api.run import sweep
    from capbem.apps.plots.curveplot import plot_curve

    refuse_existing(args.output, args.plot, force=args.force)
    result = sweep(args.scene, map_tasks=_table_map(args), store=_table_store(args))
    if type(result).__name__ in ("RoughCurve", "RoughHumidity"):
        return _cmd_rough(args, result)
    if isinstance(result, ForceCurve):
        return _cmd_force_sweep(args, result)
    if isinstance(result, QuantitySweep):
        return _cmd_quantity_sweep(args, result)
    write_text(args.output, curve_csv(result), args.force)
    pulloff = None if result.pulloff is None else _pulloff_block(result)
    if args.plot:
        _plot_or_say(lambda: plot_curve(result, args.plot, pulloff, args.force))
    d = result.to_dict()
    _say_notes(tol_notes(d))
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        if pulloff is not None:
            print("pull-off: " + ", ".join(f"{k} = {short_number(v)}" for k, v in pulloff.items()))
            radii = result.scene.sweep.control == "alpha" and result.solutions  # a contact-radius sweep
            first, last = (result.solutions[0].a, result.solutions[-1].a) if radii else (0.0, 0.0)
            if radii and result.pulloff.a in (first, last):
                # the minimum over a grid that is still falling at its end is not the turning point
                print("note: the minimum load is at an end of the swept range; the true pull-off "
                      "may lie outside it, so widen [sweep]")
            elif radii and not first <= result.pulloff.a <= last:
                # the series' pull-off is that of the whole curve, wherever the range lies
                print("note: the pull-off lies outside the swept range of contact radii")
        if d["beyond_pulloff"]:
            print(f"note: {len(d['beyond_pulloff'])} loads beyond pull-off have no equilibrium and are not in "
                  f"the CSV: {', '.join(short_number(Q) for Q in d['beyond_pulloff'])}")
        print(f"{len(result.solutions)} points written to {args.output}"
              + ("" if result.complete else f" (incomplete: {result.message})"))
    return 0 if result.complete else _incomplete(result.message)


def _say_notes(notes):
    """Notes on stderr, with --json too: a result that is honest but short of what the scene asked."""
    for note in notes:
        print(f"capbem: note: {note}", file=sys.stderr)


def _incomplete(message):
    """Exit 4 for a sweep that wrote what it could: say why on stderr, as every failing exit does (--json too)."""
    print(f"capbem: incomplete sweep: {message}", file=sys.stderr)
    return 4


def _compare_text(bem, tables):
    lines = []
    for i, (s, rows) in enumerate(zip(bem, tables)):
        lines.append(f"equilibrium {i + 1} (dimensionless, paper variables)")
        lines.append(f"  {'':>4} {'BEM':>18} {'exact series':>18} {'simplified':>18} "
                     f"{'|BEM-exact|':>12} {'|BEM-simpl|':>12} {'estimate':>9}")
        for name, vb, ve, vm, de, dm, est, flag in rows:
            lines.append(f"  {name:>4} {vb:18.12g} {ve:18.12g} {vm:18.12g} {de:12.2e} {dm:12.2e} {est:9.1e}"
                         + ("  <-- exceeds the estimate" if flag else ""))
    return "\n".join(lines)


def _cmd_compare(args):
    from capbem.api.run import compare

    bem, tables = compare(args.scene)
    print(_compare_text(bem, tables))
    if bem and not bem[0].problem.effects.outer_deformation:
        print("note: the scene switches the outer deformation off, so its exact series is the simplified "
              "approach: both series columns are the same")
    return 0


def _cmd_demo(args):
    from capbem.api.run import compare, solve
    from capbem.scene.scene import builtin_scene

    refuse_existing(args.plot, force=args.force)
    scene = builtin_scene("demo")
    print("capbem demo: the paper's Fig. 2 case (n = 1, K = 1e-4, V = 1e-4, Q = 0)")
    print(_solution_table(solve(scene).to_dict()))
    print()
    print(_compare_text(*compare(scene)))
    if args.plot:
        from capbem.apps.plots.figures import pressure_plot

        if _plot_or_say(lambda: pressure_plot(scene, args.plot, args.force)):
            print(f"plot written to {args.plot}")
    return 0


def _cmd_map(args):
    from collections import Counter

    from capbem.apps.plots.mapplot import plot_map
    from capbem.apps.maps import read_map, run_map
    from capbem.scene.scene import load_scene

    scene = load_scene(args.scene)
    refuse_existing(args.output, args.plot, force=True)  # the plot onto the CSV; run_map refuses the CSV
    refuse_existing(args.plot, force=args.force)
    try:
        res = run_map(scene, args.output, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                      force=args.force)
    except KeyboardInterrupt:  # Ctrl-C: the finished points were written; say so, not a traceback
        print(f"capbem: interrupted; the finished points are in {args.output}: add --resume to compute the rest",
              file=sys.stderr)
        return 130
    failed = ", ".join(f"{n} {k}" for k, n in sorted(Counter(res.failed).items()))
    print(f"{res.total} points in {args.output} ({res.computed} computed in {res.elapsed:.1f} s"
          + (f"; failed: {failed}" if failed else "") + ")")
    if args.plot and _plot_or_say(lambda: plot_map(scene, read_map(args.output)[1], args.plot)):
        print(f"plot written to {args.plot}")
    return 0


def _positive_int(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def _tables_arg(s):
    s.add_argument("--tables", metavar="DIR",
                   help="keep a [surface] scene's asperity laws, tabulated over the Kelvin parameter, in DIR and reuse "
                        "them in later runs (created if missing; see docs/rough.md)")


def _executor_args(s, workers_help):
    s.add_argument("--workers", type=_positive_int, metavar="N", help=workers_help)
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask distributed scheduler, tcp://host:port (needs capbem[cluster]); wins over --workers")


def _cmd_figures(args):
    import time

    from capbem.apps.plots.figures import render

    talk = not args.quiet and sys.stderr.isatty()
    t0 = time.time()

    def progress(msg):
        print(f"capbem figures [{time.time() - t0:5.1f} s] {msg}", file=sys.stderr)

    paths = render(args.out, points=args.points, force=args.force, progress=progress if talk else None)
    for path in paths:
        print(path)
    return 0


def _cmd_fit(args):
    """capbem fit SCENE DATA --fit NAMES: least-squares scene quantities (issue 17; capbem.apps.fit)."""
    import json

    from capbem.apps.fit import fit_scene, fit_summary
    from capbem.apps.fitdata import read_data
    from capbem.scene.scene import load_scene

    refuse_existing(args.output, args.plot, force=args.force)
    scene = load_scene(args.scene)
    data = read_data(args.data)
    names = [n.strip() for n in args.fit.split(",") if n.strip()]
    fix = [n.strip() for n in (args.fix or "").split(",") if n.strip()]
    res = fit_scene(scene, data, names, fix=fix, comparisons=not args.no_comparisons)
    res["data"] = data.to_dict()
    curve = res.pop("curve", None)  # the traced path, for the plot only
    print("\n".join(fit_summary(res, scene.units == "si")))
    if args.output:
        write_text(args.output, json.dumps(res, indent=1, default=float), force=args.force)
    if args.plot:  # after the JSON: a missing matplotlib costs the plot, not the fit
        from capbem.apps.plots.fitplot import plot_fit

        if _plot_or_say(lambda: plot_fit({**res, "curve": curve}, data, args.plot, si=scene.units == "si",
                                         force=args.force)):
            print(f"plot written to {args.plot}")
    return 0


def _parser():
    from capbem._version import __version__

    p = argparse.ArgumentParser(
        prog="capbem",
        description="Boundary-element verifier of capillary adhesion between an axisymmetric punch and an "
        "elastic half-space (Goryacheva & Makhovskaya 1999).",
    )
    p.add_argument("--version", action="version", version=f"capbem {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("solve", help="solve a [load] scene and print every equilibrium")
    s.add_argument("scene")
    s.add_argument("--json", action="store_true", help="print the result as JSON")
    s.add_argument("-o", "--output", help="write to this file instead of stdout")
    s.add_argument("--fields", action="store_true", help="include p(r), u(r), h(r)")
    s.add_argument("--force", action="store_true", help="overwrite an existing output file")
    _executor_args(s, "build a [surface] scene's asperity tables on N local processes (default 1: here)")
    _tables_arg(s)
    s.set_defaults(func=_cmd_solve)

    s = sub.add_parser("sweep", help="trace a [sweep] scene, write the curve, print the pull-off")
    s.add_argument("scene")
    s.add_argument("-o", "--output", required=True, help="CSV file for the curve")
    s.add_argument("--plot", help="PNG file for the curve (needs matplotlib)")
    s.add_argument("--json", action="store_true")
    s.add_argument("--force", action="store_true")
    _executor_args(s, "build a [surface] scene's asperity tables on N local processes (default 1: here)")
    _tables_arg(s)
    s.set_defaults(func=_cmd_sweep)

    s = sub.add_parser("compare", help="BEM against the analytic exact and simplified solutions")
    s.add_argument("scene")
    s.set_defaults(func=_cmd_compare)

    s = sub.add_parser("map", help="compute a [map] scene point by point (parallel, resumable), write a CSV")
    s.add_argument("scene")
    s.add_argument("-o", "--output", required=True, help="CSV file for the map")
    s.add_argument("--plot", help="PNG heat map (needs matplotlib)")
    _executor_args(s, "local processes (default: the number of cores)")
    s.add_argument("--resume", action="store_true",
                   help="keep the points already in the CSV (of this scene, grid and code), compute the rest")
    s.add_argument("--force", action="store_true", help="overwrite existing output files")
    s.set_defaults(func=_cmd_map)

    s = sub.add_parser("demo", help="solve the built-in scene from the paper and compare")
    s.add_argument("--plot", default="capbem-demo.png",
                   help="pressure plot to write when matplotlib is installed (default capbem-demo.png)")
    s.add_argument("--force", action="store_true")
    s.set_defaults(func=_cmd_demo)

    s = sub.add_parser("figures", help="redraw the paper's Figs 2-6 (BEM, with the series overlaid)")
    s.add_argument("--out", default="capbem-figures", help="folder for fig2.png ... fig6.png (default capbem-figures)")
    s.add_argument("--points", type=_positive_int, default=None, help="contact radii per traced curve (default 60)")
    s.add_argument("--quiet", action="store_true", help="no progress on stderr")
    s.add_argument("--force", action="store_true", help="overwrite existing figures")
    s.set_defaults(func=_cmd_figures)
    s = sub.add_parser("fit", help="fit scene quantities (and offset, baseline) to measured data")
    s.add_argument("scene")
    s.add_argument("data", help="CSV approach,force[,direction] or relative_humidity,pulloff; or an AFM file")
    s.add_argument("--fit", required=True, help="comma-separated scene quantities to fit")
    s.add_argument("--fix", help="nuisance parameters to hold at 0: offset, baseline")
    s.add_argument("-o", "--output", help="JSON file for the fit")
    s.add_argument("--no-comparisons", action="store_true", help="skip the rigid/MD/JKR/DMT comparison fits")
    s.add_argument("--plot", help="PNG of the data, the fits and their residuals (needs matplotlib)")
    s.add_argument("--force", action="store_true")
    s.set_defaults(func=_cmd_fit)
    return p


def main(argv=None):
    """Run the command line; returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        return args.func(args)
    except CapbemError as exc:  # OutputExists and MissingDependency included
        print(f"capbem: {type(exc).__name__}: {exc}", file=sys.stderr)
        return exc.exit_code
    except OSError as exc:
        print(f"capbem: cannot write output: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # a map says more (its own handler); the others write their files only at the end
        print("capbem: interrupted; no output of this run was left half-written", file=sys.stderr)
        return 130
    except MemoryError:  # e.g. numerics.rings = 20000 (valid up to 100000): a dense matrix beyond the RAM
        print("capbem: MemoryError: the computation needs more memory than this machine gives; a scene that fixes "
              "numerics.rings or numerics.degree high should lower them (or leave them to the graded mesh)",
              file=sys.stderr)
        return 4


if __name__ == "__main__":
    sys.exit(main())
