"""The facade: solve, sweep and compare a scene; the Result, Curve, ForceCurve, QuantitySweep and RoughCurve they return.

Owns the user-facing functions (``run``), the structured results with their
SI and paper-variable dictionaries (``result``), the sweeps over a scene
quantity (``quantity_sweep``) and the rough-surface curves of a [surface]
scene (``rough``) and its pull-off against humidity (``rough_humidity``). It may import ``capbem.rough``,
``capbem.equilibrium``, ``capbem.series`` (for ``compare`` only),
``capbem.reference``, ``capbem.scene``, ``capbem.model``, ``capbem.calculus``,
``capbem.errors`` and ``capbem._version``, not ``capbem.bem``: solutions are
read through their own methods.
"""
