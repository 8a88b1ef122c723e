"""The wave a launch settles into (numerics.settled): the lattice energy it balances, held against
the energy the simulator conserves and against quadrature of the long-wave profile, and its root."""
from __future__ import annotations

import numpy as np
import pytest

from nanoptera.errors import NoWaveError
from nanoptera.numerics import settled
from nanoptera.numerics.chains import Diatomic, Woodpile
from nanoptera.reports.registry import chain

from conftest import absolute_state

LAUNCHES = {"woodpile": dict(alpha=1.5, delta=5.0, eps=0.3, eta=0.2, k=1.0),
            "diatomic": dict(delta=5.0, eps=0.3, eta=0.3)}


def _random_state(cells: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return -0.5 * rng.random((2, cells)), rng.standard_normal((2, cells))


@pytest.mark.parametrize("lattice", [Woodpile(1.5, 5.0, 1.0, 0.3), Diatomic(1.5, 5.0, 0.3)], ids=["woodpile", "diatomic"])
def test_the_energy_is_the_conserved_one_less_its_tangent_at_rest(lattice):
    """:meth:`energy` of a relative state is the simulator's conserved ``energy_absolute`` of the same
    state (first particle at rest at 0) less each bond's rest energy and the rest force times the
    total strain: the two differ by what is conserved on its own."""
    r, pr = _random_state(64, 1)
    x, p, twist = absolute_state(lattice, r, pr, at_rest=False)
    strains = lattice.strain(r)[1]
    tangent = strains.size * lattice.bond_energy(np.zeros(1))[0] - lattice.delta**lattice.alpha * np.sum(strains)
    assert lattice.energy(r, pr) == pytest.approx(lattice.energy_absolute(x, p, twist) - tangent, rel=1e-12)


def test_the_contacts_excess_energy_is_the_derived_potential():
    """The Hertzian contact's energy above its rest tangent (written in the lattice) is the potential
    the derivation integrates from the force law, ``int_0^r (T(s) - T(0)) ds`` (derive.numeric,
    e:potential), from compression to the contact's opening at ``r = delta`` (past it the derived
    potential, integrated without the contact's ``Max``, is not real)."""
    from nanoptera.derive.numeric import model_functions

    r = np.linspace(-3.0, 5.0, 81)
    derived = model_functions("woodpile").potential(r, 1.5, 5.0)
    assert Woodpile(1.5, 5.0, 1.0, 0.2).excess_energy(r) == pytest.approx(derived, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("name", LAUNCHES)
def test_a_launchs_lattice_energy_is_its_profiles_integral(name):
    """The energy of the run's initial state, summed over the lattice, is the integral of the
    long-wave profile's energy density (sums of a smooth pulse over its sites are its integral to
    exponential accuracy): kinetic ``c^2 (u0'^2 + eta^2 v0'^2) / 2`` a site of each kind and each
    bond's excess potential, computed here on the profile's own strains."""
    ch = chain(name)
    cfg = ch.config(**LAUNCHES[name])
    lattice, p = cfg.lattice(), ch.profiles(cfg)
    x = np.linspace(-400.0, 400.0, 800_001)
    dx, eta = x[1] - x[0], cfg.eta
    kinetic = 0.5 * p.c**2 * (p.du0(x) ** 2 + eta**2 * p.dv0(x) ** 2)
    if isinstance(lattice, Woodpile):  # a heavy and a light particle a site; heavy bonds u(n+1) - u(n)
        bonds = lattice.excess_energy(p.u0(x + 0.5) - p.u0(x - 0.5))
        density = kinetic + bonds  # u0 = v0 (1:v0): the resonator's spring is unstretched
    else:  # a heavy and a light particle every two sites, two bonds between
        bonds = lattice.excess_energy(p.v0(x + 0.5) - p.u0(x - 0.5)) + lattice.excess_energy(p.u0(x + 0.5) - p.v0(x - 0.5))
        density = (kinetic + bonds) / 2
    # trapezoidal quadrature of a pulse decayed to e^-40 at the ends: exact to round-off
    assert settled.launch_energy(lattice, p) == pytest.approx(np.sum(density) * dx, rel=1e-9)


def test_the_settled_speed_is_where_the_energy_is_the_launchs():
    """On ``E(c) = (c - 1)^(3/2)`` (a long wave's) the root is found by the secant steps to the
    tolerance; where the waves end above the root's bracket (no wave below 1.5) it is refused in one
    error; a launch that holds more energy than the wave at its speed has no settled wave below."""
    energy = lambda c: (c - 1.0) ** 1.5
    assert settled.settled_speed(energy, energy(1.8), 2.0) == pytest.approx(1.8, rel=1e-8)

    def ends(c: float) -> float:
        if c < 1.5:
            raise NoWaveError(f"speed {c} is not above the sound speed 1.5")
        return energy(c)

    assert settled.settled_speed(ends, ends(1.6), 2.0) == pytest.approx(1.6, rel=1e-8)
    with pytest.raises(NoWaveError):
        settled.settled_speed(ends, energy(1.2), 2.0)
    with pytest.raises(NoWaveError, match="no more energy"):
        settled.settled_speed(energy, energy(2.5), 2.0)


def test_an_answer_asked_by_eps_gives_the_settled_wave_unless_told_not_to():
    """Asked by eps, ``predict`` and ``nanopteron`` answer for c_eps and also for the slower wave the
    launch settles into (the command line's default); ``--no-settled`` leaves it out, and a wave asked
    by speed has no launch."""
    import nanoptera

    wood = nanoptera.model("woodpile", alpha=1.5, delta=5.0, k=1.0)
    by_eps = wood.predict(0.2, eps=0.3).to_dict()
    assert by_eps["settled"]["speed"] < by_eps["speed"]  # loaded by the light masses, the pulse slows
    assert by_eps["settled"] == wood.nanopteron(0.2, eps=0.3).to_dict()["settled"]  # one launch, one settled wave
    assert "settled" not in wood.predict(0.2, eps=0.3, settled=False).to_dict()
    assert "settled" not in wood.predict(0.2, speed=by_eps["settled"]["speed"], core="exact").to_dict()


def test_a_launch_with_no_settled_wave_is_a_warning_unless_asked_for(monkeypatch, capsys):
    """By default a settled wave the solver cannot give leaves the answer standing, ``settled`` None
    and one warning saying why; asked for (``--settled``), it is the command's one-line error."""
    from nanoptera.reports import cli

    def none(self, cfg, use_cache=True):
        raise NoWaveError("no wave holds the launch's energy")
    monkeypatch.setattr(type(chain("woodpile")), "settled", none)
    argv = ["predict", "woodpile", "--eps", "0.3", "--eta", "0.2", "--json"]
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    assert '"settled": null' in captured.out and "no settled wave predicted: no wave holds" in captured.err
    assert cli.main(argv + ["--settled"]) == 2
    assert capsys.readouterr().err.strip() == "nanoptera: error: no wave holds the launch's energy"
