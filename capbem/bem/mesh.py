"""Radial ring meshes on the contact disk, in units of the contact radius.

The pressure unknown lives on [0, 1]. Three features set the mesh:

* the meniscus edge b = 1 + delta (delta = b/a - 1). The effective punch
  seen by the contact carries the log singularity of E(r/b) at r = b, so the
  rings are graded geometrically toward rho = 1 until the last one is about
  delta wide (hp-grading: each ring sits a fixed fraction of its length away
  from the singularity, so every ring converges at the same geometric rate);
* profiles that are not smooth in r**2 (odd or fractional powers, tables),
  whose pressure is singular at the axis; rings are graded toward rho = 0;
* the breakpoints of a piecewise profile (the knots of a table's spline):
  ring edges are put on them, so that the profile is one analytic piece on
  every ring and the pressure's kinks sit at ring edges, where a basis that is
  discontinuous across edges does not feel them.

The square-root behaviour at the contact edge itself is carried exactly by the
weighted basis (see :mod:`capbem.bem.basis`), so it needs no grading.
"""

from dataclasses import dataclass
from functools import lru_cache
import math

import numpy as np

__all__ = ["RingMesh", "contact_mesh", "uniform_mesh", "unresolved"]

# A breakpoint closer to a ring's edge than this fraction of the ring's width is left inside the ring: its
# kink then spans a sliver, and the values converge as on a mesh with an edge on it (measured on the AFM
# tip of examples/, every knot 0.01 ... 0.2 of its ring's width off its edge: q within 1e-11 at degree 12,
# against 1e-6 for knots mid-ring); an edge there would only add a needlessly thin ring.
_SNAP = 0.05
# At most this many breakpoints become edges (evenly thinned beyond): each one is a ring of degree + 1
# unknowns, and the solve's cost grows with their square. The rest are reported by :func:`unresolved`.
_MAX_BREAKPOINTS = 64


@dataclass(frozen=True)
class RingMesh:
    """Ring edges 0 = e_0 < ... < e_N = 1 (units of the contact radius)."""

    edges: tuple

    def __post_init__(self):
        e = np.asarray(self.edges, dtype=float)
        if e.ndim != 1 or e.size < 2 or e[0] != 0.0 or e[-1] != 1.0 or np.any(np.diff(e) <= 0):
            raise ValueError("ring edges must increase strictly from 0 to 1")
        object.__setattr__(self, "edges", tuple(float(x) for x in e))

    @property
    def rings(self):
        return len(self.edges) - 1

    def array(self):
        return np.asarray(self.edges)


def uniform_mesh(rings):
    """``rings`` equal rings on [0, 1]."""
    return RingMesh(tuple(np.linspace(0.0, 1.0, int(rings) + 1)))


def unresolved(edges, points):
    """The ``points`` of (0, 1) that lie inside a ring of ``edges``, farther than _SNAP of its width from its edges."""
    e = np.asarray(edges, dtype=float)
    pts = np.asarray(points, dtype=float)
    pts = pts[(pts > 0.0) & (pts < 1.0)]
    j = np.clip(np.searchsorted(e, pts), 1, e.size - 1)
    lo, hi = e[j - 1], e[j]
    return pts[np.minimum(pts - lo, hi - pts) > _SNAP * (hi - lo)]


def _with_breakpoints(edges, points, cap):
    """``edges`` with the unresolved ``points`` added, until none is left (at most ``cap`` of them)."""
    pts = np.unique(np.asarray(points, dtype=float))
    pts = pts[(pts > 0.0) & (pts < 1.0)]
    if pts.size > cap:
        pts = pts[np.round(np.linspace(0, pts.size - 1, cap)).astype(int)]
    edges = np.asarray(edges, dtype=float)
    while True:
        # an edge added only narrows rings, so each pass leaves fewer points unresolved
        new = unresolved(edges, pts)
        if new.size == 0:
            return [float(x) for x in edges]
        edges = np.union1d(edges, new)


def contact_mesh(rings=None, delta=None, ratio=0.35, origin_layers=0, breakpoints=()):
    """A mesh graded toward the meniscus edge (and optionally the axis), with edges on ``breakpoints``.

    Parameters
    ----------
    rings : int, optional
        Total number of rings. By default just enough geometric layers to reach
        a last ring of width ~ delta, plus one.
    delta : float, optional
        b/a - 1, the relative width of the meniscus. None for a dry contact.
    ratio : float
        Geometric ratio of successive ring widths toward the singular point.
    origin_layers : int
        Rings graded toward rho = 0 (for profiles not smooth in r**2).
    breakpoints : sequence of float
        Radii in (0, 1) where the profile is not analytic; each becomes an edge
        (:func:`_with_breakpoints`), so that ``rings`` is then a lower bound.

    Meshes are immutable and kept (an LRU cache): the solves of a curve, a search or a map grade to
    the same few binned deltas, and building one costs a tenth of a cached solve.
    """
    # the cap is an argument, so that the cache is keyed on everything the mesh depends on
    return _contact_mesh(rings, delta, ratio, origin_layers, tuple(map(float, breakpoints)), _MAX_BREAKPOINTS)


@lru_cache(maxsize=512)
def _contact_mesh(rings, delta, ratio, origin_layers, breakpoints, cap):
    inner = [0.0]
    if origin_layers > 0:
        inner = [0.0] + [ratio ** k * 0.5 for k in range(origin_layers, 0, -1)]
    lo = inner[-1] if origin_layers > 0 else 0.0
    # layers toward the singular point s = 1 + delta, widths shrinking by ``ratio``
    outer = []
    if delta is not None and delta > 0:
        s = 1.0 + delta
        layers = max(0, math.ceil(math.log(max(delta, 1e-300) / s) / math.log(ratio)) - 1)
        if rings is not None:
            layers = max(0, min(layers, rings - 1 - len(inner) + 1))
        outer = [s - s * ratio ** k for k in range(1, layers + 1)]
        outer = [x for x in outer if lo + 1e-12 < x < 1.0 - 1e-15]
    edges = sorted(set(inner + outer + [1.0]))
    if len(breakpoints):
        edges = _with_breakpoints(edges, breakpoints, cap)
    if rings is not None and len(edges) - 1 < rings:
        # split the widest rings until the requested count is reached
        edges = list(edges)
        while len(edges) - 1 < rings:
            w = np.diff(edges)
            j = int(np.argmax(w))
            edges.insert(j + 1, 0.5 * (edges[j] + edges[j + 1]))
    return RingMesh(tuple(edges))
