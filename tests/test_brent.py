"""numerics.brent against scipy.optimize.brentq, the implementation it follows step for step: the
same root, bit for bit, on smooth, flat, steep and piecewise functions and on the determinants
the solver brackets."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq as scipy_brentq

from nanoptera.numerics.brent import brentq

FUNCTIONS = [
    (lambda x: x**2 - 2, 0.0, 2.0),
    (lambda x: math.cos(x) - x, 0.0, 1.0),
    (lambda x: x**3 - 1e-9, -1.0, 1.0),  # flat about its root
    (lambda x: math.tanh(50 * (x - 0.3)), -2.0, 5.0),  # steep
    (lambda x: x - 0.25 if x < 0.5 else x + 1.0, 0.0, 1.0),  # a jump past the root
    (lambda x: math.exp(x) - 1e6, 0.0, 30.0),
    (lambda x: 1 / (x - 1.5) if x != 1.5 else 0.0, 1.0, 2.0),  # a sign change at a pole, no root
    (lambda x: math.sin(x), 3.0, 3.5),
]


@pytest.mark.parametrize("f, a, b", FUNCTIONS)
@pytest.mark.parametrize("xtol", [2e-12, 1e-14, 1e-6])
def test_brent_returns_scipys_root_bit_for_bit(f, a, b, xtol):
    assert brentq(f, a, b, xtol=xtol) == scipy_brentq(f, a, b, xtol=xtol)
    assert brentq(f, b, a, xtol=xtol) == scipy_brentq(f, b, a, xtol=xtol)


def test_brent_on_random_cubics_is_scipys():
    rng = np.random.default_rng(7)
    for c in rng.normal(size=(200, 4)):
        f = lambda x, c=c: float(np.polyval(c, x))
        a, b = -3.0, 3.0
        if np.sign(f(a)) == np.sign(f(b)):
            continue
        assert brentq(f, a, b, xtol=1e-14) == scipy_brentq(f, a, b, xtol=1e-14)


def test_brent_gives_up_where_scipy_does():
    flat = lambda x: (x - 1e-3) ** 3  # a triple root: the interpolation creeps past 100 steps
    with pytest.raises(RuntimeError):
        scipy_brentq(flat, -1.0, 1.0, xtol=1e-14)
    with pytest.raises(RuntimeError, match="did not converge"):
        brentq(flat, -1.0, 1.0, xtol=1e-14)


def test_brent_refuses_a_bracket_without_a_sign_change_and_returns_an_end_root():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x**2 + 1, -1.0, 1.0)
    assert brentq(lambda x: x - 2.0, 2.0, 3.0) == 2.0
