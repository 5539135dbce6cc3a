"""The dimensionless problem: what is being solved, independent of how.

Owns ``Problem``, ``Effects`` and ``Numerics`` (``problem``), the punch profiles
(``profiles``: duck-typed, each callable f(r) with r_max, smooth_in_r2, breakpoints, length_scale and
``compiled``; ``shape`` holds the one compiled evaluation of f and of the rigid-gap volume, which the
kernels of capbem.bem call too), the one SI <-> paper-variable boundary
(``units``), and the meniscus relations written once: Laplace's law (1.2), the
gap (1.1), the rigid-gap volume and the simplified start (``meniscus``).
It may import ``capbem.calculus`` and ``capbem.errors`` only.
"""
