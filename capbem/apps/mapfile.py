"""The CSV of a regime map: its columns, the scene and code digests on every row, whole-file writes, reading, resuming.

Split from :mod:`capbem.apps.maps`, which computes the points; this module only keeps them. A write
replaces the whole file through a temporary file and a rename (:func:`capbem.apps.output.write_text`),
so the file is always a complete CSV of whole rows; ``--resume`` keeps the rows of an earlier run of
the same scene, grid and code (:func:`code_digest`) and refuses anything else, naming the line.
"""

import csv
import functools
import hashlib
import io
import json
import os
import time

from capbem.apps.executors import Progress
from capbem.apps.output import write_text
from capbem.errors import CapbemError, SceneError
from capbem.model.profiles import TableProfile

__all__ = ["scene_digest", "code_digest", "source_digest", "NUMERIC_SOURCES", "record_columns", "columns",
           "cell_text", "write_map", "read_map", "resumed_rows", "collect_rows"]


def scene_digest(scene):
    """A digest of the normalised scene; a table punch adds its (r, f) rows, which the scene names by file only."""
    d = scene.to_dict()
    profile = scene.punch.profile
    if isinstance(profile, TableProfile):  # an edited table file must not resume the rows of the old one
        d["punch"]["rows"] = [list(map(float, profile.r)), list(map(float, profile.f))]
    text = json.dumps(d, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


#: what computes a map's numbers, relative to the capbem package: the numerical subpackages (every .py file in
#: them), the error classes a row's status names, and apps/maps.py, which picks the root and derives the records
NUMERIC_SOURCES = ("api", "bem", "calculus", "equilibrium", "model", "reference", "rough", "scene", "series",
                   "errors.py", "apps/maps.py")


def _source_files(package):
    """The .py files of :data:`NUMERIC_SOURCES` as sorted paths relative to ``package``, with / as separator."""
    found = []
    for entry in NUMERIC_SOURCES:
        if entry.endswith(".py"):
            found.append(entry)
            continue
        for folder, dirs, files in os.walk(os.path.join(package, entry)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]  # numba's .nbi/.nbc caches and .pyc live there
            rel = os.path.relpath(folder, package).replace(os.sep, "/")
            found += [f"{rel}/{f}" for f in files if f.endswith(".py")]
    return sorted(found)


@functools.lru_cache(maxsize=None)
def code_digest():
    """A digest of the source that computes a map's numbers: :func:`source_digest` of this capbem, once per process.

    The version string is never bumped, so it cannot tell two codes apart; the source can. Computed on a
    map's first row or resume, never on import.
    """
    return source_digest(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def source_digest(package):
    """A digest of the .py files of :data:`NUMERIC_SOURCES` under the folder ``package``, each by path and content.

    Contents, not mtimes or caches, so an installed and an editable copy of the same source agree.
    """
    h = hashlib.sha256()
    for rel in _source_files(package):
        try:
            with open(os.path.join(package, *rel.split("/")), "rb") as fh:
                data = fh.read().replace(b"\r\n", b"\n")  # a CRLF checkout is the same code
        except OSError as exc:
            raise CapbemError(f"cannot read capbem's source {rel} to tell which code computes the map ({exc}); "
                              "a map needs capbem installed with its .py files") from None
        h.update(f"{rel}\0{len(data)}\0".encode() + data)
    return h.hexdigest()[:12]


def record_columns(scene):
    """The CSV columns of the recorded quantities (``<name>_solved`` for one that is also an axis)."""
    axes = (scene.map.x.quantity, scene.map.y.quantity)
    return [f"{r}_solved" if r in axes else r for r in scene.map.record]


def columns(scene):
    """The CSV header of a map scene."""
    return ["ix", "iy", scene.map.x.quantity, scene.map.y.quantity] + record_columns(scene) + [
        "status", "message", "scene", "code"]


def cell_text(v):
    """A recorded value as its CSV cell: empty for None, repr of the float otherwise."""
    if v is None:
        return ""
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def _csv_text(header, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def write_map(path, header, done):
    """The whole file, rows in grid order, through a temporary file and a rename."""
    text = _csv_text(header, [done[k] for k in sorted(done, key=lambda k: (k[1], k[0]))])
    write_text(path, text, force=True)


def read_map(path):
    """(header, rows) of a map CSV; each row a dict of strings."""
    with open(path, encoding="utf-8", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        rows = [_row(header, r) for r in reader] if header else []
    return header, rows


def _row(header, cells):
    """A row as a dict; cells beyond the header under the key None (as csv.DictReader), so its length tells."""
    row = dict(zip(header, cells))
    if len(cells) > len(header):
        row[None] = cells[len(header):]
    return row


def resumed_rows(scene, path, header, points):
    """The finished rows of an earlier run of the same map, keyed by (ix, iy); ``points``: the grid's (ix, iy, x, y)."""
    where = f"{path} cannot be resumed"
    try:
        old_header, rows = read_map(path)
    except (UnicodeDecodeError, csv.Error) as exc:
        raise SceneError(f"{where}: it is not a map CSV ({exc}); pass --force without --resume to overwrite it",
                         key="map", source=scene.source) from None
    if old_header is None:
        return {}
    if old_header != header:
        why = (f"its rows carry no code digest (a capbem before the '{header[-1]}' column wrote it), so the code "
               "that computed them is unknown" if old_header == header[:-1]
               else f"its columns {old_header} differ from this map's {header}")
        raise SceneError(f"{where}: {why}; pass --force without --resume to start over", key="map",
                         source=scene.source)
    grid, digest = {(ix, iy): (x, y) for ix, iy, x, y in points}, scene_digest(scene)
    done = {}
    for n, row in enumerate(rows, start=2):
        key, why = _fault(row, header, grid, digest, done)
        if why is not None:
            raise SceneError(f"{where}: line {n} holds {why}; pass --force without --resume to start over",
                             key="map", source=scene.source)
        done[key] = [row[h] for h in header]
    return done


def _fault(row, header, grid, digest, done):
    """(key, None) for a row that resumes, (key, what is wrong with it) otherwise."""
    try:
        key = (int(row["ix"]), int(row["iy"]))
        ok = len(row) == len(header) and grid.get(key) == (float(row[header[2]]), float(row[header[3]]))
    except (KeyError, TypeError, ValueError):  # a blank or short line has no ix
        key, ok = None, False
    if not ok or key in done:
        return key, "a malformed, repeated or foreign point"
    if row["scene"] != digest:
        return key, "another scene"
    if row["code"] != code_digest():
        return key, (f"a point computed by other code (capbem code {row['code']!r}, this capbem's is "
                     f"{code_digest()!r}: the source of its numerics differs)")
    return key, None


def collect_rows(finished, path, header, done, failed, total, chunk, on_chunk):
    """Add the ``finished`` rows to ``done`` and ``failed``, writing the file every ``chunk`` rows or 30 s."""
    progress = Progress(total, len(done))
    pending, last = 0, time.monotonic()
    at_status = header.index("status")
    write_map(path, header, done)
    try:
        for ix, iy, row in finished:
            if row[-1] != code_digest():  # a Dask worker with another capbem: its rows must not join ours
                raise CapbemError(f"point ({ix}, {iy}) was computed by capbem code {row[-1]!r} on a worker, but "
                                  f"this capbem's is {code_digest()!r}; install the same capbem on every worker")
            done[(ix, iy)] = row
            status = row[at_status]
            if status != "ok":
                failed[status] += 1
            progress.point(status == "ok")
            pending += 1
            if pending >= chunk or time.monotonic() - last > 30.0:
                write_map(path, header, done)
                pending, last = 0, time.monotonic()
                if on_chunk is not None:
                    on_chunk(len(done), total)
    finally:
        progress.close()
        if pending:
            write_map(path, header, done)
        finished.close()
    if on_chunk is not None and pending:
        on_chunk(len(done), total)
