"""The facade: solve, sweep and compare a scene; the Result and Curve they return.

Owns the user-facing functions (``run``) and the structured results with their
SI and paper-variable dictionaries (``result``). It may import
``capbem.equilibrium``, ``capbem.series`` (for ``compare`` only),
``capbem.scene``, ``capbem.model``, ``capbem.calculus`` and ``capbem.errors``,
not ``capbem.bem``: solutions are read through their own methods.
"""
