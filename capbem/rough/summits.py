"""Summits of a measured topography: heights and curvature radii for the Greenwood-Williamson sum.

A height map z[i, j] (m) on a uniform grid of spacings (dx, dy) (m) is

1. low-passed with a Gaussian of standard deviation ``lowpass`` (m, along both axes;
   default one grid spacing, the larger of dx and dy; 0 turns it off),
   ``scipy.ndimage.gaussian_filter`` with ``mode="nearest"``;
2. referred to its mean plane (the mean height of the filtered map is subtracted);
   the separation of the scene is measured from that plane;
3. searched for summits: interior points higher than all 8 neighbours (strictly);
   the edge rows and columns are not searched (their neighbourhood is incomplete);
4. fitted, on each summit's 3x3 neighbourhood, by least squares with
   z = c0 + c1 x + c2 y + c3 x**2 + c4 x y + c5 y**2; the summit's radius is the
   inverse mean curvature, R = -1 / (c3 + c5) (the mean of the principal curvatures is
   c3 + c5), and its height the filtered height at the grid point. A maximum whose fit
   is not concave on average (c3 + c5 >= 0) is dropped.

:func:`bin_radii` then groups the radii into at most ``bins`` log-spaced classes
(each class's radius the geometric mean of its members), since every distinct radius
needs its own table of the asperity law.
"""

import math

import numpy as np
from scipy import ndimage

__all__ = ["find_summits", "bin_radii", "read_topography", "synthetic_topography", "example_bumps",
           "write_example_topography"]


def _quadratic_design():
    """The 9x6 least-squares design of the quadratic over the 3x3 neighbourhood in grid steps, row-major
    (i along x outer); fitting in grid steps keeps the columns of one scale (metres would make x**2 ~ 1e-15)."""
    i, j = np.meshgrid([-1.0, 0.0, 1.0], [-1.0, 0.0, 1.0], indexing="ij")
    x, y = i.ravel(), j.ravel()
    return np.column_stack((np.ones(9), x, y, x * x, x * y, y * y))


def find_summits(heights, dx, dy, lowpass=None):
    """(z, R) arrays [m] of the summits of ``heights`` (2-D, axis 0 along x) on the grid (dx, dy) [m]."""
    h = np.asarray(heights, dtype=float)
    if h.ndim != 2 or min(h.shape) < 3:
        raise ValueError(f"a topography needs a 2-D height map of at least 3x3 points, got shape {h.shape}")
    if not np.all(np.isfinite(h)):
        raise ValueError("the topography has undefined (NaN or infinite) heights: fill them first")
    lowpass = max(dx, dy) if lowpass is None else float(lowpass)
    if lowpass > 0:
        h = ndimage.gaussian_filter(h, sigma=(lowpass / dx, lowpass / dy), mode="nearest")
    h = h - h.mean()
    footprint = np.ones((3, 3), dtype=bool)
    footprint[1, 1] = False
    neighbours = ndimage.maximum_filter(h, footprint=footprint, mode="nearest")
    peak = h > neighbours
    peak[0, :] = peak[-1, :] = peak[:, 0] = peak[:, -1] = False
    ii, jj = np.nonzero(peak)
    if ii.size == 0:
        return np.zeros(0), np.zeros(0)
    offsets = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)]
    patches = np.stack([h[ii + a, jj + b] for a, b in offsets], axis=1)
    coef, *_ = np.linalg.lstsq(_quadratic_design(), patches.T, rcond=None)
    mean_curv = coef[3] / (dx * dx) + coef[5] / (dy * dy)
    keep = mean_curv < 0
    return h[ii, jj][keep], -1.0 / mean_curv[keep]


def bin_radii(radii, bins):
    """The radii replaced by the geometric mean of their class among ``bins`` log-spaced classes."""
    r = np.asarray(radii, dtype=float)
    if r.size == 0 or bins < 1:
        return r
    lo, hi = math.log(float(r.min())), math.log(float(r.max()))
    if hi - lo < 1e-12:
        return np.full_like(r, math.exp(lo))
    edges = np.linspace(lo, hi, bins + 1)
    k = np.clip(np.searchsorted(edges, np.log(r), side="right") - 1, 0, bins - 1)
    out = np.empty_like(r)
    for b in np.unique(k):
        out[k == b] = math.exp(float(np.mean(np.log(r[k == b]))))
    return out


def read_topography(path):
    """(heights [m], dx, dy) of a measured topography through SurfaceTopography (``capbem[topography]``).

    Undefined (masked) points are NaN. Raises ImportError without the extra; the reader's own exception for a
    file it cannot read.
    """
    from SurfaceTopography import open_topography

    with open_topography(str(path)) as reader:
        channel = reader.default_channel
        missing = [what for what, value in (("physical size", channel.physical_sizes), ("length unit", channel.unit))
                   if value is None]
        if missing:  # SurfaceTopography would ask for them, but a scene has no key to give them
            raise ValueError(f"{path}: the file gives no {' and no '.join(missing)}, and capbem takes both from the "
                             "file; convert it to one that carries them, e.g. SurfaceTopography.Topography(heights, "
                             "(sx, sy), unit=\"m\").to_netcdf(\"scan.nc\")")
        topo = reader.topography()
    if topo.dim != 2:
        raise ValueError(f"{path}: a line scan ({topo.dim}-D); the summit finder needs a 2-D map")
    scale = _to_metres(topo.unit)
    nx, ny = topo.nb_grid_pts
    sx, sy = topo.physical_sizes
    # undefined (masked) points become NaN, which find_summits refuses; np.asarray would keep the fill value
    heights = np.ma.filled(np.ma.asarray(topo.heights(), dtype=float), np.nan)
    return heights * scale, sx * scale / nx, sy * scale / ny


def _to_metres(unit):
    factors = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "μm": 1e-6, "nm": 1e-9, "pm": 1e-12, "Å": 1e-10,
               "A": 1e-10}
    if unit not in factors:
        raise ValueError(f"topography unit {unit!r} is not a length capbem converts ({', '.join(factors)})")
    return factors[unit]


def synthetic_topography(bumps, n, size):
    """An n x n height map [m] of side ``size`` [m], zero but for paraboloid caps (x0, y0, z0, R):
    z = z0 - ((x - x0)**2 + (y - y0)**2) / (2 R) where that exceeds 0 (test surfaces with known summits)."""
    x = (np.arange(n) + 0.5) * size / n
    X, Y = np.meshgrid(x, x, indexing="ij")
    h = np.zeros((n, n))
    for x0, y0, z0, R in bumps:
        h = np.maximum(h, z0 - ((X - x0) ** 2 + (Y - y0) ** 2) / (2.0 * R))
    return h


def example_bumps(n=64, size=2e-6):
    """The 16 caps of examples/rough_topography.nc: a 4 x 4 lattice 500 nm apart, centred on grid points,
    radii 1 um and 0.5 um alternating, heights 10 to 25 nm (1 nm steps) in a fixed shuffled order."""
    step = size / n
    order = (7, 0, 12, 3, 15, 9, 1, 14, 5, 10, 2, 13, 8, 4, 11, 6)
    out = []
    for k in range(16):
        i, j = divmod(k, 4)
        x0, y0 = (8 + 16 * i + 0.5) * step, (8 + 16 * j + 0.5) * step
        out.append((x0, y0, (10.0 + order[k]) * 1e-9, 1e-6 if (i + j) % 2 == 0 else 0.5e-6))
    return tuple(out)


def write_example_topography(path, n=64, size=2e-6):
    """Write the NetCDF of :func:`example_bumps` through SurfaceTopography (heights in m); returns the heights."""
    from SurfaceTopography import Topography

    h = synthetic_topography(example_bumps(n, size), n, size)
    Topography(h, (size, size), unit="m").to_netcdf(str(path))
    return h
