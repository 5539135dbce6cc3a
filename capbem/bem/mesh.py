"""Radial ring meshes on the contact disk, in units of the contact radius.

The pressure unknown lives on [0, 1]. Two features set the mesh:

* the meniscus edge b = 1 + delta (delta = b/a - 1). The effective punch
  seen by the contact carries the log singularity of E(r/b) at r = b, so the
  rings are graded geometrically toward rho = 1 until the last one is about
  delta wide (hp-grading: each ring sits a fixed fraction of its length away
  from the singularity, so every ring converges at the same geometric rate);
* profiles that are not smooth in r**2 (odd or fractional powers, tables),
  whose pressure is singular at the axis; rings are graded toward rho = 0.

The square-root behaviour at the contact edge itself is carried exactly by the
weighted basis (see :mod:`capbem.bem.basis`), so it needs no grading.
"""

from dataclasses import dataclass
import math

import numpy as np

__all__ = ["RingMesh", "contact_mesh", "uniform_mesh"]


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


def contact_mesh(rings=None, delta=None, ratio=0.35, origin_layers=0):
    """A mesh graded toward the meniscus edge (and optionally the axis).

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
    """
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
    if rings is not None and len(edges) - 1 < rings:
        # split the widest rings until the requested count is reached
        edges = list(edges)
        while len(edges) - 1 < rings:
            w = np.diff(edges)
            j = int(np.argmax(w))
            edges.insert(j + 1, 0.5 * (edges[j] + edges[j + 1]))
    return RingMesh(tuple(edges))
