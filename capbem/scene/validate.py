"""Typed, key-tracking readers for scene tables.

Every check raises :class:`capbem.errors.SceneError` with the dotted key, the
offending value and what would be valid, so that the scene module itself only
states the rules.
"""

from collections.abc import Mapping
import json
import math
import numbers

from capbem.errors import SceneError

__all__ = ["MISSING", "Table", "Section", "show", "type_name", "paraboloid_coefficient"]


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


class Table:
    """One table of the scene: its keys, where they are, and the errors that name them.

    Parameters
    ----------
    data : object
        The table as parsed; anything but a mapping is a scene error.
    name : str
        Dotted name of the table ("liquid", "map.x").
    source : str or None
        Scene file, for messages.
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


def _interval(lo, hi, lo_open, hi_open):
    """What a number in the interval (lo, hi) is, in words ("a number in (0, 1)")."""
    lo_txt = "" if lo is None else ("(" if lo_open else "[") + f"{lo:g}"
    hi_txt = "" if hi is None else f"{hi:g}" + (")" if hi_open else "]")
    if lo is not None and hi is not None:
        return f"a number in {lo_txt}, {hi_txt}"
    if lo is not None:
        return f"a number {'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        return f"a number {'<' if hi_open else '<='} {hi:g}"
    return "a finite number"


class Section(Table):
    """Typed readers over one table: each checks one key and returns its value (or the default)."""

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
            return value
        what = what or _interval(lo, hi, lo_open, hi_open)
        x = self.real_value(k, value, what)
        below = lo is not None and (x <= lo if lo_open else x < lo)
        above = hi is not None and (x >= hi if hi_open else x > hi)
        if below or above:
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be {what}")
        return x

    def positive(self, k, default=MISSING, what=None):
        """A finite real > 0."""
        return self.number(k, default, lo=0.0, what=what or "a positive number")

    def integer(self, k, default=MISSING, *, lo=None, hi=None):
        """An integer (booleans and floats are not) in [lo, hi]."""
        value, defaulted = self._get(k, default)
        if defaulted:
            return value
        bounds = f" >= {lo}" if hi is None else f" in {lo}..{hi}"
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            raise self.error(k, f"{self.key(k)} must be an integer{bounds}, got {type_name(value)} {show(value)}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be an integer{bounds}")
        return int(value)

    def _typed(self, k, default, kind, what):
        value, defaulted = self._get(k, default)
        if not defaulted and not isinstance(value, kind):
            raise self.error(k, f"{self.key(k)} must be {what}, got {type_name(value)} {show(value)}")
        return value

    def boolean(self, k, default=MISSING):
        """true or false (not 0/1, not strings)."""
        return self._typed(k, default, bool, "true or false")

    def string(self, k, default=MISSING):
        """A string."""
        return self._typed(k, default, str, "a string")

    def choice(self, k, choices, default=MISSING):
        """One string among ``choices``."""
        value, defaulted = self._get(k, default)
        if not defaulted and (not isinstance(value, str) or value not in choices):
            valid = ", ".join(show(c) for c in choices)
            raise self.error(k, f"{self.key(k)} = {show(value)} is invalid: it must be one of {valid}")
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
        if not math.isfinite(hi - lo):  # the grid's step would overflow: NaN and inf points
            raise self.error(k, f"{self.key(k)} = {show(value)} is out of floating-point range: its width "
                                "hi - lo overflows")
        return lo, hi


def paraboloid_coefficient(radius):
    """A = 1/(2R) of the paraboloid A r**2 of tip radius R; None where R is not positive and finite or A
    leaves the floating-point range (2R overflows, or 1/(2R) does), which no power law can take."""
    if not (math.isfinite(radius) and radius > 0):
        return None
    A = 1.0 / (2.0 * radius)
    return A if 0.0 < A < math.inf else None
