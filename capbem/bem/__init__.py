"""The linear boundary-element method of (1.5): rings, kernels, the factorised contact operator.

Owns the numba kernels on plain float arrays, compiled with the one set of
options in ``capbem.calculus.jit`` (``elliptic`` for the elliptic integrals and the disk
displacement (2.3), ``kernels`` for influence coefficients and moments,
``linalg`` for the LU factorisation), the graded ring meshes (``mesh``), the
weighted Legendre ring basis (``basis``) and the collocated smooth-punch
contact operator whose response is affine in p0 (``operator``). It is linear:
no Newton, no continuation. It may import ``capbem.model``,
``capbem.calculus`` and ``capbem.errors``, never ``capbem.series``.
"""
