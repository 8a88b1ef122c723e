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
from typing import TYPE_CHECKING, Any

from nanoptera.errors import ModelError

from .parameters import FAMILY_PARAMETERS, Parameter

if TYPE_CHECKING:
    from .lattice import ChainModel, Model

SYMBOLS = ("T", "alpha", "c", "delta", "eps", "eta", "k", "n", "r", "t", "u", "v", "xi")  # from .symbols

ALPHA = Parameter("alpha", 1.5, 1.0, 10.0, "contact exponent (Hertz 3/2)", open_low=True)
DELTA = Parameter("delta", 5.0, 1e-12, 1e12, "precompression: the bonds' rest compression")
SHIPPED: dict[str, tuple[str, tuple[Parameter, ...]]] = {
    "woodpile": ("resonator", (ALPHA, DELTA)), "diatomic": ("period-two", (DELTA,)),
    "fput-diatomic": ("period-two", ()), "toda-diatomic": ("period-two", ()), "toda-woodpile": ("resonator", ())}
"""The shipped models by name: each one's family and its force law's parameters, known without SymPy
(which building the models, :func:`shipped`, imports)."""


def parameters(spec: str | Path | Model) -> tuple[Parameter, ...]:
    """A model's parameters, the law's then the family's (:attr:`.lattice.Model.all_parameters`):
    for a shipped one without building it."""
    if isinstance(spec, str) and spec in SHIPPED:
        family, law = SHIPPED[spec]
        return law + FAMILY_PARAMETERS[family]
    return model(spec).all_parameters


@lru_cache(maxsize=None)
def shipped_model(name: str) -> Model:
    """The shipped model ``name`` (:data:`SHIPPED`), built on first use."""
    import sympy as sp

    from .lattice import FAMILIES, Model
    from .symbols import alpha, delta, r

    hertz = lambda exponent: -sp.Max(delta - r, 0) ** exponent  # -[delta - r]_+^exponent (e:potential)
    toda = 1 - sp.exp(-r)
    laws = {"woodpile": (hertz(alpha), "The woodpile chain", "Deng, Lustri and Porter, s:woodpile"),
            "diatomic": (hertz(sp.Rational(3, 2)), "The diatomic Hertzian chain", "Deng, Lustri and Porter, s:diatomic"),
            "fput-diatomic": (r + r**2, "The period-two FPUT chain", "Lustri 2020 (arXiv 1905.07092); Hoffman and Wright 2017"),
            "toda-diatomic": (toda, "The period-two Toda chain", "Lustri and Porter 2018 (arXiv 1607.07065)"),
            "toda-woodpile": (toda, "The Toda woodpile", "Deng and Lustri 2022 (arXiv 2205.03066)")}
    family, params = SHIPPED[name]
    return Model(name, FAMILIES[family], laws[name][0], params, *laws[name][1:])


def shipped() -> dict[str, Model]:
    """Every shipped model by name (:data:`SHIPPED`)."""
    return {name: shipped_model(name) for name in SHIPPED}


def model(spec: str | Path | Model) -> Model:
    """A model by name (:data:`SHIPPED`), from a TOML file (:func:`.lattice.load`), or as given."""
    from .lattice import Model, load

    if isinstance(spec, Model):
        return spec
    if str(spec) in SHIPPED:
        return shipped_model(str(spec))
    if str(spec).endswith(".toml") or Path(spec).is_file():
        return load(spec)
    raise ModelError(f"unknown model {spec!r}: name one of {', '.join(SHIPPED)}, or a TOML model file")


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


def __getattr__(name: str) -> Any:
    """``MODELS`` (the shipped models), the shared symbols (:mod:`.symbols`), ``Model`` and
    ``ChainModel``, imported on first use so that naming a model needs no SymPy."""
    if name == "MODELS":
        return shipped()
    if name in SYMBOLS:
        from . import symbols
        return getattr(symbols, name)
    if name in ("Model", "ChainModel"):
        from . import lattice
        return getattr(lattice, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
