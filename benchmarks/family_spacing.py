"""The law family's cost against its starting node spacing in ln m (docs/rough.md, "Starting spacing").

`python benchmarks/family_spacing.py` builds the exact and simplified families over the Kelvin parameters
of examples/rough_humidity.toml (m from 9.06e-4 at 90 % RH to 0.137 at 5 %) for each starting spacing and
prints a Markdown table: wall time, nodes after bisection, fresh check solves, measured error.
"""

import argparse
import time

import capbem.rough.family as family

# the example's reach: 8 nm over its smallest Kelvin gap (0.35 nm at 5 % RH), in reference units, and half again
REACH = 8e-9 / 2e-6 * (family.H_REF / 1.75e-4) * 1.5


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.25, 0.35, 0.5])
    args = ap.parse_args()
    print("| spacing in ln m | law | time [s] | nodes | check solves | measured error |")
    print("|---|---|---|---|---|---|")
    default = family._SPACING
    try:
        for spacing in args.spacings:
            family._SPACING = spacing
            for outer in (True, False):
                t0 = time.perf_counter()
                fam = family.build_family(outer, 9.06e-4, 0.137, REACH)
                print(f"| {spacing:g} | {'exact' if outer else 'simplified'} | {time.perf_counter() - t0:.1f} | "
                      f"{len(fam.nodes)} | {fam.midpoints} | {fam.error:.2g} |", flush=True)
    finally:
        family._SPACING = default


if __name__ == "__main__":
    main()
