"""Fourier collocation of an advance-delay system on a periodic grid and the bordered Newton method
that solves it on the mirror-symmetric waves.

On a periodic domain ``x_l = l h``, ``l < N``, the system's shifts are exact phase factors, so its
residual is evaluated through FFTs, in the working precision (``float64`` or numpy's
``longdouble``). The unknowns are the mirror-symmetric strains (``r_j(x) = r_mirror[j](-x)``: this
fixes the translation), one per orbit of the reflection. The rest state's equations at
``kappa = 0`` are dependent (the background strain is free); one of them is replaced by the
condition that the strain averages to zero far from the core, which borders the Newton matrix. That
matrix is always double, so a long-double solve is iterative refinement.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from nanoptera.errors import SolverError

from .advance_delay import AdvanceDelay
from .spectral import Grid, fast_length

MAX_NEWTON = 60
LINE_SEARCH = (1.0, 0.5, 0.25, 0.125, 0.0625)  # step fractions tried until the residual falls
ACCEPT = 1e-9  # a residual that stops falling above this is no solution


def grid_for(h: float, length: float, dtype) -> Grid:
    """The grid of step at most ``h`` on a domain of ``length``, its number of points even and a
    fast transform length (:func:`.spectral.fast_length`): every step of the solver is FFTs of it."""
    N = fast_length(math.ceil(length / h))
    return Grid(N, length / N, dtype)


def centred(grid: Grid) -> np.ndarray:
    """The grid's points at their image nearest the origin, in ``(-L/2, L/2]``."""
    x = grid.x.astype(float)
    return np.where(x > grid.L / 2, x - grid.L, x)


class Collocation:
    """Residual and Newton matrix of a system on a grid, on the mirror-symmetric strains."""

    def __init__(self, system: AdvanceDelay, grid: Grid):
        self.system, self.grid = system, grid
        n, N = system.size, grid.N
        kap = grid.kappa
        self.A = np.asarray(np.broadcast_to(system.linear(kap), (n, n, kap.size)))
        self.B = np.asarray(np.broadcast_to(system.nonlinear(kap), (n, len(system.forces), kap.size)))
        self.a = np.fft.irfft(self.A.astype(complex), n=N, axis=-1)  # circulant kernels, double
        self.b = np.fft.irfft(self.B.astype(complex), n=N, axis=-1)
        full = np.arange(n * N)
        j, l = np.divmod(full, N)
        mirror = np.asarray(system.mirror)[j] * N + (-l) % N
        self.rep = np.unique(np.minimum(full, mirror))
        self.partner = mirror[self.rep]
        self.level = self._level_vector()
        self.lu = None  # the last Newton matrix factorised on this grid (newton sets it)
        self._cached_blocks: tuple[np.ndarray, list[np.ndarray]] | None = None

    def _level_vector(self) -> np.ndarray:
        """The combination of equations that vanishes identically (left null vector at kappa = 0)."""
        M = np.concatenate([self.A[..., 0], self.B[..., 0]], axis=1).real.astype(float)
        u, s, _ = np.linalg.svd(M)
        if s[-1] > 1e-10 * max(s[0], 1.0):
            raise SolverError("the system has no free background strain (no dependent equation at kappa = 0)")
        return u[:, -1]

    def fold(self, y: np.ndarray) -> np.ndarray:
        return y.reshape(-1)[self.rep]

    def unfold(self, z: np.ndarray) -> np.ndarray:
        out = np.empty(self.system.size * self.grid.N, dtype=z.dtype)
        out[self.rep], out[self.partner] = z, z
        return out.reshape(self.system.size, self.grid.N)

    def forces(self, y: np.ndarray) -> np.ndarray:
        return np.stack([self.system.force(scale * y[j]) for j, scale in self.system.forces])

    def residual(self, y: np.ndarray) -> np.ndarray:
        """``c^2 r'' - rhs`` at every point (n, N), in ``y``'s precision."""
        N = self.grid.N
        yh, gh = np.fft.rfft(y, axis=-1), np.fft.rfft(self.forces(y), axis=-1)
        eh = np.einsum("ijk,jk->ik", self.A, yh) + np.einsum("ifk,fk->ik", self.B, gh)
        return np.fft.irfft(eh, n=N, axis=-1)

    def _blocks(self) -> tuple[np.ndarray, list[np.ndarray]]:
        """The Newton matrix's parts that do not change with the wave, built once per grid: the linear
        symbol's block and, per force, its symbol's block over the columns of its strain. A column
        sums an orbit's two points (their strains are equal on a symmetric wave): the point's own,
        ``k(x_l - x_l')``, a Toeplitz block of the circulant kernel, and its mirror image's,
        ``k(x_l + x_l')``, a Hankel block (:func:`toeplitz_block`, :func:`hankel_block`)."""
        if self._cached_blocks is None:
            m, keep = self.rep.size, (self.partner != self.rep).astype(float)
            linear = np.zeros((m, m))
            forces = [np.zeros_like(linear) for _ in self.system.forces]
            ranges = self._component_ranges()
            for i, rows in ranges.items():
                for j, cols in ranges.items():
                    twin, kept, size = self.system.mirror[j], keep[cols.start:cols.stop], (len(rows), len(cols))
                    block = (slice(rows.start, rows.stop), slice(cols.start, cols.stop))
                    linear[block] += toeplitz_block(self.a[i, j], *size)
                    linear[block] += hankel_block(self.a[i, twin], *size) * kept
                    for f, (strain, _) in enumerate(self.system.forces):
                        if strain == j:
                            forces[f][block] += toeplitz_block(self.b[i, f], *size)
                        if strain == twin:
                            forces[f][block] += hankel_block(self.b[i, f], *size) * kept
            self._cached_blocks = (linear, forces)
        return self._cached_blocks

    def _component_ranges(self) -> dict[int, range]:
        """Each component's orbit representatives: a run of the unknowns whose grid indices run
        from 0 (``rep`` is sorted by component, then index; a component is its own mirror image's
        or its twin's, so its representatives are ``l = 0 .. N/2`` or every ``l``)."""
        N = self.grid.N
        comp, l = np.divmod(self.rep, N)
        out = {}
        for j in np.unique(comp):
            at = np.flatnonzero(comp == j)
            if not np.array_equal(l[at], np.arange(at.size)):
                raise AssertionError("orbit representatives are not a run of grid indices from 0")
            out[int(j)] = range(int(at[0]), int(at[-1]) + 1)
        return out

    def matrix(self, y: np.ndarray, weight: np.ndarray) -> np.ndarray:
        """The bordered Newton matrix on the symmetric strains: the rows and columns of the orbit
        representatives, the identically vanishing combination of equations as an extra column, the
        far-field level ``weight`` as an extra row."""
        linear, forces = self._blocks()
        m = self.rep.size
        z = self.fold(y).astype(float)
        J = np.empty((m + 1, m + 1), order="F")  # LAPACK factorises it in place (newton)
        J[:m, :m] = linear
        for block, (_, scale) in zip(forces, self.system.forces):
            J[:m, :m] += block * (scale * np.asarray(self.system.dforce(scale * z), dtype=float))[None, :]
        distinct = self.partner != self.rep
        J[:m, m] = self.level[self.rep // self.grid.N] * np.where(distinct, 2.0, 1.0)
        wfull = np.tile(weight, self.system.size)
        J[m, :m] = wfull[self.rep] + np.where(distinct, wfull[self.partner], 0.0)
        J[m, m] = 0.0
        return J

    def opened(self, y: np.ndarray) -> bool:
        """Whether any bond's strain reached the contact limit (the force law's bracket opens)."""
        return any(float(np.max(scale * y[j])) >= self.system.contact for j, scale in self.system.forces)


def toeplitz_block(kernel: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """``kernel[(l - l') mod N]`` for the grid indices ``l < rows``, ``l' < cols``: a view into the
    kernel laid out twice (no gather)."""
    N = kernel.size
    doubled = np.concatenate([kernel, kernel])[::-1]  # doubled[p] = kernel[(N - 1 - p) mod N]
    return np.lib.stride_tricks.sliding_window_view(doubled, N)[N - 1::-1][:rows, :cols]


def hankel_block(kernel: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """``kernel[(l + l') mod N]`` for the grid indices ``l < rows``, ``l' < cols``: a view into the
    kernel laid out twice."""
    N = kernel.size
    return np.lib.stride_tricks.sliding_window_view(np.concatenate([kernel, kernel]), N)[:rows, :cols]


def far_window(grid: Grid, start: float) -> np.ndarray:
    """Blackman-Harris weight over the far field ``[start, L - start]`` (zero elsewhere)."""
    x = grid.x.astype(float)
    u = (x - start) / (grid.L - 2 * start)
    a0, a1, a2, a3 = (0.35875, 0.48829, 0.14128, 0.01168)
    w = a0 - a1 * np.cos(2 * np.pi * u) + a2 * np.cos(4 * np.pi * u) - a3 * np.cos(6 * np.pi * u)
    return np.where((u >= 0) & (u <= 1), w, 0.0)


def newton(col: Collocation, y0: np.ndarray, weight: np.ndarray, tol: float,
           lu: tuple | None = None) -> tuple[np.ndarray, int, float]:
    """Newton's method from ``y0`` (made exactly symmetric), bordered, with a backtracking line search
    on the residual's max norm. The matrix is reused while a step still divides the residual by 4
    (chord steps) and refreshed when not. It stops at a relative residual below ``tol``, or where a
    fresh step no longer divides it by 4 below ``ACCEPT`` (the round-off floor). Returns the strains,
    the steps taken and the relative residual (max norm over the largest force). ``lu``: a
    factorised matrix of a neighbouring problem (the previous domain's) to start with chord steps."""
    y = col.unfold(col.fold(np.asarray(y0, dtype=col.grid.dtype)))
    scale = max(float(np.max(np.abs(col.forces(y)))), 1e-300)
    levels = np.tile(weight, col.system.size)

    def error(z: np.ndarray) -> tuple[np.ndarray, float]:
        if col.opened(z):
            raise SolverError("contacts open: a bond's strain reached delta, the travelling wave loses contact")
        r = col.residual(z)
        e = float(np.max(np.abs(r))) / scale
        return r, e if math.isfinite(e) else math.inf

    r, err = error(y)
    if not math.isfinite(err):
        raise SolverError("Newton's method started from a wave that is not finite")
    refresh, col.lu = lu is None, lu
    for it in range(1, MAX_NEWTON + 1):
        if err <= tol:
            return y, it - 1, err
        fresh = refresh or lu is None
        if fresh:
            J = col.matrix(y, weight)
            if not np.all(np.isfinite(J)):
                raise SolverError("the Newton matrix is not finite (a strain at the contact limit, or a diverged iterate)")
            lu = col.lu = lu_factor(J, overwrite_a=True, check_finite=False)  # J is not read again: no copy
        rhs = np.concatenate([col.fold(r).astype(float), [float(levels @ y.reshape(-1).astype(float))]])
        step = col.unfold(lu_solve(lu, -rhs)[:-1].astype(col.grid.dtype))
        for t in LINE_SEARCH:
            try:
                r_new, err_new = error(y + t * step)
            except SolverError:  # a step that opens contacts: a shorter one
                continue
            if err_new < err:
                break
        else:
            if not fresh:  # a matrix from another point or grid: factorise this one's and try again
                refresh = True
                continue
            if err <= ACCEPT:  # no step lowers the residual: round-off
                return y, it - 1, err
            raise SolverError(f"Newton's method does not converge (relative residual {err:.1e} after {it - 1} steps)",
                              residual=err)
        gain = err / err_new
        y, r, err = y + t * step, r_new, err_new
        if fresh and gain < 4 and err <= ACCEPT:  # a fresh step barely helps: the round-off floor
            return y, it, err
        refresh = gain < 4  # keep the matrix while its (chord) steps divide the residual by 4
    if err <= ACCEPT:
        return y, MAX_NEWTON, err
    raise SolverError(f"Newton's method does not converge in {MAX_NEWTON} steps (relative residual {err:.1e})",
                      residual=err)
