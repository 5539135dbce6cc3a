"""The parameters ``capbem fit`` varies: the one map of an unbounded x onto each parameter's domain.

Each :class:`Parameter` maps the optimiser's variable x (any real; x = 0 at the start) onto its
value, strictly inside the domain of the scene quantity (``SceneQuantity.lo``, ``hi``:
n in (0.5, N_MAX], contact_angle in [0, 90), relative_humidity in (0, 1), the positive
quantities > 0), so that no trial point of the fit, its Jacobian or its step check can leave it:

* no bound (``offset``, ``baseline``): value = start + scale x;
* a lower bound only: value = lo + (start - lo) e^x (for lo = 0, x = ln(value / start));
* an upper bound only: value = hi - (hi - start) e^-x;
* both: value = lo + (hi - lo) / (1 + e^-(x + x0)), x0 the logit of the start's place in (lo, hi).

The map never reaches an end, open or closed (in floating point it stops one ulp inside), so a
start on a closed end (contact_angle = 0, n = N_MAX) is refused. Its derivative
(:meth:`Parameter.dvalue`) carries the standard error from x into the parameter's own units.
The comparison fits' search bounds (``box``) are a separate, narrower region, handed to trf as
bounds in x.
"""

import math

import numpy as np

from capbem.errors import SceneError

__all__ = ["SPREAD", "EDGE", "Parameter", "parameters_for"]

SPREAD = 1e3
EDGE = 1e-6  # a bounded parameter whose map's slope fell below EDGE of its slope at the start is at the edge
_EXP_MAX = 700.0  # e^700 is finite: beyond it the map is at its end in floating point anyway


class Parameter:
    """One fitted parameter: x -> value onto ``domain`` (module docstring); ``box`` the trf bounds (values).

    ``lo``, ``hi``: the box in x (-inf, inf when open). ``scale`` is the step of the unbounded map.
    """

    def __init__(self, name, start, scale=None, box=(None, None), domain=(None, None), what=None):
        self.name, self.start, self.scale = name, float(start), scale
        self.dlo, self.dhi = (None if d is None else float(d) for d in domain)
        self.what = what or _interval(self.dlo, self.dhi)
        inside = (self.dlo is None or self.start > self.dlo) and (self.dhi is None or self.start < self.dhi)
        if not (math.isfinite(self.start) and inside):
            raise SceneError(f"{name} starts at {start!r}, not strictly inside its domain {self.what}: the fit maps "
                             "onto the inside of it, so give the scene a start inside", key="--fit")
        if self.dlo is None and self.dhi is None and not scale:
            raise SceneError(f"{name}: an unbounded parameter needs a scale (got {scale!r})", key="--fit")
        if self.dlo is not None and self.dhi is not None:
            u = (self.start - self.dlo) / (self.dhi - self.dlo)
            self._x0 = math.log(u / (1.0 - u))
        self.lo, self.hi = (self.x_of(v) if v is not None else s * math.inf for v, s in zip(box, (-1, 1)))

    def value(self, x):
        """The parameter at x: the one map, strictly inside the domain."""
        lo, hi, x = self.dlo, self.dhi, float(x)
        if lo is None and hi is None:
            return self.start + self.scale * x
        if hi is None:
            v = lo + (self.start - lo) * math.exp(min(x, _EXP_MAX))
        elif lo is None:
            v = hi - (hi - self.start) * math.exp(min(-x, _EXP_MAX))
        else:
            t = max(-_EXP_MAX, min(x + self._x0, _EXP_MAX))  # each side from its own end: no cancellation
            v = hi - (hi - lo) / (1.0 + math.exp(t)) if t >= 0 else lo + (hi - lo) / (1.0 + math.exp(-t))
        if lo is not None:
            v = max(v, math.nextafter(lo, math.inf))
        return v if hi is None else min(v, math.nextafter(hi, -math.inf))

    def dvalue(self, x):
        """d value / dx at x: what carries a standard error in x into the parameter's own units."""
        lo, hi = self.dlo, self.dhi
        if lo is None and hi is None:
            return self.scale
        v = self.value(x)
        if hi is None:
            return v - lo
        if lo is None:
            return hi - v
        return (v - lo) * (hi - v) / (hi - lo)

    def x_of(self, v):
        """The inverse map (-inf or inf at and beyond an end)."""
        lo, hi, v = self.dlo, self.dhi, float(v)
        if lo is None and hi is None:
            return (v - self.start) / self.scale
        if lo is not None and v <= lo:
            return -math.inf
        if hi is not None and v >= hi:
            return math.inf
        if hi is None:
            return math.log((v - lo) / (self.start - lo))
        if lo is None:
            return -math.log((hi - v) / (hi - self.start))
        return math.log((v - lo) / (hi - v)) - self._x0

    def at_edge(self, x):
        """Whether the value at x has run against an end of its domain (the map's slope below EDGE of the start's)."""
        bounded = self.dlo is not None or self.dhi is not None
        return bounded and abs(self.dvalue(x)) < EDGE * abs(self.dvalue(0.0))

    def describe(self):
        """The map, as the fit's JSON states it."""
        if self.dlo is None and self.dhi is None:
            return f"start + {self.scale:g} x"
        if self.dhi is None:
            return "start e^x" if self.dlo == 0 else f"{self.dlo:g} + (start - {self.dlo:g}) e^x"
        if self.dlo is None:
            return f"{self.dhi:g} - ({self.dhi:g} - start) e^-x"
        return f"logistic onto ({self.dlo:g}, {self.dhi:g})"


def _interval(lo, hi):
    if lo is None and hi is None:
        return "any finite value"
    return f"({'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'})"


def parameters_for(scene, data, names, start=None, bounded=False):
    """Parameters for ``names`` started from the scene's values (``start`` overrides: {name: value}).

    Each scene quantity is mapped onto its domain (module docstring). ``bounded`` (the comparison
    fits) adds a search box: a positive quantity within a factor ``SPREAD`` of the scene's value, the
    contact point (``offset``) within the data's positions widened by half their span, the
    ``baseline`` within one force span; a start outside the box is moved onto it.
    """
    out = []
    for name in names:
        s = _scene_start(scene, name)
        box = _box(name, s, data) if bounded else (None, None)
        if start and name in start:
            s = min(max(start[name], -np.inf if box[0] is None else box[0]), np.inf if box[1] is None else box[1])
        if name in ("offset", "baseline"):
            span = float(np.ptp(data.x if name == "offset" else data.y)) or 1.0
            out.append(Parameter(name, s, 0.01 * span, box))
        else:
            q = _quantity(name)
            out.append(Parameter(name, s, None, box, (q.lo, q.hi), q.domain()))
    return out


def _quantity(name):
    from capbem.scene.sections import scene_quantity

    return scene_quantity(name)


def _box(name, s, data):
    """The search box (lo, hi) of a comparison fit (:func:`parameters_for`); None where its domain bounds it."""
    if name == "offset":
        span = float(np.ptp(data.x))
        return float(np.min(data.x)) - 0.5 * span, float(np.max(data.x)) + 0.5 * span
    if name == "baseline":
        span = float(np.ptp(data.y))
        return -span, span
    q = _quantity(name)
    if q.lo == 0 and q.hi is None:  # a positive quantity
        return s / SPREAD, s * SPREAD
    return None, None


def _scene_start(scene, name):
    """The scene's value of ``name`` (0 for the nuisance parameters)."""
    if name == "offset" or name == "baseline":
        return 0.0
    q = _quantity(name)
    table, key = q.field.split(".")
    s = scene.to_dict().get(table, {}).get(q.key(scene.units) or key)  # a paper scene keeps K, V, P0
    if s is None and name == "reduced_modulus":
        s = scene.solid.reduced_modulus
    if s is None:
        raise SceneError(f"{name} has no value in the scene to start from", key="--fit", source=scene.source)
    return s
