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
from capbem.errors import ConvergenceError
from capbem.model.profiles import PowerProfile
from capbem.model.units import SOLUTION_QUANTITIES
from capbem.scene.sections import effects_dict

__all__ = ["Result", "Curve", "solution_dict"]


def _finite(x):
    x = float(x)
    if not math.isfinite(x):
        # a NaN result is a numerical failure (exit 4), never a printed number
        raise ConvergenceError(f"refusing to report a non-finite value {x!r}")
    return x


def solution_dict(sol, scene, fields=None):
    """One equilibrium as a plain dict (the ``solutions`` entries of the JSON)."""
    sc = scene.scaling
    out = {}
    if scene.units == "si":
        # gamma = a/b is dimensionless: only the paper block holds it
        out["si"] = {q.attr: _finite(sc.from_paper(q.kind, getattr(sol, q.attr)))
                     for q in SOLUTION_QUANTITIES if q.kind != "ratio"}
    if isinstance(scene.input_profile, PowerProfile) or scene.units == "paper":
        out["paper"] = {q.paper: _finite(getattr(sol, q.attr)) for q in SOLUTION_QUANTITIES}
    out["stable"] = sol.stable
    out["error_estimate"] = {k: float(v) for k, v in sol.error_estimate.items()}
    out["residuals"] = {k: float(v) for k, v in sol.residuals.items()}
    out["rings"] = int(sol.rings)
    out["degree"] = int(sol.degree)
    out["iterations"] = int(sol.iterations)
    if fields is not None:
        out["fields"] = fields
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

    def to_dict(self):
        return {
            "capbem_version": __version__,
            "method": self.method,
            "effects": effects_dict(self.scene.effects),
            "elapsed_s": float(self.elapsed_s),
            "complete": self.complete,
            "message": self.message,
            "pulloff": None if self.pulloff is None else solution_dict(self.pulloff, self.scene),
            "curve": [solution_dict(s, self.scene) for s in self.solutions],
            "scene": self.scene.to_dict(),
        }

    def table(self):
        """Columns for CSV output: the SI block if present, else the paper block."""
        rows = [solution_dict(s, self.scene) for s in self.solutions]
        block = "si" if self.scene.units == "si" else "paper"
        if rows and block not in rows[0]:
            block = "paper" if "paper" in rows[0] else None
        names = list(rows[0][block].keys()) if rows and block else []
        data = np.array([[r[block][k] for k in names] for r in rows]) if names else np.empty((0, 0))
        stable = [r["stable"] for r in rows]
        return names, data, stable
