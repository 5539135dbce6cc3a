"""Typed, key-tracking readers for scene tables.

Every check raises :class:`capbem.errors.SceneError` with the dotted key, the
offending value and what would be valid, so that the scene module itself only
states the rules.
"""

from collections.abc import Mapping
import csv
import json
import math
import numbers
from pathlib import Path

from capbem.errors import SceneError
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile

__all__ = ["MISSING", "PROFILE_KEYS", "Section", "read_punch", "read_table", "show", "type_name"]

#: The keys of each punch profile kind (besides ``profile``).
PROFILE_KEYS = {
    "power": ("n", "A", "radius"),
    "sphere": ("radius",),
    "polynomial": ("terms",),
    "table": ("file",),
}


class _Missing:
    def __repr__(self):
        return "MISSING"


#: Sentinel for "no default: the key is required".
MISSING = _Missing()

_TYPE_NAMES = {bool: "a boolean", str: "a string", int: "an integer", float: "a float"}


def type_name(value):
    """TOML-flavoured name of a value's type, for messages."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, (list, tuple)):
        return "an array"
    for t, name in _TYPE_NAMES.items():
        if isinstance(value, t):
            return name
    return f"a {type(value).__name__}"


def show(value):
    """A short TOML-like rendering of a value, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        text = json.dumps(value)
    else:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _is_real(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and type(value).__name__ != "bool_"


class Section:
    """Reader over one table of the scene.

    Parameters
    ----------
    data : object
        The table as parsed; anything but a mapping is a scene error.
    name : str
        Dotted name of the table ("liquid", "map.x").
    source : str or None
        Scene file, for messages.

    Attributes
    ----------
    out : dict
        The normalised values read so far (defaults filled in), for the echo.
    """

    def __init__(self, data, name, source):
        self.name = name
        self.source = source
        if not isinstance(data, Mapping):
            raise SceneError(
                f"[{name}] must be a table of keys, got {type_name(data)} {show(data)}",
                key=name,
                source=source,
            )
        self.data = dict(data)
        self.out = {}

    def key(self, k):
        return f"{self.name}.{k}" if self.name else str(k)

    @property
    def label(self):
        return f"[{self.name}]" if self.name else "the scene's top level"

    def error(self, k, message):
        return SceneError(message, key=self.key(k), source=self.source)

    def has(self, k):
        return k in self.data

    def only(self, allowed, elsewhere=None):
        """Reject keys outside ``allowed``; ``elsewhere`` maps misplaced keys to a hint."""
        elsewhere = elsewhere or {}
        for k in self.data:
            if k in allowed:
                continue
            if k in elsewhere:
                raise self.error(k, f"{self.key(k)} is not allowed here: {elsewhere[k]}")
            valid = ", ".join(allowed) if allowed else "none"
            raise self.error(k, f"unknown key {show(k)} in {self.label}; valid keys are: {valid}")

    def one_of(self, names, what, required=True):
        """The single key of ``names`` present; an error if several (or, if required, none) are."""
        present = [k for k in names if k in self.data]
        if len(present) > 1:
            raise self.error(
                present[1],
                f"{self.key(present[0])} and {self.key(present[1])} conflict: give exactly one {what} "
                f"(one of {', '.join(names)})",
            )
        if not present:
            if required:
                raise SceneError(
                    f"{self.label} needs exactly one {what}: one of {', '.join(names)}",
                    key=self.key(names[0]) if len(names) == 1 or not self.name else self.name,
                    source=self.source,
                )
            return None
        return present[0]

    def _get(self, k, default):
        if k not in self.data:
            if default is MISSING:
                raise self.error(k, f"{self.key(k)} is required in {self.label}")
            return default, True
        return self.data[k], False

    def real_value(self, k, value, what="a number"):
        """Check one value as a finite real number and return it as a float."""
        if not _is_real(value):
            raise self.error(k, f"{self.key(k)} must be {what}, got {type_name(value)} {show(value)}")
        try:
            x = float(value)
        except (OverflowError, ValueError, TypeError):
            raise self.error(k, f"{self.key(k)} = {show(value)} is out of floating-point range") from None
        if not math.isfinite(x):
            raise self.error(k, f"{self.key(k)} = {show(value)} must be finite ({what})")
        return x

    def number(self, k, default=MISSING, *, lo=None, hi=None, lo_open=True, hi_open=True, what=None):
        """A finite real in the interval given by ``lo``/``hi`` (open unless told otherwise)."""
        value, defaulted = self._get(k, default)
        if defaulted:
            if value is not None:
                self.out[k] = value
            return value
        lo_txt = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
        hi_txt = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
        if what is None:
            if lo is not None and hi is not None:
                what = f"a number in {lo_txt}, {hi_txt}"
            elif lo is not None:
                what = f"a number {'>' if lo_open else '>='} {lo:g}"
            elif hi is not None:
                what = f"a number {'<' if hi_open else '<='} {hi:g}"
            else:
                what = "a finite number"
        x = self.real_value(k, value, what)
        bad = (
            lo is not None and (x <= lo if lo_open else x < lo)
        ) or (
            hi is not None and (x >= hi if hi_open else x > hi)
        )
        if bad:
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be {what}")
        self.out[k] = x
        return x

    def positive(self, k, default=MISSING, what=None):
        """A finite real > 0."""
        return self.number(k, default, lo=0.0, what=what or "a positive number")

    def integer(self, k, default=MISSING, *, lo=None, hi=None):
        """An integer (booleans and floats are not) in [lo, hi]."""
        value, defaulted = self._get(k, default)
        if defaulted:
            if value is not None:
                self.out[k] = value
            return value
        bounds = f" >= {lo}" if hi is None else f" in {lo}..{hi}"
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise self.error(k, f"{self.key(k)} must be an integer{bounds}, got {type_name(value)} {show(value)}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be an integer{bounds}")
        self.out[k] = int(value)
        return int(value)

    def boolean(self, k, default=MISSING):
        """true or false (not 0/1, not strings)."""
        value, defaulted = self._get(k, default)
        if not defaulted and not isinstance(value, bool):
            raise self.error(k, f"{self.key(k)} must be true or false, got {type_name(value)} {show(value)}")
        self.out[k] = value
        return value

    def string(self, k, default=MISSING):
        """A string."""
        value, defaulted = self._get(k, default)
        if not defaulted and not isinstance(value, str):
            raise self.error(k, f"{self.key(k)} must be a string, got {type_name(value)} {show(value)}")
        self.out[k] = value
        return value

    def choice(self, k, choices, default=MISSING):
        """One string among ``choices``."""
        value, defaulted = self._get(k, default)
        if not defaulted and (not isinstance(value, str) or value not in choices):
            valid = ", ".join(show(c) for c in choices)
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be one of {valid}")
        self.out[k] = value
        return value

    def pair(self, k, default=MISSING):
        """Two finite reals [lo, hi] with lo <= hi."""
        value, defaulted = self._get(k, default)
        if defaulted:
            return value
        if not isinstance(value, (list, tuple)) or len(value) != 2:
            raise self.error(k, f"{self.key(k)} must be an array [lo, hi] of two numbers, got {show(value)}")
        lo = self.real_value(k, value[0], "an array [lo, hi] of two finite numbers")
        hi = self.real_value(k, value[1], "an array [lo, hi] of two finite numbers")
        if lo > hi:
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it needs lo <= hi")
        self.out[k] = [lo, hi]
        return lo, hi


def _resolve(file, source):
    path = Path(file).expanduser()
    if not path.is_absolute():
        base = Path(source).parent if source else Path.cwd()
        path = base / path
    return path.resolve()


def read_table(sec, k, file):
    """Read a profile CSV (header ``r,f``; '#' lines are comments) into a TableProfile."""
    path = _resolve(file, sec.source)
    sec.out[k] = str(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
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
        return TableProfile(tuple(r), tuple(f))
    except ValueError as exc:
        raise sec.error(k, f"{sec.key(k)} = {show(file)}: {exc}") from None


def read_punch(sec, units):
    """The punch profile of a [punch] section, in the scene's units."""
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
        n = sec.number("n", lo=0.5, what="a real number > 0.5 (f = A r**(2n))")
        if units == "paper":
            return PowerProfile(n, 1.0)
        which = sec.one_of(("A", "radius"), "scale of the power law")
        if which == "A":
            return PowerProfile(n, sec.positive("A", what="a positive number (m**(1-2n))"))
        radius = sec.positive("radius", what="a positive radius (m)")
        if n != 1.0:
            raise sec.error("radius", f"punch.radius (A = 1/(2R)) applies only to n = 1; for n = {n:g} give A")
        return PowerProfile(1.0, 1.0 / (2.0 * radius))
    if kind == "sphere":
        return SphereProfile(sec.positive("radius", what="a positive radius"))
    if kind == "table":
        return read_table(sec, "file", sec.string("file"))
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
    sec.out["terms"] = [list(p) for p in pairs]
    try:
        return PolynomialProfile(tuple(pairs))
    except ValueError as exc:
        raise sec.error("terms", f"punch.terms = {show(terms)}: {exc}") from None
