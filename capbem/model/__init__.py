"""The dimensionless problem: what is being solved, independent of how.

Owns ``Problem``, ``Effects`` and ``Numerics`` (``problem``), the punch profiles
and their protocol (``profiles``), the one SI <-> paper-variable boundary
(``units``), and the meniscus relations written once: Laplace's law (1.2), the
gap (1.1), the rigid-gap volume and the simplified start (``meniscus``).
It may import ``capbem.calculus`` and ``capbem.errors`` only.
"""
