"""What accuracy costs in time: BEM solves against the corrected series.

Plain script (not part of CI):

    python benchmarks/accuracy_vs_time.py [--plot accuracy_vs_time.png] [--repeat 5]

For n = 1, 2, 3 and a few contact radii at K = V = 1e-4 it warms the JIT,
solves at tol = 1e-4 ... 1e-10 (median wall time of --repeat runs), and
compares a, b, p0, c, q and F_a with capbem.analytic. It prints

0. the table of goals of issue #16: each work, the figure the issue measured
   at its start, today's median here and the goal (``goals_table``);
1. a Markdown table: case, tol, degree, rings, time, true error, estimate,
   and whether the estimate is honest (true <= tol and estimate within 10x);
2. the observed geometric rate (decades per degree) from explicit degrees;
3. the time of a 100-point load curve with its pull-off at tol = 1e-6;
4. the CLI wall time from a cold process with a warm numba cache, and the
   first-ever call (empty cache, compilation included);
5. the FFT peer table (benchmarks/peers.py), when a peer is installed.
"""

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from capbem.series import equilibria as analytic
from capbem.equilibrium.continuation import trace
from capbem.model.problem import Numerics, Problem
from capbem.model.profiles import PowerProfile
from capbem.api.run import bem_solutions
from capbem.equilibrium.ladder import initial_state, solve_at

K, V = 1e-4, 1e-4
CASES = [(n, alpha) for n in (1, 2, 3) for alpha in (0.03, 0.1, 0.3)] + [(2, 0.13)]
TOLS = (1e-4, 1e-6, 1e-8, 1e-10)
NAMES = ("b", "p0", "c", "q", "fa")


def true_error(sol, ref):
    r = sol.state.response
    scale = {
        "b": sol.b, "p0": sol.p0, "fa": abs(sol.fa),
        "c": abs(r.c_dry) + abs(sol.p0 * r.c_p), "q": abs(r.q_dry) + abs(sol.p0 * r.q_p),
    }
    vals = {"b": ref.beta, "p0": ref.P0, "c": ref.C, "q": ref.Q, "fa": ref.Fa}
    return {k: abs(getattr(sol, k) - vals[k]) / scale[k] for k in NAMES}


def timed(fn, repeat):
    out, times = None, []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, float(np.median(times))


def _fresh_operators():
    """Empty the shared operator cache, so that a timed solve assembles its operators as a new one would."""
    from capbem.bem import operator

    cache = getattr(operator, "contact_operator", None)  # absent before the cache existed
    if cache is not None:
        cache.cache_clear()


def accuracy_table(repeat):
    rows, lines = [], []
    lines.append("| n | alpha | gamma | tol | degree | rings | time [ms] | true error | estimate | honest |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|")
    for n, alpha in CASES:
        ref, t_ref = timed(lambda: analytic.solve_alpha(alpha, n, K, V), repeat)
        for tol in TOLS:
            prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, numerics=Numerics(tol=tol))
            # operators assembled fresh each time: the cost of a new solve, not of a repeated one
            sol, t = timed(lambda: (_fresh_operators(), bem_solutions(prob)[0])[1], repeat)
            err = true_error(sol, ref)
            true = max(err.values())
            est = max(sol.error_estimate[k] for k in NAMES)
            floor = 1e-13
            honest = true <= tol and (true <= floor or est <= 10 * true) and true <= 10 * est + floor
            rows.append((n, alpha, tol, t, true, est, honest, t_ref))
            lines.append(f"| {n} | {alpha} | {ref.gamma:.3f} | {tol:.0e} | {sol.degree} | {sol.rings} | "
                         f"{1e3 * t:.1f} | {true:.1e} | {est:.1e} | {'yes' if honest else 'NO'} |")
    return rows, "\n".join(lines)


def _solve_radius(tol, fresh=True):
    prob = Problem(PowerProfile(2), "alpha", 0.13, K=K, V=V, numerics=Numerics(tol=tol))
    if fresh:
        _fresh_operators()
    return bem_solutions(prob)[0]  # as `capbem solve` does the alpha control


def _evaluation():
    """One evaluation of the meniscus equations at the 1e-6 answer (the inner step of every Newton iteration)."""
    from capbem.equilibrium.newton import Evaluator

    sol = _solve_radius(1e-6, fresh=False)
    ev = Evaluator(sol.problem, sol.state.operator.basis)
    a, delta = sol.a, sol.b / sol.a - 1.0

    def fresh():
        ev._recent.clear()  # the Evaluator keeps its last evaluations: each call must compute one
        return ev.affine(a, delta)

    return lambda: [fresh() for _ in range(100)]


def _load_control():
    from capbem.equilibrium.loadroots import equilibria_at_load

    _fresh_operators()
    prob = Problem(PowerProfile(2), "Q", 0.0, K=K, V=V, numerics=Numerics(tol=1e-6))
    return equilibria_at_load(prob)


def _curve():
    _fresh_operators()
    prob = Problem(PowerProfile(2), "Q", 0.0, K=K, V=V, numerics=Numerics(tol=1e-6))
    return trace(prob, points=100)


def _map_points(count=6):
    """(``count`` points of examples/maps/n1_QK.toml along its diagonal, all its points), as `capbem map` runs them.

    On the diagonal no two points share a K, so none shares another's bracketing curve; the whole map
    has 12 points per K, which share theirs (capbem.apps.maps._shared_curve). Both start from empty caches.
    """
    import capbem.apps.maps as maps
    from capbem.scene.scene import load_scene

    scene = load_scene(os.path.join(os.path.dirname(__file__), "..", "examples", "maps", "n1_QK.toml"))
    xs, ys = scene.map.x.values(), scene.map.y.values()
    picks = np.linspace(0, len(xs) - 1, count).round().astype(int)

    def run(points):
        _fresh_operators()
        maps._SHARED.clear()
        return [maps.evaluate_point(scene, x, y) for x, y in points]

    every = [(x, y) for y in ys for x in xs]
    return (lambda: run([(xs[i], ys[i]) for i in picks])), (lambda: run(every)), len(every)


def goals_table(repeat):
    """Issue #16's table: each work, the issue's figure at its start, the median here now, the goal."""
    rows = []

    def row(work, before, fn, goal, per=1, unit="ms"):
        _, t = timed(fn, repeat)
        t /= per
        f = 1e3 if unit == "ms" else 1.0
        goal_text = f"<= {f * goal:.3g} {unit}" if math.isfinite(goal) else "-"
        rows.append(f"| {work} | {before} | {f * t:.3g} {unit} | {goal_text} | "
                    f"{('yes' if t <= goal else 'no') if math.isfinite(goal) else '-'} |")
        return t

    _solve_radius(1e-6)
    row("contact-radius control, tol 1e-6 (n = 2, alpha = 0.13, K = V = 1e-4)", "10 ms",
        lambda: _solve_radius(1e-6), 1e-3)
    row("the same, operators already assembled (a repeated or neighbouring solve)", "-",
        lambda: _solve_radius(1e-6, fresh=False), 1e-3)
    row("the same, tol 1e-10", "12 ms", lambda: _solve_radius(1e-10), 3e-3)
    row("the same, tol 1e-3", "10 ms", lambda: _solve_radius(1e-3), 0.3e-3)
    row("one evaluation of the meniscus equations at that solve (the inner step of every Newton iteration)", "-",
        _evaluation(), math.inf, per=100)
    row("load control with every root (n = 2, Q = 0, tol 1e-6)", "496 ms", _load_control, 20e-3)
    row("100-point curve with its pull-off, tol 1e-6 (n = 2)", "1.1 s", _curve, 0.1, unit="s")
    diagonal, whole, total = _map_points()
    row("map point (exact + simplified at a load), examples/maps/n1_QK.toml, 6 of its points, no two "
        "with the same K", "0.8 s", diagonal, 20e-3, per=6, unit="s")
    t = row(f"the whole map, {total} points serial (the 12 points of each K share their bracketing curve)",
            "113 s", whole, 5.0, unit="s")
    rows.append(f"| the same, per point | 0.8 s | {1e3 * t / total:.3g} ms | <= 20 ms | "
                f"{'yes' if t / total <= 20e-3 else 'no'} |")
    head = ["| work | at the issue's start | now (median) | goal | met |", "|---|---|---|---|---|"]
    return "\n".join(head + rows)


def rate_table():
    lines = ["| n | alpha | errors at degree 2, 4, 6, 8, 10 | decades per degree |", "|---|---|---|---|"]
    for n, alpha in CASES:
        ref = analytic.solve_alpha(alpha, n, K, V)
        errs = []
        for d in (2, 4, 6, 8, 10):
            prob = Problem(PowerProfile(n), "alpha", alpha, K=K, V=V, numerics=Numerics(degree=d))
            errs.append(max(true_error(solve_at(prob, initial_state(prob, alpha), check=False, stability=False),
                                       ref).values()))
        use = [i for i, e in enumerate(errs) if e > 1e-13]
        rate = -np.polyfit(np.array((2, 4, 6, 8, 10))[use], np.log10(np.array(errs)[use]), 1)[0] if len(use) > 1 else float("nan")
        lines.append(f"| {n} | {alpha} | " + ", ".join(f"{e:.1e}" for e in errs) + f" | {rate:.2f} |")
    return "\n".join(lines)


def curve_time(repeat):
    lines = ["| n | points | pull-off Q | series pull-off Q | rel. diff | time [s] |", "|---|---|---|---|---|---|"]
    for n in (1, 2, 3):
        prob = Problem(PowerProfile(n), "Q", 0.0, K=K, V=V, numerics=Numerics(tol=1e-6))
        curve, t = timed(lambda: (_fresh_operators(), trace(prob, points=100))[1], max(1, repeat // 2))
        ref = analytic.pulloff(n, K, V)
        lines.append(f"| {n} | 100 | {curve.pulloff.q:.8e} | {ref.Q:.8e} | {abs(curve.pulloff.q / ref.Q - 1):.1e} | {t:.2f} |")
    return "\n".join(lines)


def cli_time(repeat):
    """(first call with an empty numba cache, median cold process with a warm cache, bare numpy + scipy import)."""
    scene = os.path.join(os.path.dirname(__file__), "..", "examples", "paper_fig2.toml")
    cache = tempfile.mkdtemp(prefix="capbem-numba-")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    cmd = [sys.executable, "-m", "capbem.apps.cli", "solve", scene]
    bare = [sys.executable, "-c", "import numpy, scipy.special, scipy.optimize"]

    def wall(command):
        t = time.perf_counter()
        subprocess.run(command, env=env, check=True, capture_output=True)
        return time.perf_counter() - t

    first = wall(cmd)
    warm = float(np.median([wall(cmd) for _ in range(repeat)]))
    imports = float(np.median([wall(bare) for _ in range(repeat)]))
    shutil.rmtree(cache, ignore_errors=True)
    return first, warm, imports


def plot(rows, path):
    """Error against time: one line per case (colour), one marker per tolerance, the series' time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FormatStrFormatter

    markers = dict(zip(TOLS, ("o", "s", "^", "D")))
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    case_handles = []
    for k, (n, alpha) in enumerate(CASES):
        colour = f"C{k % 10}"
        pts = [(r[3] * 1e3, max(r[4], 1e-16), r[2]) for r in rows if r[0] == n and r[1] == alpha]
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "-", color=colour, lw=1)
        for t, e, tol in pts:
            ax.loglog(t, e, markers[tol], color=colour, ms=6, mfc="none" if tol == TOLS[0] else colour)
        case_handles.append(Line2D([], [], color=colour, lw=1, label=f"n={n}, alpha={alpha}"))
    t_ref = np.median([r[7] for r in rows]) * 1e3
    ax.axvline(t_ref, color="k", ls=":")
    case_handles.append(Line2D([], [], color="k", ls=":", label=f"series evaluation ({t_ref:.1f} ms)"))
    tol_handles = [Line2D([], [], ls="", marker=m, color="k", mfc="none" if tol == TOLS[0] else "k",
                          label=f"tol {tol:.0e}") for tol, m in markers.items()]
    # the times span about a decade: label the minor ticks too
    ax.xaxis.set_major_formatter(FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(FormatStrFormatter("%g"))
    ax.set_xlabel("wall time per solve [ms] (warm JIT, operators assembled fresh, median)")
    ax.set_ylabel("max relative error against the series")
    first = ax.legend(handles=case_handles, fontsize=7, loc="upper right", title="case (colour)",
                      title_fontsize=7)
    ax.add_artist(first)
    ax.legend(handles=tol_handles, fontsize=7, loc="lower left", title="tolerance (marker)", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", default=None)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--goals-only", action="store_true", help="print the goals table only")
    args = ap.parse_args()
    # warm the JIT and check accuracy once before timing
    prob = Problem(PowerProfile(1), "alpha", 0.1, K=K, V=V)
    sol = bem_solutions(prob)[0]
    assert max(true_error(sol, analytic.solve_alpha(0.1, 1, K, V)).values()) < 1e-8
    print("### Goals (issue #16)\n")
    print(goals_table(args.repeat))
    print()
    if args.goals_only:
        return
    rows, table = accuracy_table(args.repeat)
    print("### Accuracy against time (one solve at a given alpha, K = V = 1e-4)\n")
    print(table)
    print(f"\nhonest estimate (true <= tol, within 10x) in {sum(r[6] for r in rows)} of {len(rows)} rows\n")
    print("### Observed rate (explicit degree, error against the series)\n")
    print(rate_table())
    print("\n### Load curve with pull-off, tol = 1e-6\n")
    print(curve_time(args.repeat))
    first, warm, imports = cli_time(args.repeat)
    print(f"\n### CLI `capbem solve examples/paper_fig2.toml`\n\nfirst call (empty numba cache, "
          f"compilation included): {first:.1f} s; warm cache, cold process: {warm:.2f} s (median; goal "
          f"<= 0.6 s), {warm / imports:.1f}x a bare `import numpy, scipy.special, scipy.optimize` ({imports:.2f} s)")
    try:
        from peers import peer_table

        print("\n### FFT peer (dry Hertz)\n")
        print(peer_table(args.repeat))
    except ImportError as exc:
        print(f"\n(FFT peer table skipped: {exc}; pip install '.[peers]')")
    if args.plot:
        plot(rows, args.plot)
        print(f"\nplot: {args.plot}")
    print(f"\nmachine: {os.cpu_count()} cores, {sys.platform}, python {sys.version.split()[0]}")


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(__file__))
    main()
