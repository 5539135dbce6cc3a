"""Output files: each is written to a temporary file beside it and renamed, so it is complete or absent."""

import os
import tempfile

__all__ = ["replace_atomically", "write_text", "save_figure"]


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


def _refuse(path, force):
    if os.path.exists(path) and not force:
        raise FileExistsError(f"{path} exists; pass --force to overwrite it")


def write_text(path, text, force=False):
    """Write text atomically (flushed to disk); refuse an existing file unless ``force``."""
    _refuse(path, force)

    def writer(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    replace_atomically(path, writer)


def save_figure(fig, path, force=False, dpi=120):
    """Save a matplotlib figure atomically as PNG; refuse an existing file unless ``force``."""
    _refuse(path, force)
    replace_atomically(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"), suffix=".png")
