"""Issue #16's goals timed on two checkouts at once, request by request: ratios that a machine whose speed
drifts cannot fake.

Plain script (not part of CI, a few minutes):

    git worktree add /tmp/capbem-old <rev>
    python benchmarks/compare_revisions.py /tmp/capbem-old [--new .] [--rounds 7] [--repeat 5]

This 2-core machine's speed moves by up to 1.5x within minutes, so two runs of
``accuracy_vs_time.py --goals-only`` one after the other can differ by more than a change does. Here
one worker process per checkout imports that checkout's capbem and its own
``benchmarks/accuracy_vs_time.py`` (so each times its own path, as its ``capbem solve`` does it), warms
every work once, and then the two take turns: for each round and each work the old worker times it
(median of ``--repeat`` calls), then the new one, the order swapped every other round. A work's
ratio is the median over the rounds of old / new within the round, both measured within seconds of
each other; the table gives it with its range, and each side's median time.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

WORKS = (
    ("solve, tol 1e-6, operators fresh", "solve", 1e-3),
    ("the same, operators cached", "cached", 1e-3),
    ("the same, tol 1e-10", "solve10", 3e-3),
    ("the same, tol 1e-3", "solve3", 0.3e-3),
    ("one evaluation of the meniscus equations", "evaluation", None),
    ("load control with every root", "load", 20e-3),
    ("100-point curve with its pull-off", "curve", 0.1),
    ("isolated map point (6 diagonal points of n1_QK, per point)", "map6", 20e-3),
    ("whole map n1_QK, 144 points, per point", "map", 20e-3),
)

# Runs inside each worker, in its checkout: the works of that checkout's accuracy_vs_time.py.
_WORKER = r"""
import json, sys, time
sys.path.insert(0, "benchmarks")
import numpy as np
import accuracy_vs_time as B

evaluation = B._evaluation()
diagonal, whole, total = B._map_points()
works = {
    "solve": (lambda: B._solve_radius(1e-6), 1),
    "cached": (lambda: B._solve_radius(1e-6, fresh=False), 1),
    "solve10": (lambda: B._solve_radius(1e-10), 1),
    "solve3": (lambda: B._solve_radius(1e-3), 1),
    "evaluation": (evaluation, 100),
    "load": (B._load_control, 1),
    "curve": (B._curve, 1),
    "map6": (diagonal, 6),
    "map": (whole, total),
}
for fn, _ in works.values():
    fn()
print("ready", flush=True)
for line in sys.stdin:
    name, repeat = line.split()
    fn, per = works[name]
    times = []
    for _ in range(int(repeat)):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    print(json.dumps(float(np.median(times)) / per), flush=True)
"""


def _worker(tree):
    env = dict(os.environ, PYTHONPATH=os.path.abspath(tree))
    proc = subprocess.Popen([sys.executable, "-c", _WORKER], cwd=tree, env=env, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    if proc.stdout.readline().strip() != "ready":
        raise SystemExit(f"the worker in {tree} did not start")
    return proc


def _ask(proc, name, repeat):
    proc.stdin.write(f"{name} {repeat}\n")
    proc.stdin.flush()
    return json.loads(proc.stdout.readline())


def _fmt(seconds):
    return f"{1e3 * seconds:.3g} ms" if seconds < 1.0 else f"{seconds:.3g} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", help="the checkout to compare against (a git worktree)")
    ap.add_argument("--new", default=".", help="the checkout measured (default: this one)")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    old, new = _worker(args.old), _worker(args.new)
    times = {key: ([], []) for _, key, _ in WORKS}
    for k in range(args.rounds):
        for _, key, _ in WORKS:
            repeat = 1 if key == "map" else args.repeat
            pair = (old, new) if k % 2 == 0 else (new, old)
            got = {id(p): _ask(p, key, repeat) for p in pair}
            times[key][0].append(got[id(old)])
            times[key][1].append(got[id(new)])
    for proc in (old, new):
        proc.stdin.close()
        proc.wait()
    print(f"{args.rounds} rounds, old = {args.old}, new = {args.new}; each time the median of {args.repeat} calls\n")
    print("| work | old | new | old / new (range over rounds) | goal | new meets it |")
    print("|---|---|---|---|---|---|")
    for label, key, goal in WORKS:
        t_old, t_new = times[key]
        ratios = [a / b for a, b in zip(t_old, t_new)]
        m_new = statistics.median(t_new)
        met = "-" if goal is None else ("yes" if m_new <= goal else "no")
        print(f"| {label} | {_fmt(statistics.median(t_old))} | {_fmt(m_new)} | {statistics.median(ratios):.2f} "
              f"({min(ratios):.2f}-{max(ratios):.2f}) | {'-' if goal is None else _fmt(goal)} | {met} |")


if __name__ == "__main__":
    main()
