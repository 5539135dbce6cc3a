"""capbem: a boundary-element verifier for capillary adhesion of elastic contacts."""

from ._version import __version__

__all__ = ["__version__"]
