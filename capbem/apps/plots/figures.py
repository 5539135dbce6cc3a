"""Plots (matplotlib is an optional extra: ``pip install 'capbem[plot]'``).

``pressure_plot`` draws the pressure of a scene (``capbem demo``);
``render`` draws the paper's Figs 2-6 (``capbem figures``) from the data of
:mod:`capbem._figdata`. Line code of Figs 4-6: colour = curve of the paper;
thick = BEM exact approach (solid stable, dashed unstable), thin coloured =
BEM simplified approach (dotted stable, faint dashed unstable), thin black =
the corrected series over each (solid stable, dashed unstable); filled dot =
BEM pull-off (exact), open dot = BEM pull-off (simplified), plus = series.
"""

import os
import sys

import numpy as np

from capbem.apps.output import save_figure

__all__ = ["pressure_plot", "FIGURES", "render"]


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def _save(fig, path, force):
    if os.path.exists(path) and not force:
        print(f"capbem: {os.path.abspath(path)} exists; plot not written (pass --force to overwrite)",
              file=sys.stderr)
        return False
    save_figure(fig, path, force=True)
    return True


def pressure_plot(scene, path, force=False):
    """P(rho) of the scene's equilibria with the dry pressure at the same contact radius.

    Returns True when the file was written, False when matplotlib is missing
    or the file exists and ``force`` is off.
    """
    plt = _pyplot()
    if plt is None:
        print("capbem: matplotlib is not installed; no plot written (pip install 'capbem[plot]')", file=sys.stderr)
        return False
    from capbem.api.run import solve

    result = solve(scene)
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, sol in enumerate(result.solutions):
        st = sol.state
        rho = np.linspace(0.0, 1.0, 201)
        p = st.operator.pressure(st.response, sol.p0, rho * sol.a)
        dry = st.operator.basis.pressure(st.response.coef_dry, rho)
        ax.plot(rho, p, "-", label=f"meniscus, delta = b/a = {sol.b / sol.a:.3g}")
        ax.plot(rho, dry, "--", label="dry, same contact radius")
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"$P = p/p^*$")
    ax.legend()
    fig.tight_layout()
    try:
        return _save(fig, path, force)
    finally:
        plt.close(fig)


# ----------------------------------------------------------------------------
# The paper's figures.

FIGURES = ("fig2", "fig3", "fig4", "fig5", "fig6")
_Q = r"$Q = A^{2/(2n-1)}\,q/p^*$"
_SERIES = {"color": "k", "lw": 0.7}


def _runs(stable):
    """(start, stop, flag) runs of equal stability, each overlapping the next by one point."""
    cuts = [0] + [i for i in range(1, len(stable)) if stable[i] != stable[i - 1]] + [len(stable)]
    return [(lo, min(hi + 1, len(stable)), bool(stable[lo])) for lo, hi in zip(cuts[:-1], cuts[1:])]


def _clip(q, y, qlim):
    """y with the points beyond the load axis blanked, keeping one point past each edge."""
    out = (q < qlim[0]) | (q > qlim[1])
    keep = ~out | ~np.roll(out, 1) | ~np.roll(out, -1)
    return np.where(keep, y, np.nan)


def _curve(ax, curve, yname, color, qlim, mark=True):
    """One load curve (BEM and series) of quantity yname against Q."""
    exact = curve.approach == "exact"
    y = curve.alpha if yname == "alpha" else curve.beta - curve.alpha if yname == "width" else getattr(curve, yname)
    y = _clip(curve.Q, y, qlim)
    for lo, hi, flag in _runs(curve.stable):
        if exact:
            ax.plot(curve.Q[lo:hi], y[lo:hi], "-" if flag else "--", color=color, lw=2.0)
        else:
            ax.plot(curve.Q[lo:hi], y[lo:hi], ls=":" if flag else (0, (3, 3)), color=color, lw=1.3,
                    alpha=1.0 if flag else 0.5)
    s = curve.series
    ys = s["alpha"] if yname == "alpha" else s["beta"] - s["alpha"] if yname == "width" else s[yname]
    ys = _clip(s["Q"], ys, qlim)
    for lo, hi, flag in _runs(s["stable"]):
        ax.plot(s["Q"][lo:hi], ys[lo:hi], "-" if flag else "--", **_SERIES)
    if mark:
        i = curve.ipull
        ax.plot(curve.Q[i], y[i], "o", ms=6, color=color if exact else "w", mec=color if not exact else "k")
        p = curve.series_pull
        yp = p.alpha if yname == "alpha" else p.beta - p.alpha if yname == "width" else getattr(p, yname)
        ax.plot(p.Q, yp, "+", color="k", ms=8)
    ax.set_xlim(*qlim)


def _fit_y(ax, qlim, bottom=None):
    """y limits from the plotted points inside the load axis only."""
    ys = []
    for line in ax.lines:
        x, y = (np.asarray(v, dtype=float) for v in line.get_data())
        if x.size == y.size and x.size:
            ys.append(y[(x >= qlim[0]) & (x <= qlim[1]) & np.isfinite(y)])
    ys = np.concatenate(ys) if ys else np.array([])
    if ys.size:
        lo, hi = float(ys.min()), float(ys.max())
        pad = 0.05 * (hi - lo or abs(hi) or 1.0)
        ax.set_ylim(lo - pad if bottom is None else bottom, hi + pad)


def _key(ax, extra=(), loc="upper left"):
    """The line-code legend shared by the load-curve figures."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.3", lw=2.0, label="BEM exact, stable"),
               Line2D([], [], color="0.3", lw=2.0, ls="--", label="BEM exact, unstable"),
               Line2D([], [], color="0.3", lw=1.3, ls=":", label="BEM simplified (faint dashed: unstable)"),
               Line2D([], [], label="series (2.12)-(2.22), corrected", **_SERIES),
               Line2D([], [], color="0.3", marker="o", ls="", label="pull-off, exact (open: simplified)"),
               Line2D([], [], color="k", marker="+", ls="", label="pull-off, series")]
    handles += list(extra)
    ax.legend(handles=handles, fontsize=7, loc=loc)


def _curves_legend(ax, labels, loc="lower right"):
    from matplotlib.lines import Line2D

    leg = ax.legend(handles=[Line2D([], [], color=f"C{i}", lw=2.0, label=t) for i, t in enumerate(labels)],
                    fontsize=7, loc=loc)
    ax.add_artist(leg)


def _fig2(plt, data):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, n in enumerate(data["ns"]):
        for eq in data[n]:
            c = f"C{i}"
            d = eq.beta / eq.alpha
            if eq.approach == "exact":
                ax.plot(eq.rho_p, eq.P, "-", color=c, lw=2.0,
                        label=f"{i + 1}: n = {n}, meniscus, BEM exact: $\\delta$ = {d:.3f}, $P_0$ = {eq.P0:.4f}")
                ax.plot(eq.rho_p, eq.P_dry, "--", color=c, lw=1.5, label=f"{i + 1}: n = {n}, dry, same $\\alpha$ = {eq.alpha:.4f}")
                ax.plot(eq.rho_p, eq.P_dry_series, "--", **_SERIES)
            else:
                ax.plot(eq.rho_p, eq.P, ":", color=c, lw=1.3,
                        label=f"{i + 1}: n = {n}, BEM simplified: $\\delta$ = {d:.3f}, $P_0$ = {eq.P0:.4f}")
            ax.plot(eq.rho_p, eq.P_series, "-", **_SERIES)
    ax.plot([], [], "-", label="series, corrected (thin black)", **_SERIES)
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"$P = p/p^*$")
    ax.set_title(f"Fig. 2: contact pressure, Q = {data['Q']:g}, K = {data['K']:g}, V = {data['V']:g}")
    ax.legend(fontsize=7)
    return fig


def _fig3(plt, data):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for i, (label, eqs) in enumerate(data["cases"]):
        for eq in eqs:
            d = eq.beta / eq.alpha
            u1 = -eq.U
            if eq.approach == "exact":
                ax.plot(eq.rho_u, u1, "--" if eq.V > 1e-4 else "-", color=f"C{i}", lw=2.0,
                        label=f"{label}: $\\delta$ = {d:.3f}")
                ax.plot(d, float(np.interp(d, eq.rho_u, u1)), "v", color=f"C{i}", ms=7)
            else:
                ax.plot(eq.rho_u, u1, ":", color=f"C{i}", lw=1.3, label=f"{label}, BEM simplified")
            ax.plot(eq.rho_u, -eq.U_series, "-", **_SERIES)
    ax.plot([], [], "-", label="series, corrected (thin black)", **_SERIES)
    ax.plot([], [], "v", color="0.3", label=r"meniscus edge $\rho = \delta = b/a$")
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"$U_1 = -U = -A^{1/(2n-1)}\,u$")
    ax.set_title(f"Fig. 3: surface outside the contact, n = {data['n']}, K = {data['K']:g}")
    ax.legend(fontsize=7)
    return fig


def _fig4(plt, data):
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(3, 1, figsize=(7, 10), sharex=True)
    qlim = data["qlim"]
    for ax, name, label in zip(axes, ("alpha", "width", "C"), (r"$\alpha$", r"$\beta - \alpha$", r"$C$")):
        for i, (_, pair) in enumerate(data["curves"]):
            for curve in pair:
                _curve(ax, curve, name, f"C{i}", qlim)
        if name != "width":
            ax.plot(data["hertz"]["Q"], data["hertz"][name], "-.", color="k", lw=1.2)
        _fit_y(ax, qlim)
        ax.set_ylabel(label)
        ax.axvline(0.0, color="0.6", lw=0.5)
    _curves_legend(axes[0], [t for t, _ in data["curves"]])
    _key(axes[1], [Line2D([], [], color="k", ls="-.", label="Hertz (dry)")], loc="upper right")
    axes[-1].set_xlabel(_Q)
    axes[0].set_title(f"Fig. 4: contact radius, meniscus width and indentation, n = {data['n']}")
    return fig


def _p0_panel(ax, block, title):
    for i, (_, pair) in enumerate(block["curves"]):
        for curve in pair:
            _curve(ax, curve, "P0", f"C{i}", block["qlim"])
    _fit_y(ax, block["qlim"])
    ax.set_xlabel(_Q)
    ax.set_ylabel(r"$P_0 = p_0/p^*$")
    ax.set_title(title, fontsize=9)
    ax.axvline(0.0, color="0.6", lw=0.5)
    _curves_legend(ax, [t for t, _ in block["curves"]])


def _fig5(plt, data):
    fig, axes = plt.subplots(2, 1, figsize=(7, 9))
    _p0_panel(axes[0], data["a"], f"Fig. 5: Laplace pressure, n = 1, V = {data['a']['V']:g}")
    _p0_panel(axes[1], data["b"], f"(b) capbem addition, text claim for n > 1: n = 2, V = {data['b']['V']:g}")
    _key(axes[0], loc="center right")
    fig.tight_layout()
    return fig


def _fig6(plt, data):
    fig, axes = plt.subplots(2, 1, figsize=(7, 10))
    for ax, key, n in zip(axes, ("a", "b"), (1, 3)):
        block = data[key]
        for i, (_, pair) in enumerate(block["curves"]):
            for curve in pair:
                _curve(ax, curve, "Fa", f"C{i}", block["qlim"])
        q = np.linspace(*block["qlim"], 3)
        ax.plot(q, -q, color="0.6", lw=0.8)
        _fit_y(ax, block["qlim"], bottom=0.0)
        ax.set_xlabel(_Q)
        ax.set_ylabel(r"$F_a = A^{2/(2n-1)}\,f_a/p^*$")
        ax.set_title(f"Fig. 6{key}: adhesion force, n = {n} (grey: $F_a = -Q$, the $\\gamma = 0$ line)", fontsize=9)
        _curves_legend(ax, [t for t, _ in block["curves"]])
    _key(axes[0])
    fig.text(0.5, 0.005, data["reading"].replace("; (a)", ";\n(a)"), ha="center", va="bottom", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig


_DRAW = {"fig2": _fig2, "fig3": _fig3, "fig4": _fig4, "fig5": _fig5, "fig6": _fig6}


def render(out, points=None, force=False, progress=None):
    """Compute and write fig2.png ... fig6.png into ``out``; returns the paths written.

    Refuses (FileExistsError) before computing anything when a target exists
    and ``force`` is off. ``progress`` is called with a short message per step.
    """
    from capbem.apps import figdata as fd
    plt = _pyplot()
    if plt is None:
        raise ImportError("matplotlib is not installed (pip install 'capbem[plot]')")
    os.makedirs(out, exist_ok=True)
    paths = [os.path.join(out, f"{name}.png") for name in FIGURES]
    existing = [p for p in paths if os.path.exists(p)]
    if existing and not force:
        raise FileExistsError(f"{existing[0]} exists; pass --force to overwrite it")
    for name, path in zip(FIGURES, paths):
        if progress:
            progress(f"computing {name}")
        fig = _DRAW[name](plt, fd.figure_data(name, points or fd.POINTS))
        try:
            _save(fig, path, True)
        finally:
            plt.close(fig)
        if progress:
            progress(f"wrote {path}")
    return paths
