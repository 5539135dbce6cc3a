"""The stress matrix (tests/stress_cases.py): each hard case converges to its
tolerance and passes its check, or raises the named error it should.
The slowest cases carry the ``slow`` marker, which CI still runs."""

import pytest

from stress_cases import CASES, run


@pytest.mark.parametrize(
    "case",
    [pytest.param(c, marks=pytest.mark.slow) if c["slow"] else c for c in CASES],
    ids=[c["name"] for c in CASES],
)
def test_stress_case(case):
    row = run(case)
    assert row["ok"], row["status"]
