"""The C limit of a run: the woodpile's velocity-Verlet step (1:gov1-1:gov2 in the relative
coordinates below e:window) as a plain C loop, built with the machine's C compiler and timed on the
same state as the workbench's kernels, so that their cost per degree of freedom and step is read
against it in one run of the bench.

The loop does only what a step must: the kick, the drift and one force evaluation (the Hertzian
contact ``[delta - r1]_+^alpha``, a product and a square root for alpha = 3/2 as
``numerics.chains.contact`` takes it, and the resonator springs); no window, no samples. Where no
compiler is found, or the build fails, the bench says so in one line and goes on without it.
"""
from __future__ import annotations

import ctypes
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

SOURCE = r"""
#include <math.h>

static void contact(int M, double alpha, double delta, const double *r1, double *f) {
    if (alpha == 1.5) {
        for (int n = 0; n < M; n++) { double z = fmax(delta - r1[n], 0.0); f[n] = z * sqrt(z); }
    } else {
        for (int n = 0; n < M; n++) f[n] = pow(fmax(delta - r1[n], 0.0), alpha);
    }
}

static void accelerations(int M, double alpha, double delta, double k, double eta2, const double *r1,
                          const double *r2, double *f, double *a1, double *a2) {
    contact(M, alpha, delta, r1, f);
    for (int n = 0; n < M; n++) a2[n] = k * (r1[n] - r2[n]);
    a1[0] = 2.0 * f[0] - f[M - 1] - f[1] - a2[0];
    for (int n = 1; n < M - 1; n++) a1[n] = 2.0 * f[n] - f[n - 1] - f[n + 1] - a2[n];
    a1[M - 1] = 2.0 * f[M - 1] - f[M - 2] - f[0] - a2[M - 1];
    for (int n = 0; n < M; n++) a2[n] /= eta2;
}

/* steps of velocity Verlet: p += a h/2; x += p h; a = a(x); p += a h/2 (a carried in a1, a2) */
void verlet(int M, long steps, double h, double alpha, double delta, double k, double eta2, double *r1,
            double *r2, double *p1, double *p2, double *a1, double *a2, double *f) {
    for (long s = 0; s < steps; s++) {
        for (int n = 0; n < M; n++) {
            p1[n] += 0.5 * h * a1[n]; p2[n] += 0.5 * h * a2[n];
            r1[n] += h * p1[n]; r2[n] += h * p2[n];
        }
        accelerations(M, alpha, delta, k, eta2, r1, r2, f, a1, a2);
        for (int n = 0; n < M; n++) { p1[n] += 0.5 * h * a1[n]; p2[n] += 0.5 * h * a2[n]; }
    }
}

void start(int M, double alpha, double delta, double k, double eta2, const double *r1, const double *r2,
           double *a1, double *a2, double *f) {
    accelerations(M, alpha, delta, k, eta2, r1, r2, f, a1, a2);
}
"""
# optimised for this machine's vector units, IEEE arithmetic kept (no fast-math, no fused multiply-adds;
# sqrt without errno, which only matters for negative arguments, never met past fmax)
FLAGS = ("-O3", "-march=native", "-fno-math-errno", "-ffp-contract=off", "-shared", "-fPIC")


class NoCompiler(Exception):
    """No C compiler on PATH, or the loop did not build: the line the bench prints instead."""


def build(folder: Path) -> ctypes.CDLL:
    """The loop compiled into ``folder`` with the first of ``cc``, ``gcc``, ``clang`` on PATH."""
    compiler = next((c for c in ("cc", "gcc", "clang") if shutil.which(c)), None)
    if compiler is None:
        raise NoCompiler("no C compiler (cc, gcc or clang) on PATH: the C loop is not timed")
    src, lib = folder / "verlet.c", folder / "verlet.so"
    src.write_text(SOURCE)
    done = subprocess.run([compiler, *FLAGS, str(src), "-o", str(lib), "-lm"], capture_output=True, text=True)
    if done.returncode != 0:
        raise NoCompiler(f"the C loop did not build with {compiler}: {done.stderr.strip().splitlines()[:1]}")
    dll = ctypes.CDLL(str(lib))
    array = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
    scalars = [ctypes.c_double] * 4
    dll.verlet.argtypes = [ctypes.c_int, ctypes.c_long, ctypes.c_double, *scalars] + [array] * 7
    dll.start.argtypes = [ctypes.c_int, *scalars] + [array] * 5
    return dll


def advance(dll: ctypes.CDLL, x: np.ndarray, p: np.ndarray, steps: int, h: float, alpha: float,
            delta: float, k: float, eta: float) -> tuple[np.ndarray, np.ndarray, float]:
    """``steps`` Verlet steps of the woodpile state ``x``, ``p`` (rows ``r1``, ``r2``) in C: the
    final state and the wall time of the loop."""
    r1, r2, p1, p2 = (np.ascontiguousarray(a, dtype=np.float64).copy() for a in (x[0], x[1], p[0], p[1]))
    M = r1.size
    a1, a2, f = np.empty(M), np.empty(M), np.empty(M)
    dll.start(M, alpha, delta, k, eta**2, r1, r2, a1, a2, f)
    start = time.perf_counter()
    dll.verlet(M, steps, h, alpha, delta, k, eta**2, r1, r2, p1, p2, a1, a2, f)
    return np.array([r1, r2]), np.array([p1, p2]), time.perf_counter() - start


def c_loop_ns_per_site_step(x: np.ndarray, p: np.ndarray, h: float, alpha: float, delta: float, k: float,
                            eta: float, duration: float = 20.0) -> float:
    """ns per degree of freedom (``r1`` and ``r2`` of each cell) and step of the C loop over
    ``duration`` from ``x``, ``p`` (after a first unit of warm-up); NoCompiler where it cannot be built."""
    with tempfile.TemporaryDirectory() as folder:
        dll = build(Path(folder))
        x, p, _ = advance(dll, x, p, max(int(1.0 / h), 1), h, alpha, delta, k, eta)
        steps = max(int(duration / h), 1)
        _, _, wall = advance(dll, x, p, steps, h, alpha, delta, k, eta)
    return 1e9 * wall / steps / x.size
