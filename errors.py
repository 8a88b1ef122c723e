"""The workbench's own exceptions: the one channel for what a user can mend.

A :class:`NanopteraError` says, in one line, what is wrong with the request or the setting and what
to change; the command line prints it and exits with status 2. Any other exception is a bug of the
workbench: it is neither caught as bad input nor cached as a result, and the command line says so
(exit 1, with where to report it). The kinds say where the request failed, so that a caller can
catch what it can answer (a sweep records a :class:`SolverError` for one point and goes on).
"""
from __future__ import annotations


class NanopteraError(Exception):
    """A failure the user can mend: bad input, a wave that does not exist, an unusable setting."""


class ParameterError(NanopteraError):
    """A parameter outside its range, an option that does not apply, or a combination the model
    does not take: refused before anything is computed from it."""


class NoWaveError(NanopteraError):
    """The asked wave or resonance does not exist at these parameters: a speed not above the sound
    speed, a tail branch that the line ``omega = c q`` does not cross, contacts that open."""


class SolverError(NanopteraError):
    """A solve that does not converge (the nanopteron solver's Newton iteration, a continuation, an
    outer order): the wave at these parameters could not be computed. ``residual``: the relative
    residual a Newton iteration ended at, where one did."""

    def __init__(self, message: str, residual: float | None = None) -> None:
        super().__init__(message)
        self.residual = residual


class PredictionError(NanopteraError):
    """The asymptotics give no number here (their orders do not settle, the formula is out of its
    range): the reason, and what the ground truth says, are in the message."""


class SettingError(NanopteraError):
    """An unusable setting of the environment: a cache or build folder that cannot be written, a
    file path that cannot be opened, an optional extra not installed, a cluster that does not answer."""


class CacheError(SettingError):
    """The cache folder cannot be used (``NANOPTERA_CACHE`` names a file, a read-only folder...)."""


class ModelError(ParameterError):
    """A lattice model the workbench cannot take: a force law that is not a function of the strain and
    its parameters, a parameter outside its range, or a rest state without the long-wave (KdV) limit
    the derivation needs (``T'(0) > 0``, ``T''(0) != 0``)."""
