"""The facade: solve, sweep and compare a scene; the Result, Curve and ForceCurve they return.

Owns the user-facing functions (``run``) and the structured results with their
SI and paper-variable dictionaries (``result``). It may import
``capbem.equilibrium``, ``capbem.series`` (for ``compare`` only),
``capbem.reference``, ``capbem.scene``, ``capbem.model``, ``capbem.calculus``,
``capbem.errors`` and ``capbem._version``, not ``capbem.bem``: solutions are
read through their own methods.
"""
