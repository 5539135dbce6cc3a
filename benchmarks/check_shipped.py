"""Recompute the shipped regime maps and compare them with docs/regimes/*.csv within their tolerance.

Plain script (not part of CI), run after a change of the numerics:

    python benchmarks/check_shipped.py [--maps n1_QK,n2_QV] [--workers 2]

Each map scene examples/maps/<name>.toml is recomputed into a temporary CSV
with `capbem map`'s engine and compared row by row with the shipped CSV: the
status must be the same, the message the same once its numbers are masked, the
scene digest the same (the ``code`` digest is not compared: it changes with the numerics), and
every number within 2 tol of the scene (``numerics.tol``): relative to the
column's largest magnitude, and for a ``*_rel_diff`` column (a difference of two
solves, each within tol) absolutely, 2 tol (1 + |value|). The examples' outputs
are checked the same way by ``snapshot_examples.py --within-tol``; the figures
draw from those solves, and the stress matrix is regenerated with
``stress_matrix.py`` and read in its diff.
"""

import argparse
import os
import re
import sys
import tempfile

from capbem.apps.maps import read_map, run_map
from capbem.scene.scene import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NUMBER = re.compile(r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?")


def _rows(path):
    """(header, rows by (ix, iy)) without the ``code`` column: a change of the numerics, which this script checks,
    changes it by design, and CSVs shipped before the column have none."""
    header, rows = read_map(path)
    return [h for h in header if h != "code"], {(r["ix"], r["iy"]): r for r in rows}


def _number(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def compare(shipped, fresh, tol):
    """Differences between two map CSVs (see the module docstring)."""
    head_a, a = _rows(shipped)
    head_b, b = _rows(fresh)
    if head_a != head_b or a.keys() != b.keys():
        yield f"columns or points differ: {head_a} vs {head_b}, {len(a)} vs {len(b)} points"
        return
    scale = {h: max((abs(_number(r[h])) for r in a.values() if _number(r[h]) is not None), default=0.0)
             for h in head_a}
    for key, ra in sorted(a.items()):
        rb = b[key]
        if ra["status"] != rb["status"] or NUMBER.sub("#", ra["message"]) != NUMBER.sub("#", rb["message"]):
            yield f"{key}: {ra['status']} {ra['message']!r} != {rb['status']} {rb['message']!r}"
            continue
        for h in head_a:
            x, y = _number(ra[h]), _number(rb[h])
            if x is None or y is None or h in ("ix", "iy"):
                if ra[h] != rb[h] and h not in ("message",):
                    yield f"{key} {h}: {ra[h]!r} != {rb[h]!r}"
                continue
            allowed = 2 * tol * (1 + abs(x)) if h.endswith("_rel_diff") else 2 * tol * max(scale[h], abs(x), abs(y))
            if abs(x - y) > allowed:
                yield f"{key} {h}: {x!r} != {y!r} (|diff| {abs(x - y):.1e} > {allowed:.1e})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", default=None, help="comma-separated map names (default: every map)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    names = args.maps.split(",") if args.maps else sorted(
        f[:-5] for f in os.listdir(os.path.join(ROOT, "examples", "maps")) if f.endswith(".toml"))
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            scene = load_scene(os.path.join(ROOT, "examples", "maps", f"{name}.toml"))
            fresh = os.path.join(tmp, f"{name}.csv")
            run_map(scene, fresh, workers=args.workers)
            diffs = list(compare(os.path.join(ROOT, "docs", "regimes", f"{name}.csv"), fresh, scene.numerics.tol))
            bad += bool(diffs)
            print(f"{name}: {'unchanged within 2 tol' if not diffs else f'{len(diffs)} DIFFERENCES'}"
                  f" (tol = {scene.numerics.tol:g})")
            for d in diffs[:8]:
                print("   ", d)
    print(f"{len(names) - bad} of {len(names)} maps unchanged within their tolerance")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
