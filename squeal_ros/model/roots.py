"""Vectorised root finders: many independent brackets solved together, one call per step."""

from __future__ import annotations

from typing import Callable

import numpy as np


def bracketed_roots(f: Callable[[np.ndarray, np.ndarray], np.ndarray], a: np.ndarray,
                    b: np.ndarray, fa: np.ndarray | None = None, fb: np.ndarray | None = None,
                    xtol: float | np.ndarray = 1e-9, max_iter: int = 60) -> np.ndarray:
    """Roots of a real function in the brackets [a_i, b_i] (f(a_i) f(b_i) <= 0), together.

    Illinois variant of regula falsi (Dowell & Jarratt 1971): superlinear and, by keeping
    the bracket, always convergent.  ``f(x, idx)`` is called once per iteration with the
    unconverged abscissae ``x`` and their indices ``idx`` into the brackets (so that each
    bracket can have its own target).
    """
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    if a.size == 0:
        return a
    every = np.arange(a.size)
    fa = f(a, every) if fa is None else np.array(fa, dtype=float)
    fb = f(b, every) if fb is None else np.array(fb, dtype=float)
    xtol = np.broadcast_to(np.asarray(xtol, dtype=float), a.shape)
    done = (fa == 0) | (fb == 0) | (np.abs(b - a) <= xtol)
    x = np.where(fa == 0, a, b)
    for _ in range(max_iter):
        act = ~done
        if not act.any():
            break
        ai, bi, fai, fbi = a[act], b[act], fa[act], fb[act]
        denom = fbi - fai
        xi = np.where(denom != 0, bi - fbi * (bi - ai) / np.where(denom != 0, denom, 1.0),
                      0.5 * (ai + bi))
        lo, hi = np.minimum(ai, bi), np.maximum(ai, bi)
        xi = np.clip(xi, lo, hi)
        idx = np.flatnonzero(act)
        fx = f(xi, idx)
        same = np.sign(fx) == np.sign(fbi)
        # sign change between b and x: old b becomes a; otherwise a is kept and its
        # function value halved (Illinois), which prevents one-sided convergence
        a[idx] = np.where(same, ai, bi)
        fa[idx] = np.where(same, 0.5 * fai, fbi)
        b[idx], fb[idx] = xi, fx
        x[idx] = xi
        done[idx] = (fx == 0) | (np.abs(b[idx] - a[idx]) <= xtol[idx])
    return x


def newton_complex(f: Callable[[np.ndarray, np.ndarray], np.ndarray], z0: np.ndarray,
                   rtol: float = 1e-8,
                   max_iter: int = 40, step: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """Newton's method for analytic f in the complex plane, vectorised over starting points.

    ``f(z, idx)`` receives the points and the index of the starting point each belongs to.
    The derivative is a central difference with relative step ``step``.  Returns the roots
    and a boolean array saying which converged.
    """
    z = np.array(z0, dtype=complex)
    conv = np.zeros(z.shape, dtype=bool)
    for _ in range(max_iter):
        act = ~conv
        if not act.any():
            break
        zi = z[act]
        idx = np.flatnonzero(act)
        h = step * np.maximum(np.abs(zi), 1.0)
        both = f(np.concatenate([zi, zi + h, zi - h]), np.concatenate([idx, idx, idx]))
        n = zi.size
        f0, fp, fm = both[:n], both[n:2 * n], both[2 * n:]
        d = (fp - fm) / (2 * h)
        dz = np.where(d != 0, f0 / np.where(d != 0, d, 1.0), 0.0)
        # damp very long steps (keeps the iterate in the basin of the starting crossing)
        lim = 0.2 * np.maximum(np.abs(zi), 1.0)
        big = np.abs(dz) > lim
        dz = np.where(big, dz * lim / np.where(big, np.abs(dz), 1.0), dz)
        z[act] = zi - dz
        conv[act] = np.abs(dz) <= rtol * np.maximum(np.abs(zi), 1.0)
    return z, conv
