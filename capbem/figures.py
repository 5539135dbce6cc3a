"""Plots (matplotlib is an optional extra: ``pip install 'capbem[plot]'``)."""

import os
import sys
import tempfile

import numpy as np

__all__ = ["pressure_plot"]


def _pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def _save(fig, path, force):
    path = os.path.abspath(path)
    if os.path.exists(path) and not force:
        print(f"capbem: {path} exists; plot not written (pass --force to overwrite)", file=sys.stderr)
        return False
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".capbem-", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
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
    from .api import solve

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
