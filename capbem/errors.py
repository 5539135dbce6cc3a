"""Named exceptions raised by capbem.

Each carries enough context for a user to act on it: the scene key for a
`SceneError`, the pull-off force for a `NoEquilibrium`, the residual history
and the last iterate for a `ConvergenceError`.
"""

__all__ = ["CapbemError", "SceneError", "NoEquilibrium", "PushingMeniscus", "ConvergenceError"]


class CapbemError(Exception):
    """Base class of every error capbem raises on purpose."""

    exit_code = 1


class SceneError(CapbemError, ValueError):
    """The scene is invalid: an unknown, missing, conflicting or out-of-range key.

    Parameters
    ----------
    message : str
        What is wrong and what would be valid.
    key : str, optional
        Dotted path of the offending key, e.g. ``"liquid.volume"``.
    source : str, optional
        The scene file the key came from.
    """

    exit_code = 2

    def __init__(self, message, key=None, source=None):
        self.key = key
        self.source = source
        where = []
        if source:
            where.append(str(source))
        if key:
            where.append(f"[{key}]")
        prefix = " ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class NoEquilibrium(CapbemError):
    """No equilibrium exists for the requested control, e.g. a load beyond pull-off.

    Parameters
    ----------
    message : str
        Why no equilibrium exists.
    pulloff : float, optional
        The pull-off force (most tensile load with an equilibrium), in the
        units of the request, when it is known.
    """

    exit_code = 3

    def __init__(self, message, pulloff=None):
        self.pulloff = pulloff
        super().__init__(message)


class PushingMeniscus(NoEquilibrium):
    """A load curve ends where its meniscus begins to push (p0 = 0), which the model (p0 > 0) does not cover.

    Parameters
    ----------
    message : str
        Where and why.
    radius : float
        The contact radius at which the meniscus begins to push.
    load : float, optional
        The load there (the dry load: p0 = 0), when it is known.
    """

    def __init__(self, message, radius, load=None):
        self.radius = radius
        self.load = load
        super().__init__(message)


class ConvergenceError(CapbemError, RuntimeError):
    """A nonlinear solve did not converge.

    Parameters
    ----------
    message : str
        What failed and what to try instead.
    history : list of tuple, optional
        Residual history, one tuple of relative residuals per iteration.
    last : dict, optional
        The last iterate, by unknown name.
    """

    exit_code = 4

    def __init__(self, message, history=None, last=None):
        self.history = list(history or [])
        self.last = dict(last or {})
        detail = ""
        if self.history:
            detail += f"; last residuals {self.history[-1]}"
        if self.last:
            detail += "; last iterate " + ", ".join(f"{k}={v:.6g}" for k, v in self.last.items())
        super().__init__(message + detail)
