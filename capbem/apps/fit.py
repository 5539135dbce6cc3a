"""``capbem fit``: scene quantities (and a contact-point offset and a force baseline) from measured data.

Method. ``scipy.optimize.least_squares`` (trf, bounded) on normalised parameters: x = ln(value /
start) for the positive quantities (radius, moduli, volume, surface tension, pressures,
temperature), x = (value - start) / scale for contact_angle (scale 1 degree), relative_humidity
(0.01), ``offset`` (1 % of the data's approach span) and ``baseline`` (1 % of the force span).
The Jacobian is a forward difference with the step ``STEP`` = 1e-4 in x.

Tolerance rule. A model evaluated to a relative error ``tol`` gives a difference quotient
with a relative error ~ tol / STEP, on top of its truncation error ~ STEP / 2 (times the
curvature); the rule is tol <= 1e-3 STEP, so that the noise stays 1e-3 of the step's own
error: ``MODEL_TOL`` = 1e-7 for STEP = 1e-4. It holds only for a model that is smooth in the
parameters to its tolerance: the BEM curve solves each data point as its own equilibrium at that
position (:func:`capbem.apps.fitmodels.state_at_position`), so no interpolation node moves with
the parameters. tests/test_fit.py checks it: the Jacobian columns at tol 1e-8 and 1e-10 agree to
1e-3 of their size (measured: ~1e-9), and a 10x larger step moves them by its truncation only.

Uncertainties. With J at the optimum (in x) and s**2 = |r|**2 / (m - p), cov_x = s**2 (J^T J)^-1
computed from the SVD of J with its columns normalised; a parameter is *unidentifiable* when
its column is zero, or when it carries a weight > 0.1 in a right singular vector whose singular
value is below ``SINGULAR`` = 1e-3 of the largest (10x the Jacobian's relative error
above): its value is reported, with stderr None and identifiable false, never a number.
Standard errors in physical units: value * sigma_x for a log parameter, scale * sigma_x else.
AIC = m ln(RSS / m) + 2k, BIC = m ln(RSS / m) + k ln m, k the identifiable parameters.
"""

import math

import numpy as np
from scipy.optimize import least_squares

from capbem.apps.fitmodels import (COMPARISONS, NUISANCE, check_names, comparison_model, curve_model,
                                   humidity_model)
from capbem.errors import CapbemError, SceneError

__all__ = ["STEP", "MODEL_TOL", "SINGULAR", "Parameter", "fit_model", "fit_scene", "parameters_for"]

STEP = 1e-4
MODEL_TOL = 1e-3 * STEP
SINGULAR = 1e-3
_LINEAR = {"contact_angle": (1.0, 0.0, 90.0), "relative_humidity": (0.01, 0.0, 1.0)}


class Parameter:
    """One fitted parameter: its start, its normalisation (log or linear) and its bounds in x."""

    def __init__(self, name, start, scale=None, lo=None, hi=None):
        self.name, self.start = name, float(start)
        self.log = scale is None
        if self.log and not self.start > 0:
            raise SceneError(f"{name} starts at {start!r}: a positive quantity needs a positive start", key="--fit")
        self.scale = scale
        self.lo = -np.inf if lo is None else (lo - self.start) / scale
        self.hi = np.inf if hi is None else (hi - self.start) / scale
        if self.hi <= 0:  # an open upper end (90 degrees, RH = 1): stay just inside
            self.hi = 1e-9
        self.hi = self.hi * (1 - 1e-9) if math.isfinite(self.hi) else self.hi

    def value(self, x):
        return self.start * math.exp(x) if self.log else self.start + self.scale * x

    def dvalue(self, x):
        return self.value(x) if self.log else self.scale


def parameters_for(scene, data, names, start=None):
    """Parameters for ``names`` started from the scene's values (``start`` overrides: {name: value})."""
    start = dict(start or {})
    tables = scene.to_dict()
    out = []
    for name in names:
        if name in start:
            s = start[name]
        elif name == "offset" or name == "baseline":
            s = 0.0
        else:
            from capbem.scene.sections import scene_quantity

            table, key = scene_quantity(name).field.split(".")
            s = tables.get(table, {}).get(key)
            if s is None and name == "reduced_modulus":
                s = scene.solid.reduced_modulus
            if s is None:
                raise SceneError(f"{name} has no value in the scene to start from", key="--fit", source=scene.source)
        if name == "offset":
            out.append(Parameter(name, s, 0.01 * (float(np.ptp(data.x)) or 1.0)))
        elif name == "baseline":
            out.append(Parameter(name, s, 0.01 * (float(np.ptp(data.y)) or 1.0)))
        elif name in _LINEAR:
            scale, lo, hi = _LINEAR[name]
            out.append(Parameter(name, s, scale, lo, hi))
        else:
            out.append(Parameter(name, s))
    return out


def _covariance(J, r, params, m):
    """(stderr list or None per parameter, correlation matrix (None entries), identifiable flags, info)."""
    p = len(params)
    norms = np.linalg.norm(J, axis=0)
    big = norms.max() if p else 0.0
    # a column below 1e-8 of the largest is zero: rounding alone gives ~eps / STEP = 1e-12
    ok = norms > 1e-8 * big if big > 0 else np.zeros(p, bool)
    Jn = J[:, ok] / norms[ok]
    U, sv, Vt = np.linalg.svd(Jn, full_matrices=False)
    ident = ok.copy()
    weak = sv < SINGULAR * sv[0] if sv.size else np.array([], bool)
    cols = np.flatnonzero(ok)
    for k in np.flatnonzero(weak):
        ident[cols[np.abs(Vt[k]) > 0.1]] = False
    dof = max(m - p, 1)
    s2 = float(r @ r) / dof
    keep = ident
    stderr, corr = [None] * p, [[None] * p for _ in range(p)]
    if keep.any():
        Jk = J[:, keep]
        cov = s2 * np.linalg.inv(Jk.T @ Jk)
        idx = np.flatnonzero(keep)
        sig = np.sqrt(np.diag(cov))
        for a, i in enumerate(idx):
            stderr[i] = float(sig[a])
            for b, j in enumerate(idx):
                corr[i][j] = float(cov[a, b] / (sig[a] * sig[b]))
    cond = float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else math.inf
    return stderr, corr, ident, {"singular_values": sv.tolist(), "condition_number": cond, "s2": s2}


def fit_model(predict, data, params, fixed=None, step=STEP, max_nfev=60):
    """Least squares of ``predict`` ({name: value} -> model y at the data) to ``data.y``.

    ``fixed`` = {name: value} held. Returns a dict: parameters {name: {value, stderr,
    identifiable}}, correlation, residuals, residual_norm, aic, bic, nfev, status, ...
    """
    fixed = dict(fixed or {})
    y = np.asarray(data.y, float)
    unit = float(np.ptp(y)) or float(np.max(np.abs(y))) or 1.0  # residuals in units of the force span

    def values_at(x):
        return {**fixed, **{p.name: p.value(xi) for p, xi in zip(params, x)}}

    def residual(x):
        return (predict(values_at(x)) - y) / unit

    x0 = np.zeros(len(params))
    lo, hi = np.array([p.lo for p in params]), np.array([p.hi for p in params])
    if params:
        sol = least_squares(residual, x0, bounds=(lo, hi), method="trf", diff_step=step, x_scale=1.0,
                            xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=max_nfev)
        x, r, J, nfev, status, message = sol.x, sol.fun, sol.jac, sol.nfev, sol.status, sol.message
        njev = int(sol.njev or 0)
    else:
        x, r, J, nfev, status, message = x0, residual(x0), np.zeros((y.size, 0)), 1, 1, "nothing to fit"
        njev = 0
    r = r * unit
    J = J * unit
    m, rss = y.size, float(r @ r)
    stderr_x, corr, ident, info = _covariance(J, r, params, m)
    out = {}
    for p, xi, se, idf in zip(params, x, stderr_x, ident):
        out[p.name] = {"value": p.value(xi), "stderr": None if se is None else se * p.dvalue(xi),
                       "identifiable": bool(idf), "start": p.start, "scale": "log" if p.log else p.scale}
    k = int(np.sum(ident))
    ll = m * math.log(rss / m) if rss > 0 else -math.inf
    return {"parameters": out, "fixed": fixed, "correlation": {"names": [p.name for p in params], "matrix": corr},
            "residuals": r.tolist(), "residual_norm": math.sqrt(rss), "aic": ll + 2 * k, "bic": ll + k * math.log(m),
            "identifiable_count": k, "nfev": int(nfev), "njev": njev,
            "evaluations": int(nfev) + njev * len(params), "status": int(status), "message": str(message),
            "jacobian": info, "x": x.tolist(), "values": values_at(x)}


def _split(names, fix):
    """Fitted names (with the nuisance parameters unless fixed) and the fixed nuisance names."""
    fitted = [n for n in names if n not in fix]
    for n in NUISANCE:
        if n not in fix and n not in fitted:
            fitted.append(n)
    return fitted


def fit_scene(scene, data, names, fix=(), tol=MODEL_TOL, comparisons=True, max_nfev=60):
    """Fit ``names`` of ``scene`` (plus offset/baseline unless in ``fix``) to ``data`` (FitData); the JSON dict."""
    for n in fix:
        if n not in NUISANCE and n not in names:
            raise SceneError(f"--fix {n!r}: only {', '.join(NUISANCE)} can be fixed (other quantities are "
                             "held at their scene values unless named in --fit)", key="--fix")
    check_names(scene, data, names)
    if data.kind == "humidity":
        fix = tuple(fix) + ("offset",)
        if "offset" in names:
            raise SceneError("offset is the contact point of a force curve: humidity data have none", key="--fit")
    fitted = _split(names, fix)
    params = parameters_for(scene, data, fitted)
    fixed = {n: 0.0 for n in NUISANCE if n in fix}
    model = (humidity_model if data.kind == "humidity" else curve_model)(scene, data, tol)
    result = fit_model(model, data, params, fixed, max_nfev=max_nfev)
    result["model"] = {"name": "capbem", "describe": model.describe, "tol": tol, "step": STEP}
    fitted_y = model(result["values"], interpolation_check=True)
    result["model"]["interpolation_error"] = model.interpolation_error
    result["fitted"] = fitted_y.tolist()
    result["curve"] = model.rows
    result["comparisons"] = _comparisons(scene, data, params, fixed) if comparisons else {}
    return result


def _comparisons(scene, data, params, fixed):
    out = {}
    for name in COMPARISONS:
        model = comparison_model(scene, data, name)
        if model is None:
            out[name] = {"skipped": "needs force-distance data and an n = 1 paraboloid or sphere with a meniscus"}
            continue
        try:
            res = fit_model(model, data, parameters_for(scene, data, [p.name for p in params]), fixed, max_nfev=200)
        except (CapbemError, ValueError, FloatingPointError, OverflowError) as exc:
            out[name] = {"failed": f"{type(exc).__name__}: {exc}"}
            continue
        out[name] = {k: res[k] for k in ("parameters", "residual_norm", "aic", "bic", "identifiable_count")}
        out[name]["fitted"] = model(res["values"]).tolist()
        out[name]["describe"] = model.describe
    return out
