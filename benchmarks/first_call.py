"""The first call after install: `capbem solve examples/paper_fig2.toml` with an empty numba cache.

    python benchmarks/first_call.py --runs 5                       # this checkout
    python benchmarks/first_call.py --runs 5 /path/to/old/checkout # turn by turn against another

Each run is a new process with its own empty NUMBA_CACHE_DIR, so it compiles every kernel the
scene needs, as the first call after `pip install` does. With a second checkout the two alternate
run by run (its capbem imported through PYTHONPATH), so that a slow spell of the machine falls on
both. Prints the Markdown table of the wall times and their medians, and of the CPU time
(user + system of the child), which other load on the machine moves less than the wall time.
"""

import argparse
import os
import pathlib
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _children_cpu():
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def first_call(checkout):
    """(wall, CPU) seconds of one `capbem solve` with an empty numba cache, capbem taken from ``checkout``."""
    cache = tempfile.mkdtemp(prefix="capbem-numba-")
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(checkout))
    scene = ROOT / "examples" / "paper_fig2.toml"
    try:
        t, cpu = time.perf_counter(), _children_cpu()
        subprocess.run([sys.executable, "-m", "capbem.apps.cli", "solve", str(scene)], env=env, check=True,
                       capture_output=True, cwd=tempfile.gettempdir())
        return time.perf_counter() - t, _children_cpu() - cpu
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", nargs="?", type=pathlib.Path, help="another checkout to compare with")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error(f"--runs must be at least 1, got {args.runs}")
    checkouts = [("this checkout", ROOT)] + ([("other", args.other.resolve())] if args.other else [])
    for _, path in checkouts:
        if not (path / "capbem" / "__init__.py").is_file():
            parser.error(f"{path} holds no capbem/ package")
    times = {label: [] for label, _ in checkouts}
    for _ in range(args.runs):
        for label, path in checkouts:
            times[label].append(first_call(path))
    print("| checkout | wall, runs [s] | median wall [s] | CPU, runs [s] | median CPU [s] |")
    print("|---|---|---|---|---|")
    for label, path in checkouts:
        wall, cpu = zip(*times[label])
        print(f"| {label} ({path}) | {', '.join(f'{t:.2f}' for t in wall)} | {statistics.median(wall):.2f} | "
              f"{', '.join(f'{t:.2f}' for t in cpu)} | {statistics.median(cpu):.2f} |")


if __name__ == "__main__":
    main()
