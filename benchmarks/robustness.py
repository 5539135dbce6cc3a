"""Outcomes of the drawn problems of tests/random_cases.py, for this checkout and optionally another.

    python benchmarks/robustness.py                          # counts for this checkout
    python benchmarks/robustness.py /path/to/other/checkout  # and the cases whose outcome differs

Each checkout runs in its own process (its capbem through PYTHONPATH; the cases always from this
checkout's tests/). Prints a Markdown table of the outcome counts, then every case whose class (ok,
NoEquilibrium, another exception) differs between the two, or whose contact radii differ by more than
1e-5 relative (both solve to tol 1e-6).
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
WORKER = """
import json, sys
from random_cases import cases, outcome
print(json.dumps([[c.index, c.profile, c.problem.control, *outcome(c)] for c in cases()]))
"""


def outcomes(checkout):
    """[index, profile, control, kind, detail] for every case, capbem taken from ``checkout``."""
    env = dict(os.environ, PYTHONPATH=f"{checkout}{os.pathsep}{ROOT / 'tests'}")
    # from a neutral directory: `python -c` puts the working directory first on sys.path
    done = subprocess.run([sys.executable, "-c", WORKER], env=env, check=True, capture_output=True, text=True,
                          cwd=tempfile.gettempdir())
    return json.loads(done.stdout)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", nargs="?", type=pathlib.Path, help="another checkout to compare with")
    args = parser.parse_args(argv)
    runs = {"this checkout": outcomes(ROOT)}
    if args.other:
        if not (args.other / "capbem" / "__init__.py").is_file():
            parser.error(f"{args.other} holds no capbem/ package")
        runs["other"] = outcomes(args.other.resolve())
    kinds = sorted({row[3] for rows in runs.values() for row in rows})
    print("| checkout | " + " | ".join(kinds) + " |")
    print("|---|" + "---|" * len(kinds))
    for label, rows in runs.items():
        print(f"| {label} | " + " | ".join(str(sum(r[3] == k for r in rows)) for k in kinds) + " |")
    if args.other:
        print()
        for new, old in zip(runs["this checkout"], runs["other"]):
            same = new[3] == old[3] and (new[3] != "ok" or len(new[4]) == len(old[4]) and all(
                abs(x - y) <= 1e-5 * abs(y) for x, y in zip(new[4], old[4])))
            if not same:
                print(f"- case {new[0]} ({new[1]}, {new[2]}): this {new[3]} {str(new[4])[:60]}; "
                      f"other {old[3]} {str(old[4])[:60]}")


if __name__ == "__main__":
    main()
