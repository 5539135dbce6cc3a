"""Random problems solve or fail by name (``random_cases.py``): all 240, on every run (about 6 s).

Reference: the outcome classes themselves. A drawn problem either solves, or raises NoEquilibrium with a
physical reason; any other exception is a defect. Before 5151f6c (session 8's start in log delta, 4b93d98)
20 of them stopped with a ConvergenceError at the start's bracket (1b03490, before it: 2, which solve now).
"""

import pytest

from random_cases import cases, outcome

SAMPLE = cases()


@pytest.mark.parametrize("case", SAMPLE, ids=lambda c: f"{c.index}-{c.profile}-{c.problem.control}")
def test_a_drawn_problem_solves_or_has_no_equilibrium(case):
    kind, detail = outcome(case)
    assert kind in ("ok", "NoEquilibrium"), detail
    if kind == "ok":
        assert detail and all(a > 0 for a in detail)
