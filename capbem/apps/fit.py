"""``capbem fit``: scene quantities (and a contact-point offset and a force baseline) from measured data.

Method. ``scipy.optimize.least_squares`` (trf) on normalised parameters x, each mapped onto its
scene quantity's domain by :class:`capbem.apps.fitparams.Parameter` (so no trial point leaves it):
x = ln(value / start) for the positive quantities (radius, moduli, volume, surface tension,
pressures, temperature), a logistic onto (lo, hi) for n, contact_angle and relative_humidity,
x = (value - start) / scale for ``offset`` (1 % of the data's approach span) and ``baseline``
(1 % of the force span). A parameter that runs against an end of its domain is reported
``at_edge``, unidentifiable.
The Jacobian is a forward difference with the absolute step ``STEP`` = 1e-4 in x (our own, not
scipy's ``diff_step``, which is relative to |x|).

Tolerance rule. A model evaluated to a relative error ``tol`` gives a difference quotient
with a relative error ~ tol / STEP, on top of its truncation error ~ STEP / 2 (times the
curvature); the rule is tol <= 1e-3 STEP, so that the noise stays 1e-3 of the step's own
error: ``MODEL_TOL`` = 1e-7 for STEP = 1e-4. It holds only for a model that is smooth in the
parameters to its tolerance: the BEM curve solves each data point as its own equilibrium at that
position (:func:`capbem.apps.fitmodels.state_at_position`), its contact branch interpolated to
0.1 of the tolerance (:mod:`capbem.apps.fitbranch`). tests/test_fit.py checks it: the Jacobian
columns at tol 1e-8 and 1e-10 agree to 1e-3 of their size (measured: ~5e-9), and a 10x larger
step moves them by its truncation only. Every fit checks the last at its optimum: a column
that a 10x step changes by more than ``ROUGH`` = 0.1 of its norm (a data row on a jump of the
model) gets no standard error (``smooth`` false, ``step_change`` its change).

Uncertainties. With J at the optimum (in x) and s**2 = |r|**2 / (m - p), cov_x = s**2 (J^T J)^-1
computed from the SVD of J with its columns normalised; a parameter is *unidentifiable* when
its column is zero, or when it carries a weight > 0.1 in a right singular vector whose singular
value is below ``SINGULAR`` = 1e-3 of the largest (10x the Jacobian's relative error
above): its value is reported, with stderr None and identifiable false, never a number.
Standard errors in physical units: sigma_x times the map's slope d value / dx at the optimum.
AIC = m ln(RSS / m) + 2k, BIC = m ln(RSS / m) + k ln m, k the parameters the model depends on
(a non-zero column; identifiable or not).

Comparisons (:func:`fit_comparison`, :mod:`capbem.apps.fitcompare`): each closed form fitted
bounded (:func:`parameters_for`) from several starts, the best restarted from its end point.
"""

import math

import numpy as np
from scipy.optimize import least_squares

from capbem.apps.fitcompare import COMPARISONS, comparison_model, comparison_names, comparison_starts, unsupported
from capbem.apps.fitmodels import NUISANCE, check_names, curve_model, humidity_model, refuse_repeats
from capbem.apps.fitparams import SPREAD, Parameter, parameters_for
from capbem.errors import CapbemError, SceneError

__all__ = ["STEP", "MODEL_TOL", "SINGULAR", "SPREAD", "Parameter", "fit_model", "fit_scene", "fit_comparison",
           "parameters_for", "fit_summary"]

STEP = 1e-4
MODEL_TOL = 1e-3 * STEP
SINGULAR = 1e-3
ROUGH = 0.1
POLISH = 5  # restarts of a comparison's best fit from its own end point


def _covariance(J, r, params, m, rough):
    """(stderr list or None per parameter, correlation matrix (None entries), identifiable flags, info).

    ``rough`` marks the columns that fail the step check (:func:`_step_change`) or whose parameter is at
    an edge of its domain (``Parameter.at_edge``): no stderr for them.
    """
    p = len(params)
    norms = np.linalg.norm(J, axis=0)
    smooth = norms[~rough] if (~rough).any() else norms  # a jump's 1 / step column is no scale
    big = smooth.max() if p else 0.0
    # a column below 1e-8 of the largest is zero: rounding alone gives ~eps / STEP = 1e-12
    ok = (norms > 1e-8 * big) | rough if big > 0 else rough.copy()
    Jn = J[:, ok] / np.where(norms[ok] > 0, norms[ok], 1.0)  # a forced column may be zero (at an edge)
    U, sv, Vt = np.linalg.svd(Jn, full_matrices=False)
    ident = ok.copy()
    weak = sv < SINGULAR * sv[0] if sv.size else np.array([], bool)
    cols = np.flatnonzero(ok)
    for k in np.flatnonzero(weak):
        ident[cols[np.abs(Vt[k]) > 0.1]] = False
    dof = max(m - p, 1)
    s2 = float(r @ r) / dof
    keep = ident & ~rough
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
    return stderr, corr, ident, {"singular_values": sv.tolist(), "condition_number": cond, "s2": s2,
                                 "depends": int(np.sum(ok))}


def _columns(residual, x, r0, params, h):
    """Forward differences of ``residual`` at x with the absolute step h in each x (backward at the upper bound)."""
    J = np.empty((r0.size, len(params)))
    for j, p in enumerate(params):
        hj = h if x[j] + h <= p.hi else -h
        e = np.array(x, float)
        e[j] += hj
        J[:, j] = (residual(e) - r0) / hj
    return J


def _step_change(residual, x, r0, J, params, step):
    """Per column, |J(10 step) - J(step)| / |J(step)| at the optimum (one more evaluation per parameter).

    A smooth model changes the column by its truncation error only, ~10 step times its curvature;
    a column that grows like 1 / step comes from a data row on a jump of the model (a fold, the
    edge of a closed form's contact), where no linearised standard error holds.
    """
    norms = np.linalg.norm(J, axis=0)
    big = _columns(residual, x, r0, params, 10.0 * step)
    return np.where(norms > 0, np.linalg.norm(big - J, axis=0) / np.where(norms > 0, norms, 1.0), 0.0)


def _least_squares(residual, params, step, max_nfev):
    """scipy's trf from x = 0, its Jacobian the forward differences of the absolute step ``step``.

    scipy's own ``diff_step`` is relative to |x|: 1.5e-8 at the start x = 0, 1e-4 |x| after,
    where the tolerance rule needs ``step`` itself. The residual at the point the Jacobian is
    asked at is the one just evaluated there, so a Jacobian costs one evaluation per parameter.
    """
    last = {}

    def fun(x):
        last["x"], last["r"] = np.array(x, float), residual(x)
        return last["r"]

    def jac(x):
        r0 = last["r"] if "x" in last and np.array_equal(last["x"], x) else fun(x)
        return _columns(residual, x, r0, params, step)

    lo, hi = np.array([p.lo for p in params]), np.array([p.hi for p in params])
    return least_squares(fun, np.zeros(len(params)), jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                         xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=max_nfev)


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
    if params:
        sol = _least_squares(residual, params, step, max_nfev)
        x, r, J, nfev, status, message = sol.x, sol.fun, sol.jac, sol.nfev, sol.status, sol.message
        njev = int(sol.njev or 0)
        change = _step_change(residual, x, r, J, params, step)
    else:
        x, r, J, nfev, status, message = x0, residual(x0), np.zeros((y.size, 0)), 1, 1, "nothing to fit"
        njev, change = 0, np.zeros(0)
    r = r * unit
    J = J * unit
    m, rss = y.size, float(r @ r)
    rough = change > ROUGH
    edge = np.array([p.at_edge(xi) for p, xi in zip(params, x)], bool)  # no linearised stderr against an end
    stderr_x, corr, ident, info = _covariance(J, r, params, m, rough | edge)
    out = {}
    for p, xi, se, idf, ch, e in zip(params, x, stderr_x, ident, change, edge):
        out[p.name] = {"value": p.value(xi), "stderr": None if se is None else se * p.dvalue(xi),  # by the map's slope
                       "identifiable": bool(idf and ch <= ROUGH and not e), "step_change": float(ch),
                       "smooth": bool(ch <= ROUGH), "at_edge": bool(e), "domain": p.what, "start": p.start,
                       "map": p.describe()}
    k = info["depends"]  # every parameter the model depends on is charged, identifiable or not
    ll = m * math.log(rss / m) if rss > 0 else -math.inf
    return {"parameters": out, "fixed": fixed, "correlation": {"names": [p.name for p in params], "matrix": corr},
            "residuals": r.tolist(), "residual_norm": math.sqrt(rss), "aic": ll + 2 * k, "bic": ll + k * math.log(m),
            "identifiable_count": sum(v["identifiable"] for v in out.values()), "parameter_count": k,
            "nfev": int(nfev), "njev": njev,
            "evaluations": int(nfev) + (njev + 1) * len(params), "status": int(status), "message": str(message),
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
    refuse_repeats(scene, "--fix", fix)
    for n in fix:
        if n not in NUISANCE:
            raise SceneError(f"--fix {n!r}: only {', '.join(NUISANCE)} can be fixed (other quantities are "
                             "held at their scene values unless named in --fit)", key="--fix")
        if n in names:
            raise SceneError(f"--fix {n!r} and --fit {n!r}: a parameter is either fitted or fixed at 0, "
                             "name it in one of them", key="--fix")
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
    model.check_range(result["values"])  # an offset that moved rows off the traced path leaves no valid fit
    result["model"] = {"name": "capbem", "describe": model.describe, "tol": tol, "step": STEP,
                       "spring": getattr(model, "spring", None)}
    fitted_y = model(result["values"], interpolation_check=True)
    result["model"]["interpolation_error"] = model.interpolation_error
    result["model"]["paths_traced"] = getattr(model, "builds", None)
    result["fitted"] = fitted_y.tolist()
    result["curve"] = model.rows
    result["comparisons"] = _comparisons(scene, data, params, fixed) if comparisons else {}
    return result


def _comparisons(scene, data, params, fixed):
    out = {}
    why = unsupported(scene, data)
    for name in COMPARISONS:
        if why:
            out[name] = {"skipped": why}
        else:
            out[name] = fit_comparison(scene, data, name, [p.name for p in params], fixed)
    return out


def fit_comparison(scene, data, name, names, fixed=None):
    """Closed form ``name`` fitted from each of its starts (capbem.apps.fitcompare), bounded; the best kept.

    ``names`` are capbem's fitted names; the comparison fits those it depends on plus its work of
    adhesion. The best fit is restarted from where it stopped while that lowers its residual norm by
    more than 1e-6 (at most ``POLISH`` times). The dict holds the best fit's parameters,
    residual_norm, aic, bic and fitted values, every start with its residual norm (or why it
    failed), ``restarts`` and ``not_fitted``.
    """
    model = comparison_model(scene, data, name)
    own = comparison_names(scene, name, names)
    tried, best = [], None
    for start in comparison_starts(scene, data, name, parameters_for(scene, data, own)):
        try:
            res = fit_model(model, data, parameters_for(scene, data, own, start, bounded=True), fixed, max_nfev=200)
        except (CapbemError, ValueError, FloatingPointError, OverflowError) as exc:
            tried.append({"start": start, "failed": f"{type(exc).__name__}: {exc}"})
            continue
        tried.append({"start": start, "residual_norm": res["residual_norm"]})
        if best is None or res["residual_norm"] < best["residual_norm"]:
            best = res
    if best is None:
        return {"failed": "every start failed", "starts": tried}
    restarts = 0
    for restarts in range(1, POLISH + 1):  # trf may stop short (xtol) in a flat valley: go on from where it stopped
        again = fit_model(model, data, parameters_for(scene, data, own, best["values"], bounded=True), fixed,
                          max_nfev=200)
        if not again["residual_norm"] < (1.0 - 1e-6) * best["residual_norm"]:
            break
        best = again
    out = {k: best[k] for k in ("parameters", "residual_norm", "aic", "bic", "identifiable_count", "parameter_count")}
    out.update(fitted=model(best["values"]).tolist(), describe=model.describe, starts=tried, restarts=restarts,
               not_fitted=[n for n in names if n not in own])
    return out


def _unit(name, si):
    """The unit a fitted value is printed in: its SI unit, or "" in paper units (dimensionless)."""
    from capbem.scene.sections import scene_quantity

    if not si:
        return ""
    if name in NUISANCE:
        return "N" if name == "baseline" else "m"
    return scene_quantity(name).unit


def fit_summary(result, si):
    """The lines ``capbem fit`` prints: each parameter with its unit, the norms, each comparison or why it is missing."""
    force = " N" if si else ""
    lines = []
    for name, p in result["parameters"].items():
        unit = (" " + _unit(name, si)).rstrip()
        se = f"{unit}, unidentifiable" if not p["identifiable"] else f" +- {p['stderr']:.4g}{unit}"
        if p.get("at_edge"):
            se += f", at the edge of its domain {p['domain']} (the data ask for a value beyond it)"
        lines.append(f"{name:>18} = {p['value']:.6g}{se}")
    lines.append(f"{'residual_norm':>18} = {result['residual_norm']:.4g}{force}, AIC {result['aic']:.4g}, "
                 f"BIC {result['bic']:.4g}")
    for name, c in result["comparisons"].items():
        if "residual_norm" in c:
            lines.append(f"{name:>18}: residual_norm {c['residual_norm']:.4g}{force}, AIC {c['aic']:.4g}, "
                         f"BIC {c['bic']:.4g}")
        else:  # a skipped or failed comparison is said, not left out
            lines.append(f"{name:>18}: " + (f"skipped, {c['skipped']}" if "skipped" in c else c.get("failed", "no fit")))
    return lines
