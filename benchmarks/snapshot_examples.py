"""Store, or check against a stored copy, `capbem solve --json` of every scene in examples/.

    python benchmarks/snapshot_examples.py --store DIR    # before a change
    python benchmarks/snapshot_examples.py --check DIR    # after it: every number equal

Numbers are compared exactly (the JSON's shortest round-trip repr, i.e. to the
last printed digit), except the wall time ``elapsed_s``; ``--rtol`` relaxes the
comparison for changes that are allowed to move results within their error.
Sweep scenes are run with `capbem sweep --json`.
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
IGNORED = {"elapsed_s"}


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
    return {"exit": out.returncode, "json": json.loads(stdout) if out.returncode == 0 else None,
            "csv": table, "stderr": out.stderr.strip()}


def differences(old, new, rtol, path=""):
    if isinstance(old, dict) and isinstance(new, dict):
        if old.keys() != new.keys():
            yield f"{path}: keys {sorted(old)} != {sorted(new)}"
        for k in old.keys() & new.keys():
            if k not in IGNORED:
                yield from differences(old[k], new[k], rtol, f"{path}.{k}")
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            yield f"{path}: {len(old)} items != {len(new)}"
        for i, (a, b) in enumerate(zip(old, new)):
            yield from differences(a, b, rtol, f"{path}[{i}]")
    elif isinstance(old, float) and isinstance(new, (int, float)):
        if abs(old - new) > rtol * max(abs(old), abs(new)):
            yield f"{path}: {old!r} != {new!r}"
    elif old != new:
        yield f"{path}: {old!r} != {new!r}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = ap.add_mutually_exclusive_group(required=True)
    group.add_argument("--store", type=pathlib.Path)
    group.add_argument("--check", type=pathlib.Path)
    ap.add_argument("--rtol", type=float, default=0.0)
    ap.add_argument("--cli-module", default="capbem.apps.cli", help="the CLI module to run (capbem.cli before 0.2)")
    args = ap.parse_args()
    scenes = sorted((ROOT / "examples").glob("*.toml"))
    if args.check:
        stored = json.loads((args.check / "examples.json").read_text())
        for s in scenes:
            if s.name not in stored:
                print(f"{s.name}: new since the stored copy, not compared")
        scenes = [s for s in scenes if s.name in stored]
    results = {s.name: run(s, args.cli_module) for s in scenes}
    if args.store:
        args.store.mkdir(parents=True, exist_ok=True)
        (args.store / "examples.json").write_text(json.dumps(results, indent=1))
        print(f"stored {len(results)} scenes in {args.store / 'examples.json'}")
        return 0
    bad = 0
    for name in sorted(stored.keys()):
        diffs = list(differences(stored[name], results.get(name), args.rtol))
        bad += bool(diffs)
        print(f"{name}: {'same' if not diffs else 'DIFFERENT'}")
        for d in diffs[:10]:
            print("   ", d)
    print(f"{len(stored) - bad} of {len(stored)} scenes unchanged (rtol = {args.rtol:g})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
