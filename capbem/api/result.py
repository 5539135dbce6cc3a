"""Results of a scene solve, and their plain-dict form (what ``--json`` prints).

Solutions are stored dimensionless; ``to_dict`` adds the SI block when the
scene is in SI units, and the paper block for power-law punches (whose
dimensionless variables are exactly the paper's, section 2) and for every
scene given in paper units.
"""

from dataclasses import dataclass, field
import math

import numpy as np

from capbem._version import __version__
from capbem.equilibrium.solution import QUANTITIES
from capbem.errors import ConvergenceError
from capbem.model.profiles import PowerProfile
from capbem.model.units import SOLUTION_QUANTITIES, quantity
from capbem.scene.sections import effects_dict

__all__ = ["Result", "Curve", "ForceCurve", "QuantitySweep", "solution_dict", "above_tol_text"]


def _finite(x):
    x = float(x)
    if not math.isfinite(x):
        # a NaN result is a numerical failure (exit 4), never a printed number
        raise ConvergenceError(f"refusing to report a non-finite value {x!r}")
    return x


def above_tol_text(estimates):
    """"p0 1.2e-06, a 3.0e-07": relative estimates above tol (``Solution.above_tol``) as printed."""
    return ", ".join(f"{k} {v:.1e}" for k, v in estimates.items())


#: The kind of each of the fields p(r), u(r), h(r) and their radii (``capbem.api.run``), which sets its SI unit.
FIELD_KINDS = {"r_contact": "length", "p_contact": "pressure", "r": "length", "u": "length", "r_meniscus": "length",
               "h": "length"}


def solution_dict(sol, scene, fields=None):
    """One equilibrium as a plain dict (the ``solutions`` entries of the JSON); ``fields`` (dimensionless,
    ``capbem.api.run``) are given in the scene's units, as the solution is."""
    sc = scene.scaling
    out = {}
    if scene.units == "si":
        # gamma = a/b is dimensionless: only the paper block holds it
        out["si"] = {q.attr: _finite(sc.from_paper(q.kind, getattr(sol, q.attr)))
                     for q in SOLUTION_QUANTITIES if q.kind != "ratio"}
    if isinstance(scene.input_profile, PowerProfile) or scene.units == "paper":
        out["paper"] = {q.paper: _finite(getattr(sol, q.attr)) for q in SOLUTION_QUANTITIES}
    out["stable"] = None if sol.stable is None else bool(sol.stable)
    out["error_estimate"] = {k: float(v) for k, v in sol.error_estimate.items()}
    # whether the estimate meets numerics.tol; None where tol sets no target (Solution.tol)
    above = sol.above_tol()
    out["tol_met"] = None if sol.tol is None else not above
    out["above_tol"] = above
    out["residuals"] = {k: float(v) for k, v in sol.residuals.items()}
    out["rings"] = int(sol.rings)
    out["degree"] = int(sol.degree)
    out["iterations"] = int(sol.iterations)
    if fields is not None:
        out["fields"] = fields if scene.units != "si" else {
            k: [_finite(sc.from_paper(FIELD_KINDS[k], x)) for x in v] for k, v in fields.items()}
    return out


@dataclass(frozen=True)
class Result:
    """Every equilibrium of one scene, ascending in contact radius."""

    scene: object
    solutions: tuple
    method: str
    elapsed_s: float
    fields: tuple = field(default=None)

    def to_dict(self):
        fields = self.fields or (None,) * len(self.solutions)
        return {
            "capbem_version": __version__,
            "method": self.method,
            "effects": effects_dict(self.scene.effects),
            "elapsed_s": float(self.elapsed_s),
            "solutions": [solution_dict(s, self.scene, f) for s, f in zip(self.solutions, fields)],
            "scene": self.scene.to_dict(),
        }


@dataclass(frozen=True)
class Curve:
    """A traced curve with its pull-off point (None for a dry contact)."""

    scene: object
    solutions: tuple
    pulloff: object
    method: str
    elapsed_s: float
    complete: bool = True
    message: str = ""
    beyond_pulloff: tuple = ()  # the loads of a load sweep beyond pull-off (dimensionless): no equilibrium

    def to_dict(self):
        force = lambda Q: _finite(self.scene.scaling.from_paper("force", Q))
        return {
            "capbem_version": __version__,
            "method": self.method,
            "effects": effects_dict(self.scene.effects),
            "elapsed_s": float(self.elapsed_s),
            "complete": self.complete,
            "message": self.message,
            "beyond_pulloff": [force(Q) for Q in self.beyond_pulloff],
            "pulloff": None if self.pulloff is None else solution_dict(self.pulloff, self.scene),
            "curve": [solution_dict(s, self.scene) for s in self.solutions],
            "scene": self.scene.to_dict(),
        }

    def table(self):
        """Columns for CSV output: the SI block if present, else the paper block."""
        rows = [solution_dict(s, self.scene) for s in self.solutions]
        block = _block(rows, self.scene)
        # the names from the block, not from a first row: a curve of no points keeps its header
        names = ([q.attr for q in SOLUTION_QUANTITIES if q.kind != "ratio"] if block == "si"
                 else [q.paper for q in SOLUTION_QUANTITIES] if block == "paper" else [])
        data = np.array([[r[block][k] for k in names] for r in rows]) if rows else np.empty((0, len(names)))
        stable = [r["stable"] for r in rows]
        return names, data, stable

    def error_table(self):
        """The absolute error estimates of the table's columns that have one, in the same units.

        Returns (names, data), the names ``<column>_error``: each solution's relative estimate
        times the magnitude it is relative to (``Solution.absolute_errors``). A curve of the
        series, whose solutions carry no estimate, has no such columns: ([], an empty array).
        """
        names, _, _ = self.table()
        if self.method != "bem" or not all(s.error_estimate for s in self.solutions):
            return [], np.empty((len(self.solutions), 0))
        errors = [s.absolute_errors() for s in self.solutions]
        si = _block([solution_dict(s, self.scene) for s in self.solutions[:1]], self.scene) == "si"
        cols = [(n, quantity(n)) for n in names if quantity(n).attr in QUANTITIES]
        convert = (lambda kind, x: self.scene.scaling.from_paper(kind, x)) if si else (lambda kind, x: x)
        data = np.array([[_finite(convert(q.kind, e[q.attr])) for _, q in cols] for e in errors])
        return [f"{n}_error" for n, _ in cols], data.reshape(len(errors), len(cols))


def _block(rows, scene):
    """The block of the solution dicts ``rows`` that a table shows: SI when there is one, else paper."""
    block = "si" if scene.units == "si" else "paper"
    if rows and block not in rows[0]:
        block = "paper" if "paper" in rows[0] else None
    return block


#: Columns of a force-distance CSV, with the kind of quantity that sets their unit.
FORCE_COLUMNS = (("position", "length"), ("c", "length"), ("q", "force"), ("a", "length"), ("b", "length"),
                 ("p0", "pressure"), ("volume", "volume"))
#: Above this h(b)/b the thin-gap Laplace law (1.2) is flagged as stretched (docs/force_distance.md).
THIN_GAP_LIMIT = 0.2


def _row_values(row):
    pt = row.point
    if pt is None:
        return {"position": row.position, "c": row.c, "q": 0.0, "a": 0.0, "b": 0.0, "p0": 0.0, "volume": 0.0}
    return {"position": row.position, "c": pt.c, "q": pt.q, "a": pt.a, "b": pt.b, "p0": pt.p0,
            "volume": pt.volume}


@dataclass(frozen=True)
class ForceCurve:
    """An approach-retract force-distance curve (equilibrium.path.ForceDistance) of one scene.

    Positions, forces and the dissipated work convert to SI for SI scenes; q
    is compressive positive, c the approach (c < 0 a separation), position the
    control (the approach, or the spring's base position).
    """

    scene: object
    curve: object
    elapsed_s: float

    def _convert(self, kind, x):
        return _finite(self.scene.scaling.from_paper(kind, x))

    def rows(self):
        """The rows as dicts in the scene's units, with branch, stability, direction, validity flags and
        ``tol_met`` (whether the row's estimate meets tol, ``ForceDistance.above_tol``; None where tol sets no
        target)."""
        out = []
        for row in self.curve.rows:
            vals = {name: self._convert(kind, v) for (name, kind), v in
                    zip(FORCE_COLUMNS, _row_values(row).values())}
            ratio = row.point.thin_gap_ratio if row.point is not None else 0.0
            vals.update(self._errors(row.point))
            vals.update(branch=row.branch, stable=row.stable, direction=row.direction,
                        thin_gap_ratio=float(ratio), thin_gap_ok=bool(ratio <= THIN_GAP_LIMIT),
                        tol_met=None if self.curve.tol is None else not self.curve.above_tol(row))
            out.append(vals)
        return out

    def _above_tol(self):
        """Each row's relative estimates above tol (``ForceDistance.above_tol``), as the JSON's rows hold them."""
        return [{k: _finite(v) for k, v in self.curve.above_tol(row).items()} for row in self.curve.rows]

    def _errors(self, pt):
        """The row's absolute error estimates of c and q (``CurvePoint.errors``): a free punch's are 0."""
        if pt is None:
            return {"c_error": 0.0, "q_error": 0.0}
        return {f"{k}_error": self._convert(kind, pt.errors[k]) for k, kind in (("c", "length"), ("q", "force"))}

    def _state(self, pt, position):
        if pt is None:
            return {"branch": "none", "position": self._convert("length", position), "q": 0.0}
        out = {"branch": pt.branch, "position": self._convert("length", position),
               "c": self._convert("length", pt.c), "q": self._convert("force", pt.q),
               "a": self._convert("length", pt.a), "b": self._convert("length", pt.b)}
        if pt.error_estimate:
            # relative, as a solve's; a fold's includes the error of its location (continuation.located_extremum)
            out["error_estimate"] = {k: _finite(float(v)) for k, v in pt.error_estimate.items()}
        return out

    def jumps(self):
        return [{"direction": j.direction, "kind": j.kind, "position": self._convert("length", j.position),
                 "from": self._state(j.start, j.position), "to": self._state(j.end, j.position)}
                for j in self.curve.jumps]

    def dissipated_work(self):
        """The hysteresis work, the loop integral of q dZ: J in SI, p* L**3 in paper units."""
        sc = self.scene.scaling
        return _finite(self.curve.dissipated_work * sc.unit("force") * sc.unit("length"))

    def to_dict(self):
        fd = self.curve
        pull = fd.pulloff
        return {
            "capbem_version": __version__,
            "method": "bem",
            "effects": effects_dict(self.scene.effects),
            "elapsed_s": float(self.elapsed_s),
            "pulloff": None if pull is None else self._state(pull.point, pull.position),
            "pulloff_note": fd.pulloff_note,
            "dissipated_work": self.dissipated_work(),
            "jumps": self.jumps(),
            "thin_gap_limit": THIN_GAP_LIMIT,
            "curve": [dict(r, above_tol=above) for r, above in zip(self.rows(), self._above_tol())],
            "scene": self.scene.to_dict(),
        }


def _cell(v):
    """A CSV/JSON cell: None (not computed, or failed: see the row's status) stays None."""
    if v is None or isinstance(v, (bool, str)):
        return v
    v = float(v)
    return v if math.isfinite(v) else None


@dataclass(frozen=True)
class QuantitySweep:
    """A sweep over one scene quantity (capbem.api.quantity_sweep): ``rows`` of dicts keyed by ``columns``.

    Values are in the scene's units. Without [load] a row is the pull-off at one value
    (``pulloff`` is the load there, negative tensile; the reference columns are loads too);
    with [load] a row is one equilibrium (``fa`` is the adhesion force; references are forces).
    ``status`` is "ok", or notes "flag: ..." (computed, marked) and "failed: ..." (cells left empty);
    the validity flags (h_kelvin_ok, thin_gap_ok) are columns of every row.
    """

    scene: object
    rows: tuple
    columns: tuple
    elapsed_s: float

    @property
    def quantity(self):
        return self.scene.sweep.key

    @property
    def failed(self):
        """How many rows failed (their status says "failed: ..."; a flagged row is computed)."""
        return sum("failed" in r.get("status", "") for r in self.rows)

    @property
    def complete(self):
        """Whether every row was computed (flagged rows count; a "failed" note does not)."""
        return self.failed == 0

    def table(self):
        """(columns, rows as lists of cells), every row, flagged ones included."""
        return list(self.columns), [[_cell(r.get(c)) for c in self.columns] for r in self.rows]

    def to_dict(self):
        names, data = self.table()
        return {
            "capbem_version": __version__,
            "method": self.scene.method,
            "effects": effects_dict(self.scene.effects),
            "elapsed_s": float(self.elapsed_s),
            "quantity": self.quantity,
            "thin_gap_limit": THIN_GAP_LIMIT,
            "columns": names,
            "rows": [dict(zip(names, row)) for row in data],
            "scene": self.scene.to_dict(),
        }
