"""Measured data for ``capbem fit``: a force-distance CSV, a pull-off-against-humidity CSV, or an AFM file.

Two CSV layouts (a header row names the columns; ``#`` lines are comments):

* ``approach, force[, direction]``: the approach c in m (the paper's c, ``capbem sweep``'s
  column ``c``; negative is a separation), or for a scene on a spring (``[sweep]
  spring_stiffness``) the spring's base position Z = c + q/k (``capbem sweep``'s column
  ``position``), and the force in N, compressive positive; ``direction``
  is ``approach`` or ``retract`` (default ``approach``). Within one direction the approach must
  be monotone (rising on approach, falling on retract), as a recorded curve is.
* ``relative_humidity, pulloff``: the humidity in (0, 1) and the pull-off force in N (the most
  tensile load, negative); the humidities must rise strictly.

AFM files are read with afmformats (``pip install 'capbem[afm]'``): its ``height (measured)``
(or ``height (piezo)``) and ``force`` columns become ``approach = -(height - min(height))``
(see :func:`read_afm`). A ``.csv`` or ``.txt`` whose header is neither layout above goes to
afmformats too (AFM Workshop and NT-MDT write such text files). Every error is a SceneError
(exit 2) naming the file and the line (an AFM file: the row) or column; a non-finite value is
refused by both readers alike, never dropped.
"""

import csv
import logging
import math
import os
from dataclasses import dataclass

import numpy as np

from capbem.errors import SceneError

__all__ = ["FitData", "read_data", "read_csv", "read_afm", "DIRECTIONS"]

DIRECTIONS = ("approach", "retract")
_CURVE, _HUMIDITY = ("approach", "force"), ("relative_humidity", "pulloff")


@dataclass(frozen=True)
class FitData:
    """kind "curve": x = approach (m), y = force (N), direction per row; kind "humidity": x = RH, y = pull-off."""

    kind: str
    x: np.ndarray
    y: np.ndarray
    direction: tuple
    source: str

    def to_dict(self):
        out = {"kind": self.kind, "source": self.source, "points": int(self.x.size),
               "x": self.x.tolist(), "y": self.y.tolist()}
        if self.kind == "curve":
            out["direction"] = list(self.direction)
        return out


def _error(source, where, message, kind=SceneError):
    err = kind(message, key=where, source=source)
    err.text = message  # the message without the file and line prefix
    return err


class _ForeignHeader(SceneError):
    """A text file whose header is neither of capbem's layouts: perhaps an instrument's own export."""


def read_data(path):
    """FitData from ``path``: a capbem CSV (by its header), else an AFM file through afmformats."""
    if not os.path.isfile(path):  # else afmformats says only that it knows no format for the name
        why = "is a directory, not a data file" if os.path.isdir(path) else "does not exist"
        raise _error(str(path), None, f"cannot read the data file: {path} {why}")
    if not str(path).lower().endswith((".csv", ".txt")):
        return read_afm(path)
    try:
        return read_csv(path)
    except _ForeignHeader as exc:
        try:
            return read_afm(path)
        except SceneError as afm:
            raise _error(str(path), exc.key, f"{exc.text}; nor is it an AFM file: {afm.text}") from None


def _number(text, source, line, column):
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise _error(source, f"line {line}", f"column {column!r} holds {text!r}, not a number") from None
    if not math.isfinite(v):
        raise _error(source, f"line {line}", f"column {column!r} holds {text!r}: every value must be finite "
                     "(drop the row)")
    return v


def read_csv(path):
    """FitData from a CSV of ``approach, force[, direction]`` or ``relative_humidity, pulloff``."""
    source = str(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:  # not the locale's; a BOM is no header
            lines = [(i, ln) for i, ln in enumerate(fh, 1) if ln.strip() and not ln.lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise _error(source, None, f"cannot read the data file: {exc}") from None
    if not lines:
        raise _error(source, None, "the data file holds no rows")
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    if tuple(header[:2]) == _CURVE and set(header[2:]) <= {"direction"}:
        kind = "curve"
    elif tuple(header) == _HUMIDITY:
        kind = "humidity"
    else:
        raise _error(source, f"line {lines[0][0]}", f"header {header} is neither 'approach,force[,direction]' "
                     "nor 'relative_humidity,pulloff'", _ForeignHeader)
    xs, ys, dirs = [], [], []
    for line, text in lines[1:]:
        cells = [c.strip() for c in next(csv.reader([text]))]
        if len(cells) != len(header):
            raise _error(source, f"line {line}", f"{len(cells)} cells where the header has {len(header)}")
        xs.append(_number(cells[0], source, line, header[0]))
        ys.append(_number(cells[1], source, line, header[1]))
        d = cells[2] if len(cells) > 2 else "approach"
        if d not in DIRECTIONS:
            raise _error(source, f"line {line}", f"direction {d!r} is not one of {DIRECTIONS}")
        dirs.append(d)
    data = FitData(kind, np.array(xs), np.array(ys), tuple(dirs), source)
    _check_order(data, [ln for ln, _ in lines[1:]])
    return data


def _check_order(data, line_numbers):
    """SceneError at the first row that breaks the order its direction requires.

    Humidities rise strictly; approaches rise (approach) or fall (retract) within each
    direction, repeats allowed (a recorder may hold a position).
    """
    if data.x.size < 3:
        raise _error(data.source, None, f"{data.x.size} data rows: a fit needs at least 3")
    col = "relative_humidity" if data.kind == "humidity" else "approach"
    last = {}
    for i, (x, d) in enumerate(zip(data.x.tolist(), data.direction)):
        step = (x - last[d]) * (1.0 if d == "approach" else -1.0) if d in last else None
        bad = step is not None and (step <= 0 if data.kind == "humidity" else step < 0)
        if bad:
            what = ("rise strictly on a humidity sweep" if data.kind == "humidity" else
                    f"{'rise' if d == 'approach' else 'fall'} on {d}")
            raise _error(data.source, f"line {line_numbers[i]}", f"{col} = {x!r} after {last[d]!r}: it must {what}")
        last[d] = x
    if data.kind == "humidity":
        for i, (x, y) in enumerate(zip(data.x.tolist(), data.y.tolist())):
            if not 0.0 < x < 1.0:
                raise _error(data.source, f"line {line_numbers[i]}", f"relative_humidity = {x!r} is outside (0, 1)")
            if not y < 0.0:
                raise _error(data.source, f"line {line_numbers[i]}", f"pulloff = {y!r}: the pull-off is the most "
                             "tensile load, negative (compressive positive); give -|F| if these are magnitudes")


def _afm_curves(path, source):
    """afmformats.load_data(path), its failures as SceneErrors, its loader tracebacks kept off stderr."""
    try:
        import afmformats
        import afmformats.errors
    except ImportError:
        raise _error(source, None, "reading AFM files needs afmformats: pip install 'capbem[afm]'") from None
    # afmformats logs each failed loader's traceback; the message below says what failed
    logs = [logging.getLogger(n) for n in list(logging.root.manager.loggerDict) if n.split(".")[0] == "afmformats"]
    quiet = [log.disabled for log in logs]
    try:
        for log in logs:
            log.disabled = True
        return afmformats.load_data(path)
    except (Exception, afmformats.errors.AFMFileFormatError) as exc:  # the latter derives from BaseException
        raise _error(source, None, f"afmformats cannot read this file: {type(exc).__name__}: {exc}") from None
    finally:
        for log, q in zip(logs, quiet):
            log.disabled = q


def _refuse_nonfinite(source, name, col):
    """SceneError naming the first non-finite row of column ``name``, as read_csv refuses a CSV's.

    afmformats' own readers give no NaN padding (its AFM Workshop reader drops a column with any
    NaN, warning), so a NaN here is a hole in the data: no row is dropped silently.
    """
    bad = np.flatnonzero(~np.isfinite(col))
    if bad.size:
        i = int(bad[0])
        raise _error(source, f"row {i}", f"column {name!r} holds {float(col[i])!r} at row {i} (0-based, of the "
                     f"{col.size} rows afmformats read; {bad.size} non-finite in all): every value must be finite, "
                     "as in a capbem CSV (remove or fill those rows in the file)")


def read_afm(path):
    """FitData of the first curve afmformats reads from ``path`` (JPK, NT-MDT, AFM workshop, ...).

    Columns: ``force`` (N; afmformats' sign, tensile negative, as capbem's) and
    ``height (measured)`` or else ``height (piezo)`` (m, larger = further from the surface):
    approach = -(height - min(height)) + 0 puts the deepest indentation at c = 0, so the
    fitted ``offset`` is the contact point. Segments: afmformats' ``segment`` 0 = approach,
    1 = retract. The afmformats error is given in the message. A NaN or inf in either column is
    refused, naming the row and the column (:func:`_refuse_nonfinite`), as :func:`read_csv` does.
    """
    source = str(path)
    groups = _afm_curves(path, source)
    if not groups:
        raise _error(source, None, "afmformats found no force curve in this file")
    fd = groups[0]
    cols = list(fd.columns)
    zcol = next((c for c in ("height (measured)", "height (piezo)") if c in cols), None)
    if zcol is None or "force" not in cols:
        raise _error(source, None, f"afmformats gave the columns {cols}: need 'force' and a height column")
    z, f = np.asarray(fd[zcol], float), np.asarray(fd["force"], float)
    for name, col in ((zcol, z), ("force", f)):
        _refuse_nonfinite(source, name, col)
    seg = np.asarray(fd["segment"], int) if "segment" in cols else np.zeros(z.size, int)
    c = -(z - np.min(z))
    dirs = tuple("retract" if s else "approach" for s in seg)
    data = FitData("curve", c, f, dirs, source)
    order_ok = all(np.all(np.diff(data.x[np.array(dirs) == d]) * (1 if d == "approach" else -1) >= 0)
                   for d in DIRECTIONS)
    if not order_ok:  # measured heights jitter: fit them in the recorded order, sorted per segment
        idx = sorted(range(data.x.size), key=lambda i: (dirs[i] == "retract",
                                                        data.x[i] * (1 if dirs[i] == "approach" else -1)))
        data = FitData("curve", data.x[idx], data.y[idx], tuple(dirs[i] for i in idx), source)
    return data
