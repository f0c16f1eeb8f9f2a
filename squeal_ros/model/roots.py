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
    idx = np.flatnonzero(~done)
    for _ in range(max_iter):
        if idx.size == 0:
            break
        ai, bi, fai, fbi = a[idx], b[idx], fa[idx], fb[idx]
        # regula falsi point (fa, fb have opposite signs, so fb - fa != 0), kept inside
        xi = bi - fbi * (bi - ai) / (fbi - fai)
        xi = np.minimum(np.maximum(xi, np.minimum(ai, bi)), np.maximum(ai, bi))
        fx = f(xi, idx)
        same = (fx > 0) == (fbi > 0)
        # sign change between b and x: old b becomes a; otherwise a is kept and its
        # function value halved (Illinois), which prevents one-sided convergence
        a[idx] = new_a = np.where(same, ai, bi)
        fa[idx] = np.where(same, 0.5 * fai, fbi)
        b[idx], fb[idx], x[idx] = xi, fx, xi
        idx = idx[(fx != 0) & (np.abs(xi - new_a) > xtol[idx])]
    return x


def newton_bracketed(fdf: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
                     a: np.ndarray, b: np.ndarray, fa: np.ndarray, x0: np.ndarray,
                     xtol: float | np.ndarray, max_iter: int = 60) -> np.ndarray:
    """Roots of a real function in the brackets [a_i, b_i] by safeguarded Newton, together.

    ``rtsafe`` of Press et al. (Numerical Recipes, 2007, 9.4), vectorised: from ``x0``
    (inside its bracket), a Newton step with the derivative; a step that would leave the
    bracket, or a zero derivative, becomes bisection; every evaluation shrinks the
    bracket.  ``fdf(x, idx)`` returns (f, df/dx) at the unconverged abscissae ``x`` of the
    brackets ``idx``; ``fa`` = f(a) fixes the sign convention.  Converged when the step is
    below ``xtol``: with quadratic convergence, the error after that step is far smaller.
    """
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    x = np.array(x0, dtype=float)
    if a.size == 0:
        return x
    pos_a = np.asarray(fa, dtype=float) > 0  # sign of f at a (the other end has the other)
    xtol = np.broadcast_to(np.asarray(xtol, dtype=float), a.shape)
    idx = np.arange(a.size)
    for _ in range(max_iter):
        if idx.size == 0:
            break
        xi = x[idx]
        f, df = fdf(xi, idx)
        # shrink the bracket: x replaces the end whose sign it shares
        at_a = (f > 0) == pos_a[idx]
        ai = np.where(at_a, xi, a[idx])
        bi = np.where(at_a, b[idx], xi)
        a[idx], b[idx] = ai, bi
        step = f / np.where(df != 0, df, np.inf)
        xn = xi - step
        lo, hi = np.minimum(ai, bi), np.maximum(ai, bi)
        bisect = (df == 0) | ~((xn > lo) & (xn < hi))
        xn = np.where(bisect, 0.5 * (ai + bi), xn)
        dx = np.where(bisect, 0.5 * (hi - lo), np.abs(step))
        x[idx] = xn
        idx = idx[(f != 0) & (dx > xtol[idx])]
    return x


def newton_complex(f: Callable[[np.ndarray, np.ndarray], np.ndarray], z0: np.ndarray,
                   rtol: float = 1e-6,
                   max_iter: int = 40, step: float = 1e-7
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Newton's method for analytic f in the complex plane, vectorised over the problems.

    ``z0`` has one starting point per problem, shape (k,), or several candidates per
    problem, shape (m, k) (NaN: no candidate): the first iteration steps from every
    candidate and each problem continues from the one with the smallest |f|.
    ``f(z, idx)`` receives the points and the index of the problem each belongs to.
    The derivative is a central difference with relative step ``step``.  A point has
    converged when its Newton step is below ``rtol`` |z|; the step is then applied
    (quadratic convergence: the remaining error is far below the step).  Returns the
    roots, a boolean array saying which converged, f'(z) at the last iterate and the index
    of the candidate each problem continued from.
    """
    z0 = np.array(z0, dtype=complex)
    k = z0.shape[-1]
    cand = z0.reshape(-1, k)
    m = cand.shape[0]
    usable = np.isfinite(cand)
    z = np.where(usable, cand, cand[0]).ravel()  # the first candidate must be finite
    owner = np.tile(np.arange(k), m)
    first = True
    choice = np.zeros(k, dtype=int)
    conv = np.zeros(k, dtype=bool)
    slope = np.full(z.size, np.nan + 0j)
    idx = np.arange(z.size)
    for _ in range(max_iter):
        if idx.size == 0:
            break
        zi = z[idx]
        scale = np.maximum(np.abs(zi), 1.0)
        h = step * scale
        n = zi.size
        both = f(np.concatenate([zi, zi + h, zi - h]), np.tile(owner[idx], 3))
        d = (both[n:2 * n] - both[2 * n:]) / (2 * h)
        dz = both[:n] / np.where(d != 0, d, np.inf)  # zero derivative: no step
        # damp very long steps (keeps the iterate in the basin of the starting crossing)
        adz = np.abs(dz)
        lim = 0.2 * scale
        dz = np.where(adz > lim, dz * (lim / np.maximum(adz, 1e-300)), dz)
        z[idx] = zi - dz
        slope[idx] = d
        ok = adz <= rtol * scale
        if first and m > 1:  # keep, per problem, the candidate with the smallest |f|
            res = np.where(usable.ravel() & np.isfinite(both[:n]), np.abs(both[:n]), np.inf)
            choice = np.argmin(res.reshape(m, k), axis=0)
            keep = choice * k + np.arange(k)
            z, slope, ok, idx = z[keep], slope[keep], ok[keep], np.arange(k)
        first = False
        conv[idx[ok]] = True
        idx = idx[~ok]
    return z, conv, slope, choice
