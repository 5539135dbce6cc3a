"""Rough surfaces: Greenwood-Williamson sums of capbem's single-asperity law, with menisci.

Owns the tabulated asperity laws (``table``: capbem's exact and simplified
retract-branch law of one summit at a Kelvin pressure, interpolated with a
measured error; ``family``: the same law over its Kelvin parameter, one table
for every summit radius, modulus and humidity by the Hertz similarity; ``laws``: those and the closed-form rigid-meniscus and dry
Hertz laws, per summit radius, in SI), and the summit-height statistics, their
quadrature and the force-separation sum over the summits with its contact and
wetted areas, counts and flooded fraction (``gw``), and the summit finder of a
measured topography read through SurfaceTopography (``summits``). It may import
``capbem.equilibrium``, ``capbem.reference``, ``capbem.model``,
``capbem.calculus`` and ``capbem.errors``; it reads no scene (the facade
``capbem.api.rough`` hands it numbers and Problems).
"""

from capbem.rough.table import LawTable, Piece, build_table

__all__ = ["LawTable", "Piece", "build_table"]
