"""Store, or check against a stored copy, `capbem solve --json` of every scene in examples/.

    python benchmarks/snapshot_examples.py --store DIR    # before a change
    python benchmarks/snapshot_examples.py --check DIR    # after it: every number equal

Numbers are compared exactly (the JSON's shortest round-trip repr, i.e. to the
last printed digit), except the wall time ``elapsed_s``; ``--rtol`` relaxes the
comparison for changes that are allowed to move results within their error.
Sweep scenes are run with `capbem sweep --json`.

``--within-tol`` is the check for a change of the numerics: every result may
move, but by no more than the accuracy both runs promise. A solve's error
estimate is at most the scene's ``tol`` (``numerics.tol``, 1e-8 when the scene
leaves it), and so each number must agree to 2 tol, relative to the largest
magnitude of its own kind in that output (the column of a CSV, the same key
across the JSON's records). Two kinds get the scale their error has:

* loads (Q, q, F_a, force, pull-off) cross zero and are sums of parts that
  cancel: all of them share one scale, the largest load in the output;
* the radius of a pull-off was located by the minimiser only to ~1e-7 relative
  before session 8 (the load is flat in the radius there), so the geometry of a
  pull-off state (the records under ``pulloff`` and the rows of a humidity
  sweep) is compared to max(2 tol, 2e-7). Its load keeps 2 tol. The same holds
  for the folds of a force-distance curve (its ``jumps`` and the curve's rows at
  their positions). Since session 8 both are located by a fit
  (``calculus.extremum``) to within their own estimates, which carry the
  location's error; the wider allowance stays for comparisons with outputs of
  earlier code (afm_force_distance at tol 1e-8: the snap-off radius was 1.0e-8
  off before the fit, 5.5e-10 after).

A rough surface's numbers come from its asperity tables, whose measured error
is at most 1e-6 (``ROUGH_TABLE_TOL``), so they are compared to 2e-6.

The solver's diagnostics (estimates, residuals, iterations, degrees, rings,
table and quadrature errors, table facts, timings) may move freely, and new
ones may appear.
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
IGNORED = {"elapsed_s", "seconds", "table_seconds", "family_seconds"}  # wall times
LOADS = {"Q", "q", "Fa", "fa", "force", "pulloff", "pulloff_force", "dissipated_work"}
PULLOFF_XATOL = 1e-7
DIAGNOSTICS = {"error_estimate", "residuals", "iterations", "degree", "rings", "history", "evaluations",
               "seconds", "table_seconds", "elapsed_s", "table_error", "quadrature_error", "table_nodes",
               "table_midpoints", "table_kind", "family_nodes", "family_m_range", "family_seconds", "family_error"}
#: A rough surface's numbers come from asperity tables whose measured error is at most 1e-6 (docs/rough.md).
ROUGH_TABLE_TOL = 1e-6


def run(scene, module):
    text = scene.read_text()
    with tempfile.TemporaryDirectory() as tmp:
        csv_path = pathlib.Path(tmp) / "curve.csv"
        extra = ["-o", str(csv_path)] if "[sweep]" in text else []
        command = "sweep" if extra else "solve"
        out = subprocess.run([sys.executable, "-m", module, command, str(scene), "--json", *extra],
                             capture_output=True, text=True, cwd=ROOT)
        table = csv_path.read_text() if csv_path.exists() else None
    # the scene echo holds absolute paths of table files: compare them relative to the checkout
    stdout = out.stdout.replace(str(ROOT), "<checkout>")
    try:
        parsed = json.loads(stdout) if out.returncode == 0 else None
    except json.JSONDecodeError:
        parsed = {"stdout": stdout}
    return {"exit": out.returncode, "json": parsed, "csv": table, "stderr": out.stderr.strip()}


def scene_tol(result):
    """The tolerance the scene asked for (numerics.tol; 1e-8, capbem's default, when absent)."""
    scene = (result.get("json") or {}).get("scene") or {}
    return float((scene.get("numerics") or {}).get("tol", 1e-8))


def magnitudes(tree, out=None, key=""):
    """The largest |value| per key (JSON) or per column (CSV), the scale of a within-tol comparison."""
    out = {} if out is None else out
    if isinstance(tree, dict):
        for k, v in tree.items():
            magnitudes(v, out, k)
    elif isinstance(tree, list):
        for v in tree:
            magnitudes(v, out, key)
    elif isinstance(tree, (int, float)) and not isinstance(tree, bool):
        out[key] = max(out.get(key, 0.0), abs(float(tree)))
    return out


def csv_rows(text):
    """A CSV table as {column: [values]} (comment lines skipped; non-numbers kept as strings)."""
    lines = [ln for ln in (text or "").splitlines() if ln and not ln.startswith("#")]
    if not lines:
        return {}
    head = lines[0].split(",")
    cols = {h: [] for h in head}
    for ln in lines[1:]:
        for h, v in zip(head, ln.split(",")):
            try:
                cols[h].append(float(v))
            except ValueError:
                cols[h].append(v)
    return cols


def within_tol(old, new, tol, scale, path="", key="", pulloff=False, folds=frozenset()):
    """Differences beyond the allowance of the module docstring; ``folds``: the positions of the curve's folds."""
    if isinstance(old, dict) and isinstance(new, dict):
        if _measured(old) != _measured(new):
            yield f"{path}: keys {sorted(old)} != {sorted(new)}"
        pulloff = pulloff or old.get("position") in folds
        for k in old.keys() & new.keys():
            if not _diagnostic(k):
                yield from within_tol(old[k], new[k], tol, scale, f"{path}.{k}", k,
                                      pulloff or k in ("pulloff", "jumps"), folds)
    elif isinstance(old, list) and isinstance(new, list):
        if key == "curve":
            old, new = _distinct_rows(old, tol), _distinct_rows(new, tol)
        if len(old) != len(new):
            yield f"{path}: {len(old)} items != {len(new)}"
        for i, (a, b) in enumerate(zip(old, new)):
            yield from within_tol(a, b, tol, scale, f"{path}[{i}]", key, pulloff, folds)
    elif isinstance(old, (int, float)) and isinstance(new, (int, float)) and not isinstance(old, bool):
        load = key in LOADS
        ref = max(scale.get("<loads>" if load else key, 0.0), abs(old), abs(new))
        allowed = 2.0 * (tol if load or not pulloff else max(tol, PULLOFF_XATOL)) * ref
        if abs(old - new) > allowed:
            yield f"{path}: {old!r} != {new!r} (|diff| / scale = {abs(old - new) / ref:.1e} > {allowed / ref:.0e})"
    elif old != new:
        yield f"{path}: {old!r} != {new!r}"


#: Outputs added since, absent from copies stored before: a load sweep's loads beyond pull-off (session 9),
#: whether a solution's estimate meets tol and those above it, a force curve's note on an unlocated pull-off
#: (session 11). Compared where both copies hold them.
ADDED = {"beyond_pulloff", "tol_met", "above_tol", "pulloff_note"}


def _diagnostic(key):
    """Whether ``key`` is a diagnostic, free to move or appear: one of DIAGNOSTICS, an error estimate's
    column (``q_error``: the rows of a force curve and the columns of a load curve carry them since session 9),
    or an output of ADDED."""
    return key in DIAGNOSTICS or key in ADDED or key.endswith("_error")


def _measured(record):
    """The keys of a record that are results, not diagnostics."""
    return {k for k in record if not _diagnostic(k)}


def _distinct_rows(rows, tol):
    """A force-distance curve without rows that repeat their predecessor's state.

    A node of the traced curve that falls within rounding of the end of the
    range is written once as a node and once as the range end; whether it does
    moves with the last digits of the trace, so such a repeat is not a change.
    """
    out = []
    for r in rows:
        prev = out[-1] if out else None
        if (prev is not None and isinstance(r, dict) and r.get("direction") == prev.get("direction")
                and all(isinstance(r.get(k), float) and isinstance(prev.get(k), float)
                        and abs(r[k] - prev[k]) <= 2 * tol * max(abs(r[k]), abs(prev[k])) for k in ("position", "q"))):
            continue
        out.append(r)
    return out


def _parsed_table(text):
    """A written table: JSON (rough-surface outputs) or CSV columns."""
    if text and text.lstrip().startswith("{"):
        out = json.loads(text)
        if isinstance(out.get("rows"), list) and isinstance(out.get("columns"), list):  # rows by column name
            out["rows"] = [dict(zip(out["columns"], r)) for r in out["rows"]]
        return out
    cols = csv_rows(text)
    if {"position", "direction"} <= cols.keys():  # a force-distance curve: compared row by row
        return {"curve": [dict(zip(cols, vals)) for vals in zip(*cols.values())]}
    return cols


def differences(old, new, rtol, path=""):
    """Every difference beyond ``rtol`` (relative; 0: exact), wall times aside."""
    if isinstance(old, dict) and isinstance(new, dict):
        if old.keys() - ADDED != new.keys() - ADDED:
            yield f"{path}: keys {sorted(old)} != {sorted(new)}"
        for k in old.keys() & new.keys():
            if k not in IGNORED:
                yield from differences(old[k], new[k], rtol, f"{path}.{k}")
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            yield f"{path}: {len(old)} items != {len(new)}"
        for i, (a, b) in enumerate(zip(old, new)):
            yield from differences(a, b, rtol, f"{path}[{i}]")
    elif isinstance(old, (int, float)) and isinstance(new, (int, float)) and not isinstance(old, bool):
        if abs(old - new) > rtol * max(abs(old), abs(new)):
            yield f"{path}: {old!r} != {new!r}"
    elif old != new:
        yield f"{path}: {old!r} != {new!r}"


def compare_exactly(old, new, rtol):
    """differences over a scene's JSON and its written table (parsed, so that its timings are left aside)."""
    for part, o, n in (("json", old.get("json"), new.get("json")),
                       ("csv", _parsed_table(old.get("csv")), _parsed_table(new.get("csv")))):
        yield from differences(o, n, rtol, part)


def compare_within_tol(old, new):
    """within_tol over a scene's JSON and its written table."""
    tol = scene_tol(old)
    if "surface" in ((old.get("json") or {}).get("scene") or {}) or '"kind": "rough' in (old.get("csv") or ""):
        tol = max(tol, ROUGH_TABLE_TOL)
    humidity = ((old.get("json") or {}).get("quantity") == "relative_humidity")
    jumps = (old.get("json") or {}).get("jumps") or []
    folds = frozenset(j["from"]["position"] for j in jumps if isinstance(j, dict) and "from" in j)
    for part, o, n in (("json", old.get("json"), new.get("json")),
                       ("csv", _parsed_table(old.get("csv")), _parsed_table(new.get("csv")))):
        scale = magnitudes(o)
        scale["<loads>"] = max((v for k, v in scale.items() if k in LOADS), default=0.0)
        yield from within_tol(o, n, tol, scale, part, pulloff=humidity, folds=folds)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--store", type=pathlib.Path)
    group.add_argument("--check", type=pathlib.Path)
    ap.add_argument("--against", type=pathlib.Path, default=None,
                    help="with --check: compare with this stored copy instead of running the scenes now")
    ap.add_argument("--rtol", type=float, default=0.0)
    ap.add_argument("--within-tol", action="store_true",
                    help="allow every number to move by 2 tol of its scene (a change of the numerics)")
    ap.add_argument("--cli-module", default="capbem.apps.cli", help="the CLI module to run (capbem.cli before 0.2)")
    args = ap.parse_args()
    scenes = sorted((ROOT / "examples").glob("*.toml"))
    if args.check:
        stored = json.loads((args.check / "examples.json").read_text())
        for s in scenes:
            if s.name not in stored:
                print(f"{s.name}: new since the stored copy, not compared")
        scenes = [s for s in scenes if s.name in stored]
    if args.check and args.against:
        results = json.loads((args.against / "examples.json").read_text())
    else:
        results = {s.name: run(s, args.cli_module) for s in scenes}
    if args.store:
        target = args.store / "examples.json"
        if target.exists():
            print(f"{target} exists: store into another directory, or remove it first", file=sys.stderr)
            return 2
        args.store.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(results, indent=1))
        tmp.replace(target)  # whole or absent
        print(f"stored {len(results)} scenes in {args.store / 'examples.json'}")
        return 0
    bad = 0
    for name in sorted(stored.keys()):
        if args.within_tol:
            diffs = list(compare_within_tol(stored[name], results.get(name)))
        else:
            diffs = list(compare_exactly(stored[name], results.get(name) or {}, args.rtol))
        bad += bool(diffs)
        print(f"{name}: {'same' if not diffs else 'DIFFERENT'}")
        for d in diffs[:10]:
            print("   ", d)
    how = "within 2 tol of each scene" if args.within_tol else f"rtol = {args.rtol:g}"
    print(f"{len(stored) - bad} of {len(stored)} scenes unchanged ({how})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
