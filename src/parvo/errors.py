"""The exceptions parvo raises.

Every error parvo raises for bad input is a :class:`ParvoError`, so callers can catch them all
at once; each also subclasses the built-in exception that fits, so ``except ValueError`` works.
Messages name the argument, what it got and what is accepted.
"""

__all__ = ["ParvoError", "ShapeError", "StateError", "ShaderError"]


class ParvoError(Exception):
    """Base of all parvo errors."""


class ShapeError(ParvoError, ValueError):
    """An array has the wrong shape, dtype or contents (indices out of range, NaN, ...)."""


class StateError(ParvoError, ValueError):
    """An unknown or invalid piece of GL state (a filter, depth function, blend factor, ...)."""


class ShaderError(ParvoError, ValueError):
    """A shader returned something the pipeline cannot use."""
