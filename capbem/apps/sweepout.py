"""The CSV and the printed summary of a quantity sweep (``capbem sweep`` on ``[sweep] quantity``)."""

import csv
import io

__all__ = ["quantity_csv", "quantity_summary"]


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
