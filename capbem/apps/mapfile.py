"""The CSV of a regime map: its columns, the scene digest on every row, whole-file writes, reading, resuming.

Split from :mod:`capbem.apps.maps`, which computes the points; this module only keeps them. A write
replaces the whole file through a temporary file and a rename (:func:`capbem.apps.output.write_text`),
so the file is always a complete CSV of whole rows; ``--resume`` keeps the rows of an earlier run of
the same scene and grid and refuses anything else, naming the line.
"""

import csv
import hashlib
import io
import json
import time

from capbem.apps.executors import Progress
from capbem.apps.output import write_text
from capbem.errors import SceneError
from capbem.model.profiles import TableProfile

__all__ = ["scene_digest", "record_columns", "columns", "cell_text", "write_map", "read_map", "resumed_rows",
           "collect_rows"]


def scene_digest(scene):
    """A digest of the normalised scene; a table punch adds its (r, f) rows, which the scene names by file only."""
    d = scene.to_dict()
    profile = scene.punch.profile
    if isinstance(profile, TableProfile):  # an edited table file must not resume the rows of the old one
        d["punch"]["rows"] = [list(map(float, profile.r)), list(map(float, profile.f))]
    text = json.dumps(d, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def record_columns(scene):
    """The CSV columns of the recorded quantities (``<name>_solved`` for one that is also an axis)."""
    axes = (scene.map.x.quantity, scene.map.y.quantity)
    return [f"{r}_solved" if r in axes else r for r in scene.map.record]


def columns(scene):
    """The CSV header of a map scene."""
    return ["ix", "iy", scene.map.x.quantity, scene.map.y.quantity] + record_columns(scene) + [
        "status", "message", "scene"]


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
        raise SceneError(f"{where}: its columns {old_header} differ from this map's {header}; "
                         "pass --force without --resume to start over", key="map", source=scene.source)
    grid = {(ix, iy): (x, y) for ix, iy, x, y in points}
    digest, xq, yq = scene_digest(scene), header[2], header[3]
    done = {}
    for n, row in enumerate(rows, start=2):
        try:
            key = (int(row["ix"]), int(row["iy"]))
            ok = len(row) == len(header) and grid.get(key) == (float(row[xq]), float(row[yq]))
        except (KeyError, TypeError, ValueError):  # a blank or short line has no ix
            ok = False
        if not ok or row["scene"] != digest or key in done:
            why = "another scene" if ok and row["scene"] != digest else "a malformed, repeated or foreign point"
            raise SceneError(f"{where}: line {n} holds {why}; pass --force without --resume to start over",
                             key="map", source=scene.source)
        done[key] = [row[h] for h in header]
    return done


def collect_rows(finished, path, header, done, failed, total, chunk, on_chunk):
    """Add the ``finished`` rows to ``done`` and ``failed``, writing the file every ``chunk`` rows or 30 s."""
    progress = Progress(total, len(done))
    pending, last = 0, time.monotonic()
    write_map(path, header, done)
    try:
        for ix, iy, row in finished:
            done[(ix, iy)] = row
            status = row[-3]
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
