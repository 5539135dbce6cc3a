"""The paper's figures and the pressure plot of ``capbem demo`` (matplotlib: ``pip install 'capbem[plot]'``).

``pressure_plot`` draws the pressure of a scene (``capbem demo``);
``render`` draws the paper's Figs 2-6 (``capbem figures``) from the data of
:mod:`capbem.apps.figdata`. One line style per approach in every figure
(:data:`STYLES`): thick solid = BEM exact, dashed = BEM simplified, thin black
solid = series exact, thin black dotted = series simplified (the corrected
series (2.12)-(2.22)); colour = the paper's curve or case; a faint line is the
unstable branch. Pull-off: filled dot = BEM exact, open dot = BEM simplified,
plus = series exact, cross = series simplified.
"""

import os

import numpy as np

from capbem.apps.output import refuse_existing, save_figure
from capbem.apps.plots import pyplot

__all__ = ["pressure_plot", "FIGURES", "STYLES", "render"]


def pressure_plot(scene, path, force=False):
    """Draw P(rho) of the scene's equilibria with the dry pressure at the same contact radius to ``path``.

    OutputExists when ``path`` exists and ``force`` is off; MissingDependency without matplotlib.
    """
    plt = pyplot()
    refuse_existing(path, force=force)
    from capbem.api.run import solve

    result = solve(scene)
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, sol in enumerate(result.solutions):
        rho = np.linspace(0.0, 1.0, 201)
        p, dry = sol.pressure(rho * sol.a), sol.dry_pressure(rho * sol.a)
        ax.plot(rho, p, "-", color=f"C{i}", label=f"meniscus, $\\delta = b/a$ = {sol.b / sol.a:.3g}")
        ax.plot(rho, dry, "--", color=f"C{i}", label="dry, same contact radius")
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"$P = p/p^*$")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, force=True)


# ----------------------------------------------------------------------------
# The paper's figures.

FIGURES = ("fig2", "fig3", "fig4", "fig5", "fig6")
_Q = r"$Q = A^{2/(2n-1)}\,q/p^*$"
#: the line style of each (method, approach); colour is the curve's unless given
STYLES = {
    ("BEM", "exact"): {"ls": "-", "lw": 2.2},
    ("BEM", "simplified"): {"ls": (0, (5, 2)), "lw": 1.4},
    ("series", "exact"): {"ls": "-", "lw": 0.8, "color": "k"},
    ("series", "simplified"): {"ls": (0, (1, 1.5)), "lw": 1.1, "color": "k"},
}
#: the dry pressure at the same contact radius (Fig. 2)
_DRY = {"BEM": {"ls": "-.", "lw": 1.4}, "series": {"ls": "-.", "lw": 0.8, "color": "k"}}
_UNSTABLE_ALPHA = 0.35
_PULL = {("BEM", "exact"): {"marker": "o", "ms": 6, "mec": "k"},
         ("BEM", "simplified"): {"marker": "o", "ms": 6, "mfc": "w"},
         ("series", "exact"): {"marker": "+", "ms": 8, "color": "k"},
         ("series", "simplified"): {"marker": "x", "ms": 5, "color": "k"}}


def _style(method, approach, color, stable=True):
    """The line keywords of one approach (STYLES), in ``color`` unless black, faint when unstable."""
    return {"color": color, **STYLES[(method, approach)], "alpha": 1.0 if stable else _UNSTABLE_ALPHA}


def _label(method, approach):
    return f"{method} {approach}" if method == "BEM" else f"series (2.12)-(2.22) corrected, {approach}"


def _approach_handles(unstable=False, pulloff=False, color="0.3"):
    """Legend entries for the four approaches (and the faint unstable branch, the pull-off markers)."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], label=_label(*key), **_style(*key, color)) for key in STYLES]
    if unstable:
        handles.append(Line2D([], [], label="faint: unstable branch", **_style("BEM", "exact", color, False)))
    if pulloff:
        handles += [Line2D([], [], ls="", label=f"pull-off, {_label(*key)}", **{"color": color, **_PULL[key]})
                    for key in _PULL]
    return handles


def _runs(stable):
    """(start, stop, flag) runs of equal stability, each overlapping the next by one point."""
    cuts = [0] + [i for i in range(1, len(stable)) if stable[i] != stable[i - 1]] + [len(stable)]
    return [(lo, min(hi + 1, len(stable)), bool(stable[lo])) for lo, hi in zip(cuts[:-1], cuts[1:])]


def _clip(q, y, qlim):
    """y with the points beyond the load axis blanked, keeping one point past each edge."""
    out = (q < qlim[0]) | (q > qlim[1])
    keep = ~out | ~np.roll(out, 1) | ~np.roll(out, -1)
    return np.where(keep, y, np.nan)


def _y(values, yname):
    """The plotted quantity of a curve, its series dict or its pull-off: alpha, the width beta - alpha, or a field."""
    get = values.__getitem__ if isinstance(values, dict) else lambda k: getattr(values, k)
    if yname == "width":
        return get("beta") - get("alpha")
    return get(yname)


def _curve(ax, curve, yname, color, qlim, mark=True):
    """One load curve (BEM and series, one approach) of quantity yname against Q."""
    ap = curve.approach
    y = _clip(curve.Q, _y(curve, yname), qlim)
    for lo, hi, flag in _runs(curve.stable):
        ax.plot(curve.Q[lo:hi], y[lo:hi], **_style("BEM", ap, color, flag))
    s = curve.series
    ys = _clip(s["Q"], _y(s, yname), qlim)
    for lo, hi, flag in _runs(s["stable"]):
        ax.plot(s["Q"][lo:hi], ys[lo:hi], **_style("series", ap, color, flag))
    if mark:
        i = curve.ipull
        ax.plot(curve.Q[i], y[i], ls="", color=color, **_PULL[("BEM", ap)])
        p = curve.series_pull
        ax.plot(p.Q, _y(p, yname), ls="", **{"color": color, **_PULL[("series", ap)]})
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
    ax.legend(handles=_approach_handles(unstable=True, pulloff=True) + list(extra), fontsize=7, loc=loc)


def _curves_legend(ax, labels, loc="lower right", **where):
    from matplotlib.lines import Line2D

    leg = ax.legend(handles=[Line2D([], [], color=f"C{i}", lw=2.0, label=t) for i, t in enumerate(labels)],
                    fontsize=7, loc=loc, title="colour: curve of the paper", title_fontsize=7, **where)
    ax.add_artist(leg)


def _fig2(plt, data):
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(7, 5.6))
    fig.subplots_adjust(bottom=0.3)
    cases = []
    for i, n in enumerate(data["ns"]):
        c = f"C{i}"
        for eq in data[n]:
            ap = eq.approach
            ax.plot(eq.rho_p, eq.P, **_style("BEM", ap, c))
            ax.plot(eq.rho_p, eq.P_series, **_style("series", ap, c))
            if ap == "exact":
                ax.plot(eq.rho_p, eq.P_dry, color=c, **_DRY["BEM"])
                ax.plot(eq.rho_p, eq.P_dry_series, **_DRY["series"])
        exact, simple = data[n]
        cases.append(f"{i + 1}: n = {n}, exact: $\\alpha$ = {exact.alpha:.4f}, $\\delta$ = "
                     f"{exact.beta / exact.alpha:.3f}, $P_0$ = {exact.P0:.4f}\nsimplified: $\\alpha$ = {simple.alpha:.4f}, "
                     f"$\\delta$ = {simple.beta / simple.alpha:.3f}, $P_0$ = {simple.P0:.4f}")
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"contact pressure $P = p/p^*$")
    ax.set_title(f"Fig. 2: contact pressure, Q = {data['Q']:g}, K = {data['K']:g}, V = {data['V']:g}")
    handles = _approach_handles() + [
        Line2D([], [], color="0.3", label="BEM dry, same contact radius as exact", **_DRY["BEM"]),
        Line2D([], [], label="series dry, same contact radius", **_DRY["series"])]
    _curves_legend(ax, cases, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    return fig


def _fig3(plt, data):
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(7, 4.8))
    cases = []
    for i, (label, eqs) in enumerate(data["cases"]):
        c = f"C{i}"
        for eq in eqs:
            ap = eq.approach
            ax.plot(eq.rho_u, -eq.U, **_style("BEM", ap, c))
            ax.plot(eq.rho_u, -eq.U_series, **_style("series", ap, c))
            if ap == "exact":
                d = eq.beta / eq.alpha
                ax.plot(d, float(np.interp(d, eq.rho_u, -eq.U)), "v", color=c, ms=7)
        exact, simple = eqs
        cases.append(f"{label}: $\\delta$ = {exact.beta / exact.alpha:.3f} exact, "
                     f"{simple.beta / simple.alpha:.3f} simplified")
    ax.set_xlabel(r"$\rho = r/a$")
    ax.set_ylabel(r"surface $U_1 = -U = -A^{1/(2n-1)}\,u$")
    ax.set_title(f"Fig. 3: surface outside the contact, n = {data['n']}, K = {data['K']:g}")
    handles = _approach_handles() + [
        Line2D([], [], ls="", marker="v", color="0.3", label=r"meniscus edge $\rho = \delta = b/a$ (BEM exact)")]
    _curves_legend(ax, cases, loc="lower right")
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    return fig


def _fig4(plt, data):
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(3, 1, figsize=(7, 10), sharex=True)
    qlim = data["qlim"]
    labels = (r"contact radius $\alpha = A^{1/(2n-1)}\,a$", r"meniscus width $\beta - \alpha$",
              r"indentation $C = A^{1/(2n-1)}\,c$")
    for ax, name, label in zip(axes, ("alpha", "width", "C"), labels):
        for i, (_, pair) in enumerate(data["curves"]):
            for curve in pair:
                _curve(ax, curve, name, f"C{i}", qlim)
        if name != "width":
            ax.plot(data["hertz"]["Q"], data["hertz"][name], "-.", color="0.45", lw=1.2)
        _fit_y(ax, qlim)
        ax.set_ylabel(label)
        ax.axvline(0.0, color="0.6", lw=0.5)
    _curves_legend(axes[0], [t for t, _ in data["curves"]])
    _key(axes[1], [Line2D([], [], color="0.45", ls="-.", lw=1.2, label="Hertz (dry)")], loc="upper right")
    axes[-1].set_xlabel("load " + _Q)
    axes[0].set_title(f"Fig. 4: contact radius, meniscus width and indentation, n = {data['n']}")
    return fig


def _p0_panel(ax, block, title):
    for i, (_, pair) in enumerate(block["curves"]):
        for curve in pair:
            _curve(ax, curve, "P0", f"C{i}", block["qlim"])
    _fit_y(ax, block["qlim"])
    ax.set_xlabel("load " + _Q)
    ax.set_ylabel(r"Laplace pressure $P_0 = p_0/p^*$")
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
        ax.set_xlabel("load " + _Q)
        ax.set_ylabel(r"adhesion force $F_a = A^{2/(2n-1)}\,f_a/p^*$")
        ax.set_title(f"Fig. 6{key}: adhesion force, n = {n} (grey: $F_a = -Q$, the $\\gamma = 0$ line)", fontsize=9)
        _curves_legend(ax, [t for t, _ in block["curves"]])
    _key(axes[0])
    fig.text(0.5, 0.005, data["reading"].replace("; (a)", ";\n(a)"), ha="center", va="bottom", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig


_DRAW = {"fig2": _fig2, "fig3": _fig3, "fig4": _fig4, "fig5": _fig5, "fig6": _fig6}


def render(out, points=None, force=False, progress=None):
    """Compute and write fig2.png ... fig6.png into ``out``; returns the paths written.

    Refuses (OutputExists) before computing anything when a target exists
    and ``force`` is off; MissingDependency without matplotlib. ``progress``
    is called with a short message per step.
    """
    from capbem.apps import figdata as fd

    if points is not None and not (isinstance(points, int) and points >= 1):
        raise ValueError(f"points = {points!r}: the contact radii per traced curve must be a positive integer")
    plt = pyplot()
    paths = [os.path.join(out, f"{name}.png") for name in FIGURES]
    if os.path.isdir(out):
        refuse_existing(*paths, force=force)
    else:  # the folder is created here: it must not be a file, and its own folder must exist
        refuse_existing(out, hint="--out names the folder for the figures")
    os.makedirs(out, exist_ok=True)
    for name, path in zip(FIGURES, paths):
        if progress:
            progress(f"computing {name}")
        fig = _DRAW[name](plt, fd.figure_data(name, fd.POINTS if points is None else points))
        save_figure(fig, path, force=True)
        if progress:
            progress(f"wrote {path}")
    return paths
