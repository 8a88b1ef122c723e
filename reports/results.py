"""The chains' results as JSON: what ``nanoptera predict --core exact``, ``nanoptera nanopteron`` and
``nanoptera turning-point`` print and the caches hold, shaped from the numerics' objects (the
solver's :class:`~numerics.nanopteron.Nanopteron`, the exact-core predictor's tails, the turning
points), and the warnings a measured run carries against the asymptotics.
"""
from __future__ import annotations

import math

import numpy as np

from nanoptera.numerics import asymptotics, nanopteron, turning_points as turning
from nanoptera.numerics.control import Measured


def tail_summary(t: nanopteron.Tail, signed: bool) -> dict:
    """One tail of the solver as JSON: the amplitude only where resolved (signed where ``signed``)."""
    value = (t.signed if signed else t.amplitude) if t.resolved else None
    return {"amplitude_v": value, "raw_amplitude_v": t.amplitude, "resolved": t.resolved, "floor": t.floor,
            "spread": t.spread, "wavenumber": t.wavenumber,
            "phase": t.phase if math.isfinite(t.phase) else None}


def solved_wave(sol: nanopteron.Nanopteron, signed: bool, wave: dict) -> dict:
    """The solver's travelling wave of ``wave`` (its chain and parameters, as given) as JSON: the
    largest tail's :func:`tail_summary` at the top level, every tail, and how it was solved."""
    tails = [tail_summary(t, signed) for t in sol.tails]
    main = max(tails, key=lambda t: t["raw_amplitude_v"])
    params = {name: value for name, value in wave.items() if name != "chain"}
    return {"chain": wave["chain"], "speed": sol.speed, **params, **main, "tails": tails, "residual": sol.residual,
            "iterations": sol.iterations, "decay": sol.decay, "points": sol.members[0].grid.N,
            "domain": sol.members[0].grid.L, "precision": sol.precision, "wall_s": sol.wall_s}


def exact_prediction(chain: str, speed: float, predictor: asymptotics.StokesPredictor,
                     corrections: asymptotics.Corrections) -> dict:
    """The exact-core prediction of ``predictor`` at ``speed`` with ``corrections`` as JSON: the
    largest resonance's tail (wavenumber, frequency, amplitude, signed where its phasor is real, the
    core's speed, the outer order and its truncation estimate), the formula's wavenumber, every
    resonance's tail, and which corrections were on (None: one that does not apply, e.g. the light
    response's where the chain's light equations are eliminated or the outer expansion is off). A
    warning where the rest-state residue stands for a chain whose light particles are kept."""
    tails = predictor.tails(corrections)
    main = max(tails, key=lambda t: t.amplitude)
    outer = corrections.outer and (predictor.outer is not None or predictor.light is not None)
    light = outer and predictor.light is not None
    return {"speed": speed, "wavenumber": main.q, "frequency": speed * main.q, "amplitude_v": main.amplitude,
            "signed_amplitude": main.phasor.real if main.phasor.imag == 0 else None,
            "core": "exact", "core_speed": main.core_speed, "outer_order": main.order,
            "truncation_error": main.truncation_error, "round_off_floor": main.floor,
            "wavenumber_formula": predictor.formula_wavenumber, "transform_wavenumber": main.transform_q,
            "tails": [{"wavenumber": t.q, "amplitude_v": t.amplitude, "truncation_error": t.truncation_error,
                       "round_off_floor": t.floor} for t in tails],
            "warnings": ([] if outer or predictor.light is None else [
                f"without the outer expansion the {chain} chain's tail is the residue linearised about the "
                "rest state, which misses the light particles' compression-dependent frequency (e:chisquare); "
                "the exact tail is `nanoptera nanopteron`'s"]) + _still_falling(main),
            "corrections": {"outer": outer, "loaded_speed": None if outer else corrections.loaded_speed,
                            "matched_wavenumber": corrections.matched_wavenumber,
                            **{name: getattr(corrections, name) if light else None
                               for name in ("recoil", "exact_solutions", "light_residual")},
                            "recoil_amplitude": corrections.recoil_amplitude if light and corrections.recoil else None}}


def _still_falling(tail: asymptotics.StokesTail) -> list[str]:
    """A warning where the outer expansion's orders ended while their changes still fell
    (:attr:`~nanoptera.numerics.asymptotics.Truncation.still_falling`): the truncation error is then
    the last change, and the changes' geometric remainder ``error r / (1 - r)`` says what the orders
    left out may still add."""
    r = tail.still_falling
    if r is None:
        return []
    rest = f"about {r / (1 - r):.1f} times it" if r < 1 else "not bounded by it"
    why = ("the last order tried" if tail.order is not None and tail.order >= asymptotics.MAX_ORDER
           else "Newton's method cannot solve the next on the solver's grid")
    return [f"the outer expansion's orders end at order {tail.order} ({why}) while their changes still fall, the "
            f"last {r:.2f} times the one before: the truncation error is the last change, and the orders left out "
            f"may add {rest}"]


def turning_point(points: list[turning.TurningPoint], consts: turning.LightSingularities, *, loaded: float,
                  eta: float, amplitude: float) -> dict:
    """The light response's singular ``points`` on the exact core at the ``loaded`` speed as JSON: the
    turning point on the right half plane with the turning-point ``beta`` (``consts``: the inner
    problems' constants, derive.inner.TurningPointInner) with its singulant ``chi0``, Lambda, the
    continuation's error there and the universal constant's error, the tail's zero spacing in eta
    (``pi / |Im chi0|``), every singular point found (location, ``chi0``, Lambda, beta) and the tail
    they switch on at ``eta`` (``amplitude``, numerics.turning_points.far_field)."""
    tp = next(p for p in points if p.location.real >= 0 and p.beta == consts.turning.beta)
    return {"core_speed": loaded, "location": tp.location, "chi0": tp.chi0, "Lambda": tp.Lambda,
            "forcing": tp.forcing, "stokes_crossing": tp.stokes_crossing,
            "continuation_error": tp.continuation_error, "beta": tp.beta, "universal": consts.turning.universal,
            "universal_error": abs(consts.turning.universal - consts.turning.extrapolated)
            + consts.turning.error_estimate,
            "zero_spacing": math.pi / abs(tp.chi0.imag),
            "singular_points": [(p.location, p.chi0, p.Lambda, p.beta) for p in points],
            "eta": eta, "asymptotic_amplitude": amplitude}


def contact_warnings(m: Measured) -> list[str]:
    """What a finished run says against the asymptotics: contacts that opened (a bond whose strain
    exceeds delta carries no force, ``[delta - strain]_+``, numerics.chains.contact; the analysis
    assumes the chain stays in contact, derive.lattice.without_contact), read from the largest bond
    strain of any sample and the final state's strains."""
    rec, delta = m.record, m.cfg.lattice().opening
    largest = max(rec.max_strain if rec.max_strain is not None else -np.inf,
                  float(np.max(rec.strain)) if rec.strain.size else -np.inf)
    if not largest > delta:
        return []
    still = int(np.count_nonzero(rec.strain > delta))
    return [f"contacts opened: a bond strain reached {largest / delta:.3g} delta (delta = {delta:g}; past delta a "
            f"contact carries no force), {still} still open at the end; the asymptotics assume the chain stays in contact"]
