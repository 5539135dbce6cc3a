"""The [punch] table: the profile kinds, their keys, and the profile table files.

:func:`read_punch` returns a :class:`Punch`, the profile in the scene's units
with what the profile itself does not keep (the radius that set a power law's
A, a table's path), so that the scene's echo is built from it.
"""

import csv
from dataclasses import dataclass
from pathlib import Path

from capbem.scene.validate import paraboloid_coefficient, show
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableFitError, TableProfile, TableRowError

__all__ = ["PROFILE_KEYS", "N_MAX", "Punch", "read_punch", "read_table"]

#: The keys of each punch profile kind (besides ``profile``).
PROFILE_KEYS = {
    "power": ("n", "A", "radius"),
    "sphere": ("radius",),
    "polynomial": ("terms",),
    "table": ("file", "smoothing", "fit_rms"),
}


#: Largest power-law exponent n: beyond it f = r**(2n) is a flat punch with a sharp edge at r = L,
#: which a smooth-profile solve does not resolve (and r**(2n) leaves the floating-point range).
N_MAX = 100.0


@dataclass(frozen=True)
class Punch:
    """A [punch] as given.

    profile : the profile in the scene's units (SI: metres).
    radius : R of a power law given as radius (A = 1/(2R)), else None.
    file : the resolved path of a table profile, else None.
    """

    profile: object
    radius: float | None = None
    file: str | None = None

    def to_dict(self, units):
        """The [punch] table as the echo prints it."""
        p = self.profile
        if isinstance(p, PowerProfile):
            scale = {} if units == "paper" else {"A": p.A} if self.radius is None else {"radius": self.radius}
            return {"profile": "power", "n": p.n, **scale}
        if isinstance(p, SphereProfile):
            return {"profile": "sphere", "radius": p.radius}
        if isinstance(p, TableProfile):
            fit = {} if p.smoothing is None else {"smoothing": p.smoothing, "fit_rms": p.fit_rms}
            return {"profile": "table", "file": self.file, **fit}
        return {"profile": "polynomial", "terms": [list(t) for t in p.terms]}


def _resolve(file, source):
    path = Path(file).expanduser()
    if not path.is_absolute():
        base = Path(source).parent if source else Path.cwd()
        path = base / path
    return path.resolve()


def read_table(sec, k, file, smoothing=None):
    """Read a profile CSV (header ``r,f``; '#' lines are comments) into a Punch holding a TableProfile.

    ``smoothing`` (the RMS noise of the heights, or None for the exact interpolation) selects the fit;
    a fit that gives no usable profile is an error on ``punch.smoothing``.
    """
    path = _resolve(file, sec.source)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()  # -sig: a BOM (Excel's CSV) is no header
        rows = [
            (i, row)
            for i, row in enumerate(csv.reader(lines), start=1)
            if row and not row[0].lstrip().startswith("#") and any(c.strip() for c in row)
        ]
    except (OSError, ValueError, csv.Error) as exc:
        raise sec.error(k, f"{sec.key(k)} = {show(file)}: cannot read the profile table {path}: {exc}") from None
    if not rows or [c.strip().lower() for c in rows[0][1]] != ["r", "f"]:
        raise sec.error(k, f"{sec.key(k)} = {show(file)}: the table {path} must start with the header row 'r,f'")
    r, f = [], []
    for i, row in rows[1:]:
        try:
            if len(row) != 2:
                raise ValueError
            r.append(float(row[0]))
            f.append(float(row[1]))
        except ValueError:
            raise sec.error(
                k, f"{sec.key(k)} = {show(file)}: line {i} of {path} must hold two numbers r,f, got {show(','.join(row))}"
            ) from None
    try:
        return Punch(TableProfile(tuple(r), tuple(f), smoothing), file=str(path))
    except TableFitError as exc:
        raise sec.error("smoothing", f"{sec.key('smoothing')} = {show(smoothing)} for the table {path}: {exc}") from None
    except TableRowError as exc:  # the file's line, as the readers above name it, not the table's row
        raise sec.error(k, f"{sec.key(k)} = {show(file)}: line {rows[1 + exc.row][0]} of {path}: {exc.what} "
                           f"({exc.value}){exc.hint}") from None
    except ValueError as exc:
        raise sec.error(k, f"{sec.key(k)} = {show(file)}: {exc}") from None


def _read_table_punch(sec, units):
    """A table punch: exact interpolation, or with ``smoothing`` (the heights' RMS noise) a smoothing fit.

    ``fit_rms`` is what the echo reports (the RMS residual of the fit); on input it is accepted only
    beside ``smoothing`` and recomputed, so that an echo reads back as the same scene.
    """
    smoothing = None
    if sec.has("smoothing"):
        smoothing = sec.positive("smoothing", what="a positive RMS noise of the table's heights"
                                 + (", m" if units == "si" else " (in units of L)"))
    if sec.has("fit_rms"):
        if smoothing is None:
            raise sec.error("fit_rms", "punch.fit_rms is the reported residual of a smoothing fit: it applies only "
                                       "with punch.smoothing")
        sec.number("fit_rms", lo=0.0, lo_open=False, what="the reported RMS residual of the fit (ignored on input)")
    return read_table(sec, "file", sec.string("file"), smoothing)


def read_punch(sec, units):
    """The Punch of a [punch] section, its profile in the scene's units."""
    kind = sec.choice("profile", PROFILE_KEYS)
    allowed = ("profile",) + PROFILE_KEYS[kind]
    elsewhere = {
        k: f'it belongs to another profile; profile = "{kind}" takes {", ".join(allowed)}'
        for keys in PROFILE_KEYS.values()
        for k in keys
        if k not in allowed
    }
    if kind == "power" and units == "paper":
        hint = "in paper units A = 1 (lengths are in units of L = A**(-1/(2n-1))); give A or radius only with units = \"si\""
        elsewhere.update(A=hint, radius=hint)
        allowed = ("profile", "n")
    sec.only(allowed, elsewhere)
    if kind == "power":
        n = sec.number("n", lo=0.5, hi=N_MAX, hi_open=False,
                       what=f"a real number > 0.5 and <= {N_MAX:g} (f = A r**(2n))")
        if units == "paper":
            return Punch(PowerProfile(n, 1.0))
        which = sec.one_of(("A", "radius"), "scale of the power law")
        if which == "A":
            return Punch(PowerProfile(n, sec.positive("A", what="a positive number (m**(1-2n))")))
        radius = sec.positive("radius", what="a positive radius (m)")
        if n != 1.0:
            raise sec.error("radius", f"punch.radius (A = 1/(2R)) applies only to n = 1; for n = {n:g} give A")
        A = paraboloid_coefficient(radius)
        if A is None:  # 2R overflows, or 1/(2R) does: no power law, a ValueError below
            raise sec.error("radius", f"{sec.key('radius')} = {show(radius)} is out of floating-point range: "
                                      "A = 1/(2R) must be positive and finite")
        return Punch(PowerProfile(1.0, A), radius=radius)
    if kind == "sphere":
        return Punch(SphereProfile(sec.positive("radius", what="a positive radius")))
    if kind == "table":
        return _read_table_punch(sec, units)
    terms = sec.data.get("terms")
    if terms is None:
        raise sec.error("terms", "punch.terms is required for profile = \"polynomial\": terms = [[coefficient, power], ...]")
    if not isinstance(terms, (list, tuple)) or not terms:
        raise sec.error("terms", f"punch.terms must be a non-empty array of [coefficient, power] pairs, got {show(terms)}")
    pairs = []
    for term in terms:
        if not isinstance(term, (list, tuple)) or len(term) != 2:
            raise sec.error("terms", f"each entry of punch.terms must be a pair [coefficient, power], got {show(term)}")
        pairs.append(tuple(sec.real_value("terms", t, "a pair of finite numbers [coefficient, power]") for t in term))
    try:
        return Punch(PolynomialProfile(tuple(pairs)))
    except ValueError as exc:
        raise sec.error("terms", f"punch.terms = {show(terms)}: {exc}") from None
