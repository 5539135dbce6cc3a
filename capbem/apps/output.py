"""Output files: the one refusal of an existing file and the one atomic write.

Each file is written to a temporary file beside it and renamed, so it is
complete or absent. An existing file is refused (:class:`OutputExists`, exit
code 1) unless the caller passes ``force``, and so is an output whose folder does not exist
(:class:`MissingFolder`, exit code 1, ``force`` or not) or that is a folder (:class:`OutputIsFolder`);
a missing optional extra (the
guard of :mod:`capbem.apps.plots`, Dask) is a :class:`MissingDependency`
(exit code 1).
"""

import os
import tempfile

from capbem.errors import CapbemError, SceneError

__all__ = ["OutputExists", "MissingFolder", "OutputIsFolder", "MissingDependency", "NO_MATPLOTLIB", "refuse_existing",
           "replace_atomically", "write_text", "save_figure"]

#: the one message for a plot requested without matplotlib
NO_MATPLOTLIB = "matplotlib is not installed; no plot written (pip install 'capbem[plot]')"


class OutputExists(CapbemError, FileExistsError):
    """An output file exists and the caller did not pass ``--force``."""

    exit_code = 1


class MissingFolder(CapbemError, FileNotFoundError):
    """The folder an output would go into does not exist (or is no folder): refused before any work."""

    exit_code = 1


class OutputIsFolder(CapbemError, IsADirectoryError):
    """An output path names a folder: no file can be written there, ``force`` or not; refused before any work."""

    exit_code = 1


class MissingDependency(CapbemError, ImportError):
    """An optional extra needed by the request is not installed."""

    exit_code = 1


def refuse_existing(*paths, force=False, hint="pass --force to overwrite it"):
    """Raise OutputExists for the first of ``paths`` (None entries skipped) that exists, unless ``force``.

    Two of ``paths`` that name one file are a SceneError (exit 2), ``force`` or not: the second
    output would replace the first. A path whose folder does not exist, or is no folder, is a
    MissingFolder (exit 1), ``force`` or not: nothing creates it, so the write would fail after the work;
    a path that is itself a folder is an OutputIsFolder (exit 1), for the same reason.
    """
    given = [p for p in paths if p]
    for p in given:
        folder = os.path.dirname(os.fspath(p)) or os.curdir
        if not os.path.isdir(folder):
            why = "is not a folder" if os.path.exists(folder) else "does not exist"
            raise MissingFolder(f"cannot write output {p}: its folder {folder} {why}; create the folder first, "
                                "or give a path in an existing folder")
        if os.path.isdir(p):
            raise OutputIsFolder(f"cannot write output {p}: it is a folder; give the path of a file")
    real = [os.path.realpath(p) for p in given]
    for i, r in enumerate(real):
        if r in real[:i]:
            raise SceneError(f"{given[real.index(r)]} and {given[i]} are the same file: give each output its own path")
    if force:
        return
    for path in paths:
        if path and os.path.exists(path):
            raise OutputExists(f"{path} exists; {hint}")


def replace_atomically(path, writer, suffix=".tmp"):
    """Call ``writer(tmp_path)``, then rename the temporary file onto ``path``.

    The temporary file gets the permissions a plain ``open`` would give
    (mkstemp creates 0600) and is removed if anything fails.
    """
    path = os.path.abspath(path)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".capbem-", suffix=suffix)
    os.close(fd)
    try:
        writer(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text, force=False):
    """Write text atomically (flushed to disk); refuse an existing file unless ``force``."""
    refuse_existing(path, force=force)

    def writer(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    replace_atomically(path, writer)


def save_figure(fig, path, force=False, dpi=120):
    """Save a matplotlib figure atomically as PNG and close it; refuse an existing file unless ``force``.

    The figure is closed whether the save succeeds, refuses or fails, so that no
    caller leaves open figures behind.
    """
    try:
        refuse_existing(path, force=force)
        replace_atomically(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"), suffix=".png")
    finally:
        import matplotlib.pyplot as plt  # a figure exists, so matplotlib does

        plt.close(fig)
