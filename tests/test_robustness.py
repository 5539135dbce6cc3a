"""Random problems solve or fail by name (``random_cases.py``): 240 drawn and 60 extreme, every run (about 10 s).

Reference: the outcome classes themselves. A drawn problem either solves, or raises NoEquilibrium with a
physical reason; any other exception is a defect. Before 5151f6c (session 8's start in log delta, 4b93d98)
20 of them stopped with a ConvergenceError at the start's bracket (1b03490, before it: 2, which solve now).
"""

import pytest

from random_cases import cases, extreme_cases, outcome

SAMPLE = cases()
EXTREME = extreme_cases()  # the second draw: K, V over 1e-8..1e-1, cos(theta) to 1e-3, n to 6 (about 4 s)


DRAWS = [pytest.param(c, id=f"{draw}{c.index}-{c.profile}-{c.problem.control}")
         for draw, group in (("", SAMPLE), ("extreme-", EXTREME)) for c in group]


@pytest.mark.parametrize("case", DRAWS)
def test_a_drawn_problem_solves_or_has_no_equilibrium(case):
    kind, detail = outcome(case)
    assert kind in ("ok", "NoEquilibrium"), detail
    if kind == "ok":
        assert detail and all(a > 0 for a in detail)
