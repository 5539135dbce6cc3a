"""The CSVs and printed summaries of ``capbem sweep`` (a load curve, a force-distance curve, a quantity sweep),
and the notes of ``capbem solve`` and ``sweep`` on solutions whose error estimate is above tol."""

import csv
import io

from capbem.api.result import above_tol_text

__all__ = ["short_number", "curve_csv", "force_csv", "force_summary", "quantity_csv", "quantity_summary",
           "tol_notes"]


def short_number(x):
    """A printed number to 10 significant digits; '-' for None."""
    return "-" if x is None else f"{x:.10g}"


_WHY = ("double precision does not resolve this state to tol (near a pull-off or a fold, where a flat load or "
        "position magnifies its error in the contact radius, or a very thin meniscus); the estimate is honest, tol "
        "is not met")
_LISTED = 3  # a curve with more such points gets one note that counts them


def _named(d):
    """(name, solution dict) of every solution of a Result's, a Curve's or a ForceCurve's dict."""
    if "solutions" in d:
        n = len(d["solutions"])
        return [(f"equilibrium {i + 1} of {n}", s) for i, s in enumerate(d["solutions"])]
    if "jumps" in d:  # a force-distance curve: its rows (the pull-off is one of them)
        return [(f"row {i + 1}", s) for i, s in enumerate(d["curve"])]
    return [("the pull-off", d["pulloff"])] + [(f"curve point {i + 1}", s) for i, s in enumerate(d["curve"])]


def tol_notes(d):
    """Notes on the solutions of a Result's, a Curve's or a ForceCurve's dict (``to_dict``) whose estimate is
    above tol.

    Each names the solution, the estimates above tol and why; a curve with more than _LISTED such points, and a
    force-distance curve with any, gets one note that counts them, with the largest estimate of each quantity
    above tol. Empty where every estimate meets tol (``tol_met`` not False).
    """
    tol = d["scene"]["numerics"]["tol"]
    named = _named(d)
    missed = [(name, s) for name, s in named if s is not None and s.get("tol_met") is False]
    if missed and (len(missed) > _LISTED or "jumps" in d):
        worst = {}
        for _, s in missed:
            worst.update({k: max(v, worst.get(k, 0.0)) for k, v in s["above_tol"].items()})
        what, where = (("rows", "column tol_met = 0 in the CSV") if "jumps" in d
                       else ("solutions", "the <column>_error columns of the CSV"))
        return [f"{len(missed)} of {len(named)} {what} have error estimates above tol = {tol:g} (at most "
                f"{above_tol_text(worst)}; tol_met false in the JSON; {where}): {_WHY}"]
    return [f"{name}: error estimate above tol = {tol:g} ({above_tol_text(s['above_tol'])}): {_WHY}" for name, s in missed]


def curve_csv(result):
    """A load curve (Curve): its table, the stable flag, then the error column of each quantity."""
    names, data, stable = result.table()
    err_names, errors = result.error_table()
    rows = [",".join(names + ["stable"] + err_names)]
    for row, st, err in zip(data, stable, errors):
        rows.append(",".join(f"{v:.17g}" for v in row) + f",{int(bool(st))}"
                    + "".join(f",{v:.17g}" for v in err))
    return "\n".join(rows) + "\n"


def force_csv(result):
    """A ForceCurve's rows, numbers to 17 digits, booleans as 0/1, an empty tol_met where tol sets no target."""
    rows = result.rows()
    names = list(rows[0].keys())
    lines = [",".join(names)]
    for r in rows:
        lines.append(",".join(_text(v) for v in r.values()))
    return "\n".join(lines) + "\n"


def force_summary(result, path):
    """The printed lines of a force-distance sweep: rows written, jumps, pull-off, dissipated work, notes."""
    d = result.to_dict()
    unit = "SI (m, N, J)" if result.scene.units == "si" else "paper units"
    lines = [f"{len(d['curve'])} rows written to {path} ({unit})"]
    for j in d["jumps"]:
        to_c = f", c = {short_number(j['to']['c'])}" if "c" in j["to"] else ""
        lines.append(f"  jump on {j['direction']} ({j['kind']}) at position {short_number(j['position'])}: "
                     f"{j['from']['branch']} q = {short_number(j['from']['q'])} -> {j['to']['branch']} "
                     f"q = {short_number(j['to']['q'])}" + to_c)
    if d["pulloff"] is not None:
        p = d["pulloff"]
        lines.append(f"pull-off: q = {short_number(p['q'])} at position {short_number(p['position'])} "
                     "(the most tensile load on retract)")
        if d["pulloff_note"]:
            lines.append(f"note: {d['pulloff_note']}")
    lines.append(f"dissipated work (approach-retract hysteresis): {short_number(d['dissipated_work'])}")
    stretched = sum(not r["thin_gap_ok"] for r in d["curve"])
    if stretched:
        lines.append(f"note: {stretched} rows have h(b)/b > {d['thin_gap_limit']}: the thin-gap Laplace law is "
                     "stretched there (column thin_gap_ok = 0)")
    return "\n".join(lines)


def _text(v):
    if v is None:
        return ""  # not computed, or failed: the row's status says which
    if isinstance(v, bool):
        return str(int(v))
    return v if isinstance(v, str) else f"{v:.17g}"


def quantity_csv(result):
    """Every row of a QuantitySweep, flagged and failed ones included (booleans as 0/1)."""
    names, data = result.table()
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    for row in data:
        writer.writerow([_text(v) for v in row])
    return out.getvalue()


def quantity_summary(result, output):
    """A few lines: the rows written, and how many are flagged or failed."""
    names, data = result.table()
    rows = [dict(zip(names, r)) for r in data]
    key = result.quantity
    lines = []
    if "pulloff" in names:
        done = [r for r in rows if r.get("pulloff") is not None]
        if done:
            lines.append(f"pull-off: q = {done[0]['pulloff']:.6g} at {key} = {done[0][key]:.6g} ... "
                         f"q = {done[-1]['pulloff']:.6g} at {key} = {done[-1][key]:.6g}")
    else:
        load = result.scene.load
        lines.append(f"pull-off: not computed (each row is an equilibrium at load.{load.key} = {load.given:.6g})")
    lines.append(f"{len(rows)} rows over {key} written to {output}")
    for flag, what in (("h_kelvin_ok", "have h_K < 0.5 nm (the continuum meniscus is below molecular size)"),
                       ("thin_gap_ok", "have h(b)/b above the thin-gap limit 0.2")):
        bad = sum(r.get(flag) is False for r in rows)
        if bad:
            lines.append(f"note: {bad} rows {what} (column {flag} = 0)")
    for kind in ("flag", "failed"):
        n = sum(kind in (r.get("status") or "") for r in rows)
        if n:
            lines.append(f"note: {n} rows are marked {kind!r} in column status")
    return "\n".join(lines)
