"""The Python API: a lattice model and the questions the command line answers for it.

``nanoptera.model("woodpile", alpha=1.5, delta=5, k=1)`` is a :class:`Lattice`; each of its methods
asks what the ``nanoptera`` command of the same name asks, through the same parser and the same
code, and returns its :class:`~nanoptera.reports.output.Answer` (``answer.to_dict()`` is the
command's ``--json`` object). Bad input raises a :class:`~nanoptera.errors.NanopteraError` with the
command line's one-line message.
"""
from __future__ import annotations

import os
from typing import TYPE_CHECKING, Iterable

from .output import Answer

if TYPE_CHECKING:
    from nanoptera.derive.lattice import Model
    from nanoptera.derive.steps import PrintedStep



def model(spec: str | os.PathLike | Model, **values: float) -> Lattice:
    """A lattice model with parameter values.

    Parameters
    ----------
    spec
        A shipped model's name (``nanoptera.derive.models.SHIPPED``), a TOML model file's path, or a
        :class:`~nanoptera.derive.lattice.Model`.
    **values
        The model's parameters by name (``alpha``, ``delta``, ``k``, a force law's own); each
        question's ``eta`` may be given here once for all.

    Returns
    -------
    Lattice
    """
    return Lattice(spec if not isinstance(spec, os.PathLike) else os.fspath(spec), values)


class Lattice:
    """A model and its parameter values; each method answers one question for one wave.

    A wave is named by ``speed`` (the travelling wave at that speed) or ``eps`` (the wave at the
    speed c_eps the long-wave parameter stands for, e:leading); every answer says which
    (``speed``, ``speed_from``).
    """

    def __init__(self, spec: str | Model, values: dict[str, float]) -> None:
        self.spec = spec
        self.values = dict(values)

    def __repr__(self) -> str:
        given = ", ".join(f"{k}={v!r}" for k, v in self.values.items())
        return f"nanoptera.model({self.spec if isinstance(self.spec, str) else self.spec.name!r}{', ' if given else ''}{given})"

    def predict(self, eta: float | None = None, *, speed: float | None = None, eps: float | None = None,
                core: str = "kdv", two_sided: bool = False, without: Iterable[str] = (),
                settled: bool | None = None) -> Answer:
        """The asymptotic tail amplitude: the published formula (``core="kdv"``) or the Stokes jump on
        the exact eta = 0 core (``core="exact"``, with the finite-eta corrections not named in
        ``without``); with ``eps``, also the slower wave a simulation launched at eps settles into
        (``answer.settled``) unless ``settled`` is False; ``nanoptera predict``."""
        return self._ask("predict", eta=eta, speed=speed, eps=eps, core=core, two_sided=two_sided,
                         without=list(without), **_settled(settled))

    def nanopteron(self, eta: float | None = None, *, speed: float | None = None, eps: float | None = None,
                   precision: str = "double", profile: str | os.PathLike | None = None,
                   settled: bool | None = None) -> Answer:
        """The travelling wave solved directly and its exact one-sided tail; ``profile``: a CSV file
        for its strains; with ``eps``, also the wave a simulation launched at eps settles into
        unless ``settled`` is False; ``nanoptera nanopteron``."""
        return self._ask("nanopteron", eta=eta, speed=speed, eps=eps, precision=precision,
                         profile=None if profile is None else os.fspath(profile), **_settled(settled))

    def simulate(self, eta: float | None = None, *, eps: float, target: float | None = None,
                 cache: bool = True, **settings) -> Answer:
        """The lattice simulated from the pulse launched at ``eps``, its tail measured twice;
        ``target``: the relative error allowed, from which the run is planned; ``settings``: the
        run's (``integrator``, ``sites``, ``t_final``, ``t_max``, ``dt_per_period``, ``precision``,
        ``kernel``); ``nanoptera simulate``."""
        return self._ask("simulate", eta=eta, eps=eps, target=target, no_cache=not cache, **settings)

    def antiresonances(self, eta_min: float, eta_max: float, *, speed: float | None = None,
                       eps: float | None = None, method: str = "solver", points: int | None = None,
                       refine: int | None = None, workers: int | None = None) -> Answer:
        """The mass ratios sqrt(m_light/m_heavy) in ``[eta_min, eta_max]`` where the tail vanishes,
        found by ``method``: ``"solver"``, ``"asymptotic"``, ``"simulation"`` or ``"condition"``
        (e:ortho); ``nanoptera antiresonance``."""
        return self._ask("antiresonance", eta_min=eta_min, eta_max=eta_max, speed=speed, eps=eps,
                         method=method, points=points, refine=refine, workers=workers, eta=False)

    def derivation(self) -> tuple[PrintedStep, ...]:
        """Each step of the model's derivation with its paper label, printed as text and LaTeX
        (``step.plain``, ``step.latex``); ``nanoptera derive``."""
        from nanoptera.derive.numeric import printed_derivation

        return printed_derivation(self.spec)

    def _ask(self, command: str, *, eta: float | None | bool, **options) -> Answer:
        from .cli import answer

        given = dict(self.values)
        if eta is not False:  # a question at one eta: the call's, else the model's
            given["eta"] = given.get("eta") if eta is None else eta
        elif "eta" in given:
            given.pop("eta")
        argv = [command, self.spec if isinstance(self.spec, str) else "model"]
        for name, value in given.items():
            argv += _option(name, value)
        for name, value in options.items():
            argv += _option(name, value)
        return answer(argv, None if isinstance(self.spec, str) else self.spec)


def _settled(settled: bool | None) -> dict[str, bool]:
    """``--settled`` (True), ``--no-settled`` (False) or neither (None: the command's default)."""
    return {"settled": settled is True, "no_settled": settled is False}


def _option(name: str, value) -> list[str]:
    """``--name value`` (an option's hyphens for the keyword's underscores): a flag where True,
    repeated for a list, nothing where None or False."""
    flag = "--" + name.replace("_", "-")
    if value is None or value is False:
        return []
    if value is True:
        return [flag]
    if isinstance(value, list):
        return [part for item in value for part in (flag, str(item))]
    return [flag, _text(value)]


def _text(value) -> str:
    """A value as the command line reads it: a float's shortest round-trip repr (numpy's too)."""
    return repr(float(value)) if isinstance(value, float) else str(value)
