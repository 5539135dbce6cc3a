"""The PNG of ``capbem fit``: the data, the fitted capbem curve, the comparison fits, residuals below.

Data are black dots; the capbem fit a thick solid blue line (its traced approach-retract path,
shifted by the fitted offset and baseline) with its values at the data as blue crosses; each
comparison model its own colour and line style at the data positions. The lower panel shows the
residuals (data - model) of every model in the same styles. Forces in nN and positions in nm for
an SI scene; pull-off against humidity in % RH and nN.
"""

from capbem.apps.output import save_figure
from capbem.apps.plots import pyplot

__all__ = ["plot_fit"]

_COMPARISON_STYLES = {
    "rigid": dict(color="tab:green", ls=":", lw=1.6),
    "maugis_dugdale": dict(color="tab:purple", ls="-.", lw=1.4),
    "jkr": dict(color="tab:orange", ls=(0, (5, 2)), lw=1.2),
    "dmt": dict(color="tab:brown", ls=(0, (1, 1, 3, 1)), lw=1.2),
}
_LABELS = {"rigid": "rigid bridge", "maugis_dugdale": "Maugis-Dugdale", "jkr": "JKR", "dmt": "DMT"}


def _path(result, direction):
    """The fitted path of one direction in data coordinates: runs split at jumps."""
    off = result["values"].get("offset", 0.0)
    base = result["values"].get("baseline", 0.0)
    runs, run, last = [], [], None
    for d, z, q in result.get("curve") or []:
        if d != direction:
            continue
        if last is not None and z == last:
            runs.append(run)
            run = []
        run.append((z + off, q + base))
        last = z
    if run:
        runs.append(run)
    return runs


def plot_fit(result, data, path, si=True, force=False):
    """Draw the fit ``result`` (fit_scene's dict) of ``data`` (FitData) to the PNG ``path``."""
    plt = pyplot()
    humidity = data.kind == "humidity"
    sx = (100.0 if humidity else 1e9) if si else 1.0
    sy = 1e9 if si else 1.0
    fig, (ax, axr) = plt.subplots(2, 1, figsize=(7, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1.2]})
    x = [v * sx for v in data.x]
    ax.plot(x, [v * sy for v in data.y], "o", color="k", ms=3.5, mfc="none", label="data", zorder=3)
    fitted = result["fitted"]
    for direction, ls in (("approach", "-"), ("retract", "--")):
        if direction not in data.direction:
            continue
        for k, run in enumerate(_path(result, direction)):
            lo, hi = min(data.x), max(data.x)
            run = [(z, q) for z, q in run if lo <= z <= hi]
            if len(run) > 1:
                label = f"capbem fit ({direction})" if k == 0 and humidity is False else None
                ax.plot([z * sx for z, _ in run], [q * sy for _, q in run], color="tab:blue", ls=ls, lw=2.2,
                        label=label)
    ax.plot(x, [v * sy for v in fitted], "x", color="tab:blue", ms=4,
            label="capbem fit at the data" if not humidity else "capbem fit")
    axr.plot(x, [(d - f) * sy for d, f in zip(data.y, fitted)], "x-", color="tab:blue", lw=1.0, ms=4,
             label="capbem")
    for name, comp in (result.get("comparisons") or {}).items():
        if "fitted" not in comp:
            continue
        style = _COMPARISON_STYLES.get(name, dict(color="0.4", ls="-", lw=1.0))
        label = f"{_LABELS.get(name, name)} (residual norm {comp['residual_norm'] * sy:.3g}{' nN' if si else ''})"
        ax.plot(x, [v * sy for v in comp["fitted"]], label=label, **style)
        axr.plot(x, [(d - f) * sy for d, f in zip(data.y, comp["fitted"])], **style)
    axr.axhline(0.0, color="0.6", lw=0.6)
    ax.axhline(0.0, color="0.6", lw=0.6)
    unit_y = "nN" if si else "p* L²"
    if humidity:
        axr.set_xlabel("relative humidity, %" if si else "relative humidity")
        ax.set_ylabel(f"pull-off force, {unit_y}")
    else:
        if (result.get("model") or {}).get("spring") is not None:  # the data's column is the spring's base
            axr.set_xlabel("base position Z = c + q/k, nm" if si else "base position Z / L")
        else:
            axr.set_xlabel("approach c, nm (negative: separation)" if si else "approach c / L")
        ax.set_ylabel(f"force, {unit_y} (compressive positive)")
    axr.set_ylabel(f"residual, {unit_y}")
    ax.set_title(f"capbem fit: residual norm {result['residual_norm'] * sy:.3g} {unit_y}", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, force)
