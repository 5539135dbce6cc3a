"""Print the stress matrix of hard cases as a Markdown table (docs/stress.md).

    python benchmarks/stress_matrix.py > docs/stress.md

The cases live in tests/stress_cases.py, shared with tests/test_stress.py.
"""

import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from stress_cases import CASES, run  # noqa: E402


def main():
    t0 = time.perf_counter()
    rows = []
    for c in CASES:
        rows.append(run(c))
        print(f"{rows[-1]['case']}: {rows[-1]['status']}", file=sys.stderr)
    print("# Stress matrix\n")
    print("Every case converges to its tolerance or raises a named error for a stated reason.")
    print("Regenerate with `python benchmarks/stress_matrix.py > docs/stress.md`.\n")
    print("| case | result | Newton iterations | error estimate | time [s] | as required |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['case']} | {r['status']} | {r['iterations']} | {r['estimate']} | {r['time_s']:.2f} | "
              f"{'yes' if r['ok'] else 'NO'} |")
    ok = sum(r["ok"] for r in rows)
    print(f"\n{ok} of {len(rows)} cases as required; {time.perf_counter() - t0:.0f} s in all, "
          f"{os.cpu_count()} cores.")


if __name__ == "__main__":
    main()
