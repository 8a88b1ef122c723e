"""The shipped lattice models, registered by name: the paper's two chains and three of their kin.

Each is a :class:`~.lattice.Model`, a family and a force law ``T(r)`` (a bond's tension at strain
``r``); :func:`model` finds one by name or loads a user's TOML file, and :func:`chain_model` gives the
lattice equations the derivation starts from. Units as the paper's: heavy mass 1, light mass ``eta^2``,
site index as length.

* ``woodpile`` (1:gov1-1:gov2): the resonator family with the Hertzian law ``-[delta - r]_+^alpha``;
* ``diatomic`` (e:diatomic1-e:diatomic2): the period-two family with the Hertzian law, ``alpha = 3/2``;
* ``fput-diatomic``: the period-two FPUT chain, ``T(r) = r + r^2`` (Lustri 2020, arXiv 1905.07092;
  Hoffman and Wright 2017);
* ``toda-diatomic``: the period-two Toda chain, ``T(r) = 1 - exp(-r)`` (Lustri and Porter 2018, arXiv
  1607.07065);
* ``toda-woodpile``: the resonator family with the Toda law (Deng and Lustri 2022, arXiv 2205.03066).
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import sympy as sp

from nanoptera.errors import ModelError

from .lattice import PERIOD_TWO, RESONATOR, ChainModel, Model, Parameter, load
from .symbols import T, alpha, c, delta, eps, eta, k, n, r, t, u, v, xi

__all__ = ["MODELS", "ChainModel", "Model", "chain_model", "diatomic", "model", "woodpile",
           "T", "alpha", "c", "delta", "eps", "eta", "k", "n", "r", "t", "u", "v", "xi"]

ALPHA = Parameter("alpha", 1.5, 1.0, 10.0, "contact exponent (Hertz 3/2)", open_low=True)
DELTA = Parameter("delta", 5.0, 1e-12, 1e12, "precompression: the bonds' rest compression")


def hertz(exponent: sp.Expr) -> sp.Expr:
    """The Hertzian tension ``-[delta - r]_+^exponent`` (e:potential with c = 1/(alpha+1)): a bond at
    rest carries the precompression's force, and carries none once it opens (``r > delta``)."""
    return -sp.Max(delta - r, 0) ** exponent


TODA = 1 - sp.exp(-r)

MODELS: dict[str, Model] = {m.name: m for m in (
    Model("woodpile", RESONATOR, hertz(alpha), (ALPHA, DELTA), "The woodpile chain",
          "Deng, Lustri and Porter, s:woodpile"),
    Model("diatomic", PERIOD_TWO, hertz(sp.Rational(3, 2)), (DELTA,), "The diatomic Hertzian chain",
          "Deng, Lustri and Porter, s:diatomic"),
    Model("fput-diatomic", PERIOD_TWO, r + r**2, (), "The period-two FPUT chain",
          "Lustri 2020 (arXiv 1905.07092); Hoffman and Wright 2017"),
    Model("toda-diatomic", PERIOD_TWO, TODA, (), "The period-two Toda chain",
          "Lustri and Porter 2018 (arXiv 1607.07065)"),
    Model("toda-woodpile", RESONATOR, TODA, (), "The Toda woodpile", "Deng and Lustri 2022 (arXiv 2205.03066)"),
)}


def model(spec: str | Path | Model) -> Model:
    """A model by name (:data:`MODELS`), from a TOML file (:func:`.lattice.load`), or as given."""
    if isinstance(spec, Model):
        return spec
    if str(spec) in MODELS:
        return MODELS[str(spec)]
    if str(spec).endswith(".toml") or Path(spec).is_file():
        return load(spec)
    raise ModelError(f"unknown model {spec!r}: name one of {', '.join(MODELS)}, or a TOML model file")


@lru_cache(maxsize=None)
def chain_model(spec: str | Model) -> ChainModel:
    """The lattice equations of a model (by name or object)."""
    return model(spec).chain_model()


def woodpile() -> ChainModel:
    """The scaled woodpile chain (1:gov1)-(1:gov2):
    ``u'' = [delta + u(n-1) - u(n)]^alpha - [delta + u(n) - u(n+1)]^alpha - k (u - v)`` and
    ``eta^2 v'' = k (u - v)``."""
    return chain_model("woodpile")


def diatomic() -> ChainModel:
    """The scaled diatomic Hertzian chain (e:diatomic1)-(e:diatomic2), alpha = 3/2: heavy particles
    ``u`` on even sites ``n``, light particles ``v`` on odd sites ``n +- 1``."""
    return chain_model("diatomic")
