"""capbem: a boundary-element verifier for capillary adhesion of elastic contacts.

The public API: ``load_scene`` / ``Scene`` / ``builtin_scene`` read scenes,
``solve``, ``sweep`` and ``compare`` answer them, and the named errors
``SceneError``, ``NoEquilibrium`` and ``ConvergenceError`` report failures.
Importing the package compiles nothing: the numba kernels compile (or load
from their cache) on first use.
"""

from ._version import __version__
from .api import compare, solve, sweep
from .errors import CapbemError, ConvergenceError, NoEquilibrium, SceneError
from .problem import Effects, Numerics, Problem
from .profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile
from .result import Curve, Result
from .scene import Scene, builtin_scene, load_scene
from .solver import Solution

__all__ = [
    "__version__",
    "load_scene",
    "builtin_scene",
    "Scene",
    "solve",
    "sweep",
    "compare",
    "Result",
    "Curve",
    "Solution",
    "Problem",
    "Effects",
    "Numerics",
    "PowerProfile",
    "SphereProfile",
    "PolynomialProfile",
    "TableProfile",
    "CapbemError",
    "SceneError",
    "NoEquilibrium",
    "ConvergenceError",
]
