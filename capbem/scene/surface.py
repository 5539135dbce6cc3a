"""The [surface] table: a rough surface of many summits (Greenwood-Williamson), SI only.

```toml
[surface]
nominal_area = 1e-8        # m^2
asperity_radius = 1e-6     # m
asperity_density = 1e12    # 1/m^2
heights = "gaussian"       # or "exponential" (phi = exp(-z/s)/s, s = height_std)
height_std = 5e-9          # m
# or: summits = "summits.csv"     columns height,radius (m), one row per summit, heights from the plane
#                                 the separation is measured from; nominal_area still gives the density
# or: topography = "scan.nc"      a measured surface read by SurfaceTopography (capbem[topography]);
#                                 summits found by capbem.rough.summits (lowpass, m; radius_bins)
laws = ["exact", "simplified", "rigid", "dry"]
[load]
separation = 2e-9          # m: one separation (the total force there)
# or [sweep] separation = [lo, hi], points = 100
```

The summit of a rough scene is its punch (power n = 1 of radius R, [punch] is
not given); the liquid must be at a Kelvin pressure (relative_humidity or
laplace_pressure). Summits files are read here, rows validated and bad rows
named by their line number.
"""

import csv
from dataclasses import dataclass
import math
from pathlib import Path

from capbem.errors import SceneError
from capbem.scene.validate import Section, paraboloid_coefficient, show

__all__ = ["Surface", "read_surface", "read_summits", "SURFACE_LAWS"]

SURFACE_LAWS = ("exact", "simplified", "rigid", "dry")
_KEYS = ("nominal_area", "asperity_radius", "asperity_density", "heights", "height_std", "summits", "topography",
         "laws", "lowpass", "radius_bins")
_MAX_POINTS = 100_000
#: The radius of the punch a topography scene stands for before its summits are found (m): a placeholder
#: for Scene.problem(), never used in the sum (each summit carries its own fitted radius).
TOPOGRAPHY_RADIUS = 1e-6


@dataclass(frozen=True)
class Surface:
    """A validated [surface] with its separations (SI).

    kind : "gaussian", "exponential", "summits" or "topography" (file, lowpass, radius_bins).
    summits : ((height, radius), ...) for a summits file (None otherwise); file : its path (or the
    topography's), resolved.
    separations : (lo, hi, points) of a sweep, or (d, d, 1) for one separation.
    humidity_axis : the MapAxis of a humidity sweep (``humidity`` its values), else None.
    """

    kind: str
    nominal_area: float
    laws: tuple
    separations: tuple
    asperity_radius: float | None = None
    asperity_density: float | None = None
    height_std: float | None = None
    summits: tuple | None = None
    file: str | None = None
    lowpass: float | None = None
    radius_bins: int | None = None
    humidity_axis: object = None

    @property
    def humidity(self):
        """The humidities of a humidity sweep (its axis's values), else None."""
        return None if self.humidity_axis is None else self.humidity_axis.values()

    @property
    def humidity_sweep(self):
        """True for a [sweep] quantity = "relative_humidity": one pull-off per humidity in ``humidity``."""
        return self.humidity is not None

    @property
    def sweep(self):
        return self.separations[2] > 1

    @property
    def radius(self):
        """The radius the scene's punch stands for (the asperity radius, or the first summit's; for a
        topography, whose summits are found only when it runs, :data:`TOPOGRAPHY_RADIUS`)."""
        if self.kind == "topography":
            return TOPOGRAPHY_RADIUS
        return self.asperity_radius if self.asperity_radius is not None else self.summits[0][1]

    def to_dict(self):
        """The [surface] table as read (the keys of the file, a summits path resolved)."""
        source = {"topography": "topography", "summits": "summits"}.get(self.kind, "heights")
        out = {"nominal_area": self.nominal_area, source: self.kind if source == "heights" else self.file,
               "laws": list(self.laws)}
        for k in ("asperity_radius", "asperity_density", "height_std", "lowpass", "radius_bins"):
            if getattr(self, k) is not None:
                out[k] = getattr(self, k)
        return out

    def separations_dict(self):
        """("load" or "sweep", its table): where the separations (and a humidity sweep) were given."""
        lo, hi, points = self.separations
        if self.humidity is not None:
            axis = self.humidity_axis.to_dict()
            axis["points"] = axis.pop("count")
            return "sweep", {**axis, "separation": [lo, hi], "separation_points": points}
        if points == 1:
            return "load", {"separation": lo}
        return "sweep", {"separation": [lo, hi], "points": points}

    def punch_section(self, source):
        """The [punch] a rough scene implies: the summit, a sphere-like paraboloid of radius R."""
        return Section({"profile": "power", "n": 1, "radius": self.radius}, "surface", source)


def _resolve(file, source):
    path = Path(file).expanduser()
    if not path.is_absolute():
        path = (Path(source).parent if source else Path.cwd()) / path
    return path


def read_summits(sec, key, file):
    """((height, radius), ...) from a CSV with header height,radius [m]; '#' lines are comments."""
    path = _resolve(file, sec.source)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()  # -sig: a BOM (as Excel writes) is no header
    except (OSError, UnicodeDecodeError) as exc:
        raise sec.error(key, f"cannot read the summits file {str(path)!r}: {exc}") from None
    rows = [(i, r) for i, r in enumerate(csv.reader(lines), start=1)
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if not rows or [c.strip() for c in rows[0][1]] != ["height", "radius"]:
        raise sec.error(key, f"{path}: the first row must be the header height,radius (m)")
    out, bad = [], []
    for line, row in rows[1:]:
        try:
            z, r = (float(c) for c in row)
            if not (math.isfinite(z) and paraboloid_coefficient(r) is not None):
                raise ValueError
        except ValueError:
            bad.append(f"line {line}: {','.join(row)!r}")
            continue
        out.append((z, r))
    if bad:
        raise sec.error(key, f"{path}: {len(bad)} bad row(s) (need a finite height and a positive radius, m): "
                             + "; ".join(bad[:10]) + (" ..." if len(bad) > 10 else ""))
    if not out:
        raise sec.error(key, f"{path}: no summits")
    return tuple(out)


def _topography_surface(sec, area, laws, seps, humidity):
    """A measured topography: the file and the summit finder's settings; the summits are found when the
    scene runs (capbem.api.rough, with capbem.rough.summits), since the scene layer reads no topography."""
    file = str(_resolve(sec.string("topography"), sec.source))  # resolved, so that the echo reads back anywhere
    lowpass = sec.number("lowpass", lo=0.0, lo_open=False, what="a low-pass standard deviation >= 0, m") \
        if sec.has("lowpass") else None
    bins = sec.integer("radius_bins", 8, lo=1, hi=16)
    return Surface("topography", area, laws, seps, file=file, lowpass=lowpass, radius_bins=bins,
                   humidity_axis=humidity)


def _separations(load, sweep):
    if (load is None) == (sweep is None):
        raise SceneError("a [surface] scene needs [load] separation = d or [sweep] separation = [lo, hi]",
                         key="load", source=(load or sweep).source if (load or sweep) else None)
    if load is not None:
        load.only(("separation",))
        d = load.number("separation", what="a finite separation, m")
        return (d, d, 1), None
    if sweep.has("quantity"):
        return _humidity_sweep(sweep)
    sweep.only(("separation", "points"))
    lo, hi = sweep.pair("separation")
    if not lo < hi:
        raise sweep.error("separation", f"sweep.separation = [{lo!r}, {hi!r}] needs lo < hi")
    return (lo, hi, sweep.integer("points", 100, lo=2, hi=_MAX_POINTS)), None


def _humidity_sweep(sweep):
    """((lo, hi, points) of the separations searched at each humidity, the humidity MapAxis) of a rough
    [sweep] quantity = "relative_humidity", range, points, spacing, separation, separation_points."""
    from capbem.scene.axes import read_quantity_axis

    sweep.only(("quantity", "range", "points", "spacing", "separation", "separation_points"))
    if sweep.data.get("quantity") != "relative_humidity":
        raise sweep.error("quantity", "a [surface] scene sweeps only quantity = \"relative_humidity\" (the pull-off "
                                      "of the whole surface against humidity) or the separation")
    axis = read_quantity_axis(sweep, "si", "points", min_count=1)
    if not sweep.has("separation"):
        raise sweep.error("separation", "a humidity sweep of a [surface] needs sweep.separation = [lo, hi] (m), the "
                                        "range over which each humidity's most tensile force is sought")
    lo, hi = sweep.pair("separation")
    if not lo < hi:
        raise sweep.error("separation", f"sweep.separation = [{lo!r}, {hi!r}] needs lo < hi")
    return (lo, hi, sweep.integer("separation_points", 100, lo=2, hi=_MAX_POINTS)), axis


def _laws(sec):
    laws = sec.data.get("laws", list(SURFACE_LAWS))
    if not isinstance(laws, list) or not laws or any(x not in SURFACE_LAWS for x in laws):
        raise sec.error("laws", f"surface.laws = {show(laws)} must be a non-empty list of {', '.join(SURFACE_LAWS)}")
    if len(set(laws)) < len(laws):  # as map.record: a law named twice is a slip, not a request
        raise sec.error("laws", f"surface.laws = {show(laws)} names a law twice")
    return tuple(x for x in SURFACE_LAWS if x in laws)


def read_surface(sec, load, sweep, units):
    """The Surface of a [surface] table, with the [load] or [sweep] separations."""
    if units != "si":
        raise sec.error("", "[surface] is SI only (units = \"si\")")
    sec.only(_KEYS)
    seps, humidity = _separations(load, sweep)
    area = sec.positive("nominal_area", what="a positive nominal area, m^2")
    source = sec.one_of(("heights", "summits", "topography"), "summit source")
    laws = _laws(sec)
    if source == "heights":
        kind = sec.choice("heights", ("gaussian", "exponential"))
        radius = sec.positive("asperity_radius", what="a positive summit radius, m")
        if paraboloid_coefficient(radius) is None:
            raise sec.error("asperity_radius", f"surface.asperity_radius = {radius!r} is out of floating-point "
                                               "range: the summit's A = 1/(2R) must be positive and finite")
        return Surface(kind, area, laws, seps, asperity_radius=radius,
                       asperity_density=sec.positive("asperity_density", what="a positive summit density, 1/m^2"),
                       height_std=sec.positive("height_std", what="a positive height standard deviation, m"),
                       humidity_axis=humidity)
    for k in ("asperity_radius", "asperity_density", "height_std"):
        if sec.has(k):
            raise sec.error(k, f"surface.{k} applies to statistical heights only; surface.{source} gives the summits")
    if source == "topography":
        return _topography_surface(sec, area, laws, seps, humidity)
    for k in ("lowpass", "radius_bins"):
        if sec.has(k):
            raise sec.error(k, f"surface.{k} applies to surface.topography only")
    file = sec.string(source)
    return Surface("summits", area, laws, seps, summits=read_summits(sec, "summits", file),
                   file=str(_resolve(file, sec.source).resolve()), humidity_axis=humidity)
