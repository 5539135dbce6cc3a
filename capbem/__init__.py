"""capbem: a boundary-element verifier for capillary adhesion of elastic contacts.

The public API: ``load_scene`` / ``Scene`` / ``builtin_scene`` read scenes,
``solve``, ``sweep`` and ``compare`` answer them, and the named errors
``SceneError``, ``NoEquilibrium`` and ``ConvergenceError`` report failures.
Importing the package compiles nothing: the numba kernels compile (or load
from their cache) on first use.
"""

from capbem._version import __version__
from capbem.api.run import compare, solve, sweep
from capbem.errors import CapbemError, ConvergenceError, NoEquilibrium, SceneError
from capbem.model.problem import Effects, Numerics, Problem
from capbem.model.profiles import PolynomialProfile, PowerProfile, SphereProfile, TableProfile
from capbem.api.result import Curve, Result
from capbem.scene.scene import Scene, builtin_scene, load_scene
from capbem.equilibrium.ladder import Solution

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
