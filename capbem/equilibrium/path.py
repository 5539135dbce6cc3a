"""Approach and retract: the quasi-static path of a punch along the force-approach curve.

The control Z (the approach, or the spring's base position) runs up from
z_lo to z_hi and back. The punch follows a stable piece of the curve
(dZ/ds > 0, :mod:`capbem.equilibrium.approach`) until the piece ends at a
fold; there it jumps, at the same Z, to the nearest stable equilibrium
further along the direction of travel, or, when none exists, the liquid
bridge fails and the punch is free (no liquid, no contact: q = 0).

Where the liquid comes from is the scene's choice:

* ``"bridge"`` (fixed volume): the bridge is there from the start and keeps its
  volume both ways; it breaks at the rupture distance of Lian, Thornton &
  Adams (1993), after which the punch is free;
* ``"contact"`` (fixed volume): nothing acts until the punch touches the
  surface (c = 0); the meniscus of the given volume forms there at once;
* ``"kelvin"`` (fixed Laplace pressure): liquid condenses once the gap at the
  axis falls below the Kelvin gap h_K (c > -h_K with the surface still flat)
  and keeps that pressure both ways; it evaporates where the bridge folds.

The dissipated work is the loop integral of q dZ (trapezoidal over the rows;
jumps at constant Z add nothing), which is the area between approach and
retract.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np

from capbem.errors import CapbemError, NoEquilibrium
from capbem.equilibrium.approach import equilibria_at_position, trace_approach
from capbem.equilibrium.folds import load_minimum, position_error
from capbem.model.meniscus import kelvin_gap

__all__ = ["PathRow", "Jump", "ForceDistance", "approach_retract", "FORMATIONS"]

FORMATIONS = ("bridge", "contact", "kelvin")


@dataclass(frozen=True)
class PathRow:
    """One row of the force-distance curve: the control Z, the state, its branch, the direction."""

    position: float
    point: object  # CurvePoint, or None when the punch is free
    direction: str
    stable: bool

    @property
    def branch(self):
        return self.point.branch if self.point is not None else "none"

    @property
    def c(self):
        return self.point.c if self.point is not None else self.position

    @property
    def q(self):
        return self.point.q if self.point is not None else 0.0


@dataclass(frozen=True)
class Jump:
    """A jump at constant control: from one state to another (None: the free punch)."""

    direction: str
    position: float
    start: object
    end: object
    kind: str  # "fold", "condensation", "contact" (formation), "rupture", "snap-off" (a fold with no state to land on)


@dataclass(frozen=True)
class ForceDistance:
    """An approach-retract curve: rows in travel order, the jumps, the pull-off and the dissipated work."""

    rows: tuple
    jumps: tuple
    pulloff: object
    dissipated_work: float
    curve: object
    # why the pull-off is the least sampled row though a smooth minimum lies near it ("" where it is located
    # or is a fold, a jump or a range end): its error then includes the rows' spacing, beyond its estimate
    pulloff_note: str = ""

    @property
    def tol(self):
        """The tol every row's estimate is to meet: the problem's; None where tol sets no target (an explicit
        degree), as for a single solve (``Solution.tol``)."""
        num = self.curve.problem.numerics
        return None if num.degree is not None else num.tol

    def above_tol(self, row):
        """{quantity: relative estimate} of the row's estimates above :attr:`tol`; empty where met or tol is None.

        A contact row's estimates are its solve's (a fold's or the located pull-off's include the error of its
        location), a bridge row's its rounding (``bridge.bridge_estimate``); the free punch has none (q = 0 and
        c = position exactly). Judged against the curve's tol directly, so that bridge rows, which have no
        Solution, are judged alike.
        """
        est = row.point.error_estimate if row.point is not None else {}
        return {} if self.tol is None else {k: float(v) for k, v in est.items() if not v <= self.tol}


def _free_until(formation, problem):
    """The control at which liquid first acts on approach (None: from the start)."""
    if formation == "contact":
        return 0.0
    if formation == "kelvin":
        return -kelvin_gap(problem)
    return None


def _stable_pieces(curve):
    """The stable monotone pieces (their nodes, ascending in s): Z rises along s."""
    return [nodes for nodes, stable in curve.pieces() if stable]


def _landing(curve, target, after=None, before=None):
    """The stable equilibrium at ``target`` nearest in s beyond ``after`` (or below ``before``)."""
    roots = [pt for pt, stable in _roots(curve, target) if stable]
    if after is not None:
        roots = [p for p in roots if p.s > after]
        return min(roots, key=lambda p: p.s) if roots else None
    roots = [p for p in roots if before is None or p.s < before]
    return max(roots, key=lambda p: p.s) if roots else None


def _roots(curve, target):
    try:
        return equilibria_at_position(curve, target)
    except NoEquilibrium:
        return []


def _piece_of(pieces, pt):
    for k, nodes in enumerate(pieces):
        p, q = nodes[0], nodes[-1]
        if p.s - 1e-14 * abs(p.s) <= pt.s <= q.s + 1e-14 * abs(q.s):
            return k
    raise NoEquilibrium(f"the state at s = {pt.s:.6g} lies on no stable piece of the curve")


def _sweep(curve, pieces, start, z_start, z_end, direction):
    """Rows and jumps from the stable state ``start``, entered at the control z_start, while Z runs to z_end.

    A state entered at a control (the range's start, a jump's landing) is a root of Z there: its row carries
    that control, so that a jump is two rows at exactly the same position.
    """
    up = direction == "approach"
    rows, jumps, pt, z_at = [], [], start, z_start
    while pt is not None:
        nodes = pieces[_piece_of(pieces, pt)]
        lo, hi = nodes[0], nodes[-1]
        inner = list(nodes[1:-1])
        path = [p for p in inner if (p.s > pt.s if up else p.s < pt.s)]
        path = path if up else path[::-1]
        rows.append(PathRow(z_at, pt, direction, True))
        end = hi if up else lo
        for p in path + [end]:
            z = curve.position(p)
            if (z >= z_end) if up else (z <= z_end):
                last = _landing_on_piece(curve, nodes, z_end)
                rows.append(PathRow(z_end, last, direction, True))
                return rows, jumps
            # a node within its own error of where the pass entered this piece (z_at) or of z_end is that
            # state: the entry's row, or the landing's at z_end, is its row
            err = position_error(curve, p)
            if p is not end and not (_same_position(z, z_end, err) or _same_position(z, z_at, err)):
                rows.append(PathRow(z, p, direction, True))
        z_fold = curve.position(end)
        rows.append(PathRow(z_fold, end, direction, True))
        nxt = _landing(curve, z_fold, after=end.s) if up else _landing(curve, z_fold, before=end.s)
        kind = "fold" if nxt is not None else ("rupture" if end is curve.ruptured_at else "snap-off")
        jumps.append(Jump(direction, z_fold, end, nxt, kind))
        if nxt is None:
            rows.append(PathRow(z_fold, None, direction, True))
            rows.append(PathRow(z_end, None, direction, True))
            return rows, jumps
        pt, z_at = nxt, z_fold
    return rows, jumps


_SAME = 1e-12  # positions this close (relative) are one state to the rounding of Z (~1e-13 relative)


def _same_position(z, target, error=0.0):
    """Whether a node at z is the state at ``target``, to the rounding of Z or within the node's ``error`` in Z
    (a node traced 1.5e-11 of Z from a pass's end at tol 1e-6 was written beside the landing there): its row
    would repeat the landing's."""
    return abs(z - target) <= max(_SAME * max(abs(z), abs(target)), error)


def _landing_on_piece(curve, nodes, target):
    """The state at ``target`` on the monotone piece with these nodes (it holds one)."""
    return equilibria_at_position(curve, target, nodes)[0][0]


def approach_retract(problem, z_lo, z_hi, stiffness=None, formation="bridge", samples=60, contact_at=None):
    """The approach from z_lo to z_hi and the retract back, with every jump.

    ``contact_at`` is passed to :func:`capbem.equilibrium.approach.trace_approach`.

    Returns a :class:`ForceDistance`. Raises NoEquilibrium when the range
    never reaches the state where the liquid acts, or when a fixed-volume
    bridge would start beyond its rupture distance.
    """
    if formation not in FORMATIONS:
        raise ValueError(f"formation must be one of {FORMATIONS}, got {formation!r}")
    curve = trace_approach(problem, z_hi, stiffness, samples, contact_at)
    rows, jumps = _travel(curve, problem, z_lo, z_hi, formation)
    # the passes share the curve's nodes, but each adds states the other lacks (landings, range
    # ends): with all of them as nodes the reversible parts of the loop integral cancel exactly
    visited = {r.point for r in rows if r.point is not None} - set(curve.points) - set(curve.folds)
    # and the located pull-off, so that it is a row of both passes
    located, note = _located_pulloff(curve, rows)
    visited |= {located} if located is not None else set()
    if visited:
        curve = dataclasses.replace(curve, points=tuple(sorted(curve.points + tuple(visited), key=lambda p: p.s)))
        rows, jumps = _travel(curve, problem, z_lo, z_hi, formation)
    return ForceDistance(tuple(rows), tuple(jumps), _pulloff(rows), _work(rows), curve, note)


def _travel(curve, problem, z_lo, z_hi, formation):
    """Rows and jumps of the approach from z_lo to z_hi and the retract back, on a traced curve."""
    pieces = _stable_pieces(curve)
    z_free = _free_until(formation, problem)
    rows, jumps = [], []
    if z_free is None:
        start = _landing(curve, z_lo, after=-np.inf)
        if start is None or (curve.ruptured_at is not None and curve.position(curve.ruptured_at) > z_lo):
            raise NoEquilibrium(f"no bridge at the start of the approach {z_lo:.6g}: it lies beyond "
                                "the rupture distance; start closer or let the meniscus form at contact")
    else:
        if not z_lo < z_free < z_hi:
            raise NoEquilibrium(f"the approach range [{z_lo:.6g}, {z_hi:.6g}] never reaches the position "
                                f"{z_free:.6g} where the liquid forms")
        start = _landing(curve, z_free, after=0.0 if formation == "contact" else -np.inf)
        if start is None and formation == "kelvin":
            z_free, start = _first_stable(curve, pieces, z_free, z_hi)
        if start is None:
            raise NoEquilibrium(f"no stable state for the liquid to form into at {z_free:.6g}")
        rows += [PathRow(z_lo, None, "approach", True), PathRow(z_free, None, "approach", True)]
        jumps.append(Jump("approach", z_free, None, start, formation if formation == "contact" else "condensation"))
    up, j_up = _sweep(curve, pieces, start, z_lo if z_free is None else z_free, z_hi, "approach")
    down, j_down = _sweep(curve, pieces, up[-1].point, up[-1].position, z_lo, "retract")
    return rows + up + down, jumps + j_up + j_down


def _first_stable(curve, pieces, z_kelvin, z_hi):
    """(position, state) where the liquid condenses when no stable state exists at the Kelvin gap: the start of
    the first stable piece above it, (z_kelvin, None) if there is none below z_hi.

    With the azimuthal term a bridge's gap h(b) = 2 K cos(theta) / (P0 + K/b) stays below h_K, so the states
    begin at a fold above -h_K (of the bridge, or where no bridge is stable, of the contact branch); and a
    bridge whose lift is weak starts above -h_K by f(b) at its least traced radius. Both were a NoEquilibrium.
    """
    for nodes in pieces:
        z = curve.position(nodes[0])
        if z_kelvin < z < z_hi:
            return z, nodes[0]
    return z_kelvin, None


def _pulloff(rows):
    """The most tensile load on the retract, the pull-off an AFM reads off its curve."""
    back = [r for r in rows if r.direction == "retract" and r.point is not None]
    return min(back, key=lambda r: r.q) if back else None


def _located_pulloff(curve, rows):
    """The least load of the retract where it lies between rows on a smooth stretch of one branch, else None.

    Not at a fold or a jump, the least sampled row errs by the spacing squared, beyond its estimate; the
    minimum of q between its neighbours (or, at an end of the range, between it and its one neighbour) is
    located (:func:`folds.load_minimum`), so that the pull-off does not depend on the number of points.
    Returns (the located state or None, a note where locating it failed and the sampled row stands).
    """
    back = [r for r in rows if r.direction == "retract" and r.point is not None]
    if len(back) < 2:
        return None, ""
    i = min(range(len(back)), key=lambda k: back[k].q)
    near = back[max(i - 1, 0):i + 2]
    mid = back[i].point
    left, right = min((r.point for r in near), key=lambda p: p.s), max((r.point for r in near), key=lambda p: p.s)
    # one branch; the touch-down (s = 0) may end the bracket, where both branches meet
    same_branch = left.s >= 0 or right.s <= 0
    folds = {id(f) for f in curve.folds} | {id(curve.touch)}
    if id(mid) in folds or not same_branch or len({r.position for r in near}) < len(near):
        return None, ""
    try:
        pt = load_minimum(curve, left, mid, right)
    except CapbemError as exc:  # the sampled minimum stands, and the result says so
        return None, (f"the pull-off is the least sampled retract row: the minimum of q between its neighbours "
                      f"could not be located ({exc}); its error includes the spacing of the rows, beyond its "
                      "estimate: more points narrow it")
    return (pt, "") if pt.q < mid.q and left.s < pt.s < right.s else (None, "")


def _work(rows):
    """Loop integral of q dZ over the rows in travel order (trapezoidal)."""
    z = np.array([r.position for r in rows])
    q = np.array([r.q for r in rows])
    return float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(z)))
