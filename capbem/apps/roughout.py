"""What `capbem solve`/`sweep` write for a rough surface: the CSV, the pull-off summary and the plot.

A RoughCurve (force-separation curve) and a RoughHumidity (pull-off against
relative humidity) are both written as one block of CSV rows per law, headed by
``# warning:`` lines; :func:`rough_output` gives the text, the summary lines and
the function that plots it. :func:`table_map` puts the table builds of a run on
the executors (:mod:`capbem.apps.executors`, the ones ``capbem map`` uses), and
:class:`TableStore` keeps the law families of ``--tables DIR`` between runs.
"""

from concurrent.futures.process import BrokenProcessPool
import os
import zipfile

import numpy as np

from capbem.apps.executors import results
from capbem.apps.output import replace_atomically
from capbem.errors import CapbemError

__all__ = ["rough_output", "table_map", "TableStore"]


class TableStore:
    """A directory of law families over the Kelvin parameter: ``{law}_tol{tol}.npz``, one per law and tolerance.

    A family is written whole or not at all (a temporary file renamed onto
    its name). A grown family replaces the one it grew from: it covers every
    Kelvin parameter and approach the old one did, so nothing is lost. A file
    that is not a family of this capbem is an error naming it, never rebuilt over.
    """

    def __init__(self, directory):
        if os.path.exists(directory) and not os.path.isdir(directory):
            raise CapbemError(f"--tables {directory!r} is a file, not a directory")
        self.directory = directory  # made when the first family is saved

    def path(self, name, tol):
        return os.path.join(self.directory, f"{name}_tol{tol:.0e}.npz")

    def load(self, name, tol):
        path = self.path(name, tol)
        if not os.path.exists(path):
            return None
        from capbem.rough.family import LawFamily  # here: every CLI run imports this module, few read tables

        try:
            with np.load(path, allow_pickle=False) as arrays:
                family = LawFamily.from_arrays(dict(arrays))
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as exc:
            raise CapbemError(f"{path} is not a law family this capbem can read ({exc}); move it away") from None
        if family.grid.outer_deformation != (name == "exact"):
            raise CapbemError(f"{path} holds the other law (outer deformation {family.grid.outer_deformation})")
        return family

    def save(self, name, tol, family):
        def writer(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **family.to_arrays())

        os.makedirs(self.directory, exist_ok=True)
        replace_atomically(self.path(name, tol), writer)


def table_map(workers=None, scheduler=None):
    """The ``map_tasks`` of :mod:`capbem.api.rough` on the executors; None (build here) for one worker, no scheduler.

    ``scheduler`` (a Dask address) wins over ``workers`` (local processes). A
    table that fails in a worker raises its own error here; a worker that dies
    (killed, out of memory) is a CapbemError naming it, never a wait.
    """
    if not scheduler and (workers or 1) <= 1:
        return None

    def map_tasks(task, context, points):
        try:
            return list(results(task, context, points, workers=workers, scheduler=scheduler))
        except BrokenProcessPool as exc:
            raise CapbemError(f"a worker process building the asperity tables died ({exc}); run with --workers 1 "
                              "to build them in this process and see why") from None

    return map_tasks


def _cell(v):
    return str(v) if isinstance(v, (str, bool)) else f"{v:.17g}"


def _curve_summary(result):
    """One line per law: its pull-off over a range of separations, or its force at the one separation."""
    out = []
    single = len(result.table()[1]) == len(result.laws)  # one row per law: a solve at one separation
    for law, (d, f) in result.pulloff().items():
        info = result.laws[law]
        if single:
            head, what = "force", f"{f:.6g} N at separation {d:.6g} m"
        else:
            head = "pull-off"
            what = f"most tensile force {f:.6g} N at separation {d:.6g} m" if f < 0 else "no tensile force on the range"
        out.append(f"{head}: {law} law, {what} (table error {info['table_error']:.2g}, quadrature "
                   f"{info['quadrature_error']:.2g})")
    return out


def _humidity_summary(result):
    out = []
    for law in result.laws():
        rh, _, f, _ = result.series(law)
        i = min(range(len(f)), key=lambda k: f[k])
        out.append(f"pull-off: {law} law, most tensile {f[i]:.6g} N at RH = {rh[i]:.3g}")
    return out


def rough_output(result):
    """(CSV text, summary lines, plot(result, path, force)) of a RoughCurve or RoughHumidity."""
    from capbem.apps.plots import roughplot

    humidity = type(result).__name__ == "RoughHumidity"
    names, rows = result.table()
    lines = [f"# warning: {w}" for w in result.warnings] + [",".join(names)]
    text = "\n".join(lines + [",".join(_cell(v) for v in r) for r in rows]) + "\n"
    summary = _humidity_summary(result) if humidity else _curve_summary(result)
    return text, summary, roughplot.plot_rough_humidity if humidity else roughplot.plot_rough
