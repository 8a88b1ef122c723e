"""What a run records at each sample, read from its state: the tail signal, the strain minimum and
the pulse position about it (:class:`PulseLocator`), the largest strain; tracks round the periodic
domain unwrapped (:func:`unwrap`).

A sample is read into a :class:`Sampled` block of one or many samples: by numpy from the state
(:meth:`Sampled.of_state`, after each span of the numpy schemes), or by the compiled loop that
steps and samples in one call (``numerics._kernels.samples``) into the same arrays; the locator
then runs on the whole block at once, as it would on each sample (the same operations row by row,
so the same numbers bit for bit).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .spectral import vertex_offset

LOCATOR_WIDTHS = 4  # the centroid's half window in half-maximum widths: the squared profile is ~1e-5 of its peak where the taper starts


def unwrap(position: np.ndarray | float, previous: np.ndarray | float | None, length: int) -> np.ndarray | float:
    """``position`` moved by whole domains to lie within half a domain of ``previous`` (a track round
    the periodic domain, unwrapped sample by sample). Python's round for one run's scalar (numpy's
    is slower on a scalar; both round half to even, to the same integer)."""
    if previous is None:
        return position
    turns = (previous - position) / length
    return position + length * (np.round(turns) if isinstance(turns, np.ndarray) else round(float(turns)))


def compression_width(strain: np.ndarray) -> float:
    """Full width at half maximum of the compression ``-strain``, in bonds (a count of the bonds over half
    the largest compression): the scale of the pulse, read from the state itself."""
    compression = -np.asarray(strain, float)
    return float(np.count_nonzero(compression > 0.5 * compression.max()))


@dataclass(frozen=True)
class PulseLocator:
    """Pulse position as the centroid of the squared compression ``[-strain]_+^2`` over the bonds
    within ``half_width`` of the strain minimum, under a flat-top taper (1 over the central half, a
    cosine to 0 at the ends) centred on the previous estimate.

    The centroid is smooth in time where a vertex fit is not: of a smooth pulse sampled on bonds one
    site apart it is exact up to the profile's Fourier transform at wavenumber ``2 pi`` (Poisson
    summation; exponentially small in the width), and the diatomic chain's alternation of its two
    bonds is a pattern at ``pi``, just as small. A three-point vertex on the diatomic chain, whose two
    bonds in a cell are equal at leading order, snaps to the middle of a pair (a sawtooth in time).
    Two passes: the first taper is centred on the vertex, the second on the first centroid, where
    the taper is flat across the pulse, so the estimate does not jump with the minimum's bond. The
    square weighs the core: the tail and the start-up ringing behind it, slowly leaving the window,
    move the centroid of the compression itself, and that of its square far less."""

    half_width: int

    @classmethod
    def for_strain(cls, strain: np.ndarray) -> "PulseLocator":
        """A locator whose window is ``LOCATOR_WIDTHS`` half-maximum widths of this strain's pulse."""
        return cls(int(np.ceil(LOCATOR_WIDTHS * max(compression_width(strain), 1.0))))

    @cached_property
    def offsets(self) -> np.ndarray:
        """The window's bonds relative to the strain minimum."""
        return np.arange(-self.half_width, self.half_width + 1)

    def __call__(self, positions: np.ndarray, strain: np.ndarray) -> float:
        """The pulse position in one strain profile at bond ``positions`` (uniformly spaced)."""
        i = int(np.argmin(strain))
        window = strain[(i + self.offsets) % strain.size][None]
        return float(self.centres(positions[[i]], positions[1] - positions[0], window)[0])

    def centres(self, at: np.ndarray, h: float, strains: np.ndarray) -> np.ndarray:
        """The pulse position of each row of ``strains`` (S, 2 half_width + 1): the strains about the
        minimum, which lies at ``at[s]``, on bonds ``h`` apart."""
        compression = -np.ascontiguousarray(strains)
        x = at[:, None] + h * self.offsets
        w = self.half_width
        centre = x[:, w] + vertex_offset(compression[:, w - 1: w + 2].T) * h
        squared, scale = np.maximum(compression, 0.0) ** 2, h * w
        for _ in range(2):
            u = np.abs(x - centre[:, None]) / scale
            taper = np.where(u < 0.5, 1.0, np.cos(np.pi * np.minimum(np.maximum(u - 0.5, 0.0), 0.5)) ** 2)
            weight = squared * taper
            total = weight.sum(axis=1)
            moved = total > 0  # elsewhere no bond is compressed (a pulse that has dispersed): the vertex stands
            centroid = (weight[:, None, :] @ x[:, :, None])[:, 0, 0] / np.where(moved, total, 1.0)
            centre = np.where(moved, centroid, centre)
        return centre


@dataclass(frozen=True)
class Sampled:
    """Samples of every member of a run, read from its states: ``signal[s, b]`` the tail signal
    (the chain's ``tail_signal``), ``least[s, b]`` the strain minimum's index in site order,
    ``largest[s, b]`` the largest strain, ``windows[s, b]`` the strains ``widths[b]`` either side of
    the minimum (periodic), centred in the row (padded with zeros to the widest member's)."""

    signal: np.ndarray
    least: np.ndarray
    largest: np.ndarray
    windows: np.ndarray
    widths: np.ndarray

    def __len__(self) -> int:
        return self.signal.shape[0]

    @classmethod
    def empty(cls, count: int, members: int, cells: int, widths: np.ndarray) -> "Sampled":
        """Room for ``count`` samples (the compiled loop fills it)."""
        return cls(np.empty((count, members, cells)), np.empty((count, members), dtype=np.int64),
                   np.empty((count, members)), np.zeros((count, members, 2 * int(widths.max()) + 1)), widths)

    @classmethod
    def of_state(cls, chain, x: np.ndarray, widths: np.ndarray) -> "Sampled":
        """One sample of the state ``x`` of ``chain`` (numerics.chains), by numpy."""
        strain = chain.strain(x)[1]
        rows = strain.reshape(-1, strain.shape[-1])
        least = np.argmin(rows, axis=-1)
        out = cls.empty(1, rows.shape[0], x.shape[-1], widths)
        middle = (out.windows.shape[-1] - 1) // 2
        for b, h in enumerate(widths):
            out.windows[0, b, middle - h: middle + h + 1] = rows[b, (least[b] + np.arange(-h, h + 1)) % rows.shape[1]]
        out.signal[0] = chain.tail_signal(x)[1].astype(float).reshape(rows.shape[0], -1)
        out.least[0], out.largest[0] = least, np.max(rows, axis=-1)
        return out

    def member(self, b: int, count: int) -> np.ndarray:
        """Member ``b``'s windows of the first ``count`` samples, its own width either side."""
        middle, h = (self.windows.shape[-1] - 1) // 2, int(self.widths[b])
        return self.windows[:count, b, middle - h: middle + h + 1]


class Rows:
    """A growing stack of equal rows (a run's tail signal, a sample a row): blocks appended into a
    buffer that doubles when full, so the rows so far (:attr:`array`, a view) are read without
    copying them; a view once read keeps its rows, as later appends only write past it."""

    def __init__(self) -> None:
        self._buffer: np.ndarray | None = None
        self._count = 0

    def __len__(self) -> int:
        return self._count

    def extend(self, block: np.ndarray) -> None:
        """Append the rows of ``block`` (its first axis)."""
        needed = self._count + len(block)
        if self._buffer is None or needed > len(self._buffer):
            grown = np.empty((max(needed, 2 * self._count, 64), *block.shape[1:]), dtype=block.dtype)
            if self._buffer is not None:
                grown[:self._count] = self._buffer[:self._count]
            self._buffer = grown
        self._buffer[self._count:needed] = block
        self._count = needed

    @property
    def array(self) -> np.ndarray:
        """The rows so far."""
        return np.empty(0) if self._buffer is None else self._buffer[:self._count]

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return self.array if dtype is None else self.array.astype(dtype)

