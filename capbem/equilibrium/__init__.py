"""Nonlinear equilibria: Newton on (a, b, p0), the degree ladder, stability, continuation, force-distance.

Owns the residuals of (1.2), (1.6), (1.7) on one discretisation and their
damped Newton loop (``newton``, compiled with its evaluations in ``newton_kernel``; ``steps`` the small solve on plain floats), the ladder of rising degree with its error
estimate and the ``Solution`` it returns (``ladder``), the independent residual
re-check (``residuals``), dq/da and its sign (``stability``), load curves and the
pull-off (``continuation``), all roots at a load (``loadroots``), the final solve at a root
of a control with its error carried into the radius (``rootsolve``), the
separated liquid bridge (``bridge``), the bridge and contact branches as one
force-approach curve with approach and spring controls (``approach``), its folds and
extrema located between points (``folds``) and the
approach-retract path with its jumps (``path``). It may import ``capbem.bem``, ``capbem.model``,
``capbem.calculus`` and ``capbem.errors``, never ``capbem.series`` or
``capbem.reference``: the BEM answer must stay independent of what it is
checked against.
"""
