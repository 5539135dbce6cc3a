"""Closed-form reference solutions, kept apart from the solvers (like ContactMechanics' ReferenceSolutions).

Owns the independent formulas the BEM results are checked against: the
half-space displacement of a uniform disk pressure (``disk``), the separated
liquid bridge between a power-law punch and a flat, rigid, to first order in
the compliance and exact within the thin-gap model, with its touch-down and
rupture separations (``bridge``), and the Maugis-Dugdale sphere with its JKR
and DMT limits (``maugis``). Pure functions on floats in capbem's paper units
(or Maugis' own); it imports only math, ``capbem.calculus`` (the one root
finder) and ``capbem.errors``, never the BEM path or the series.
"""

from capbem.reference.bridge import (
    axis_gap,
    bridge_smallness,
    elastic_bridge,
    elastic_bridge_first_order,
    kelvin_gap,
    rigid_bridge,
    rupture_separation,
    touchdown_first_order,
    touchdown_separation,
)
from capbem.reference.disk import DISK_AXIS, DISK_EDGE, DISK_MOMENT, disk_integral, ellipk_ellipe
from capbem.reference.maugis import (
    dmt_load_approach,
    jkr_load_approach,
    maugis_scales,
    md_gap,
    md_load_approach,
    md_paper,
    md_ratio,
    md_state,
)

__all__ = [
    "DISK_AXIS",
    "DISK_EDGE",
    "DISK_MOMENT",
    "axis_gap",
    "bridge_smallness",
    "disk_integral",
    "dmt_load_approach",
    "elastic_bridge",
    "elastic_bridge_first_order",
    "ellipk_ellipe",
    "jkr_load_approach",
    "kelvin_gap",
    "maugis_scales",
    "md_gap",
    "md_load_approach",
    "md_paper",
    "md_ratio",
    "md_state",
    "rigid_bridge",
    "rupture_separation",
    "touchdown_first_order",
    "touchdown_separation",
]
