"""Limit-cycle amplitude by a power balance with a mono-harmonic slip velocity.

Slip velocity v(t) = v0 + V cos(w t) (V = peak amplitude).  The first cosine harmonic of the
creep force defines the describing function N_DF(V) = F1/V (real for a memoryless law); the
power injected by friction, F1 V / 2, balances the power dissipated by the structure seen
from the contact when N_DF(V) equals the real, frequency-dependent loop impedance
N* = Re[(1 - B)/A] at the frequency where Im[(1 - B)/A] = 0 (physics.md 10.1, 10.5):
first-harmonic balance 1 - N_DF A - B = 0 with A = Ytt_c and B = s0 mu_N Ynt/Ynn.
Without normal coupling (B = 0) this is N_DF(V) = Re Z_c, Z_c = 1/Ytt_c (SONIA's power
balance as described by the paper's reference [4]).
"""

from __future__ import annotations

import math

import numpy as np

from .creep import CreepLaw
from .roots import bracketed_roots

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
# amplitude table, in units of |v0|: dense just above v0 where N_DF falls steeply
_U_TABLE = np.concatenate([[0.05, 0.3, 0.6, 0.8, 0.9, 0.95, 0.98, 0.99, 1.0],
                           1.0 + np.geomspace(1e-4, 60.0, 36)])


def describing_function(law: CreepLaw, v_x: float, v0: float, normal_load: float,
                        amplitude: np.ndarray) -> np.ndarray:
    """N_DF(V) = F1(V)/V [N s/m] of the lateral creep force for slip amplitudes ``V``.

    F1 = (1/pi) int_0^2pi F(v0 + V cos th) cos th dth = (2/pi) int_0^pi ..., integrated by
    Gauss-Legendre (16 nodes) on the pieces between the reversal angle (v = 0) and the
    angles where the SHE law leaves its creep range, |v| = v_sat = 3 mu(0) N V / K
    (physics.md 10.2).  The true saturation slip uses mu(v) and, with longitudinal
    creepage, lies elsewhere; the integrand is C1 there, so the error stays tiny (below
    1e-5 of c for the benchmark) rather than zero.
    """
    V = np.atleast_1d(np.asarray(amplitude, dtype=float))
    v_sat = _saturation_slip(law, normal_load)
    # angles where v0 + V cos(th) = +v_sat, 0, -v_sat (clipped to [0, pi])
    c = (np.array([v_sat, 0.0, -v_sat]) - v0) / V[:, None]
    edges = np.empty((V.size, 5))  # (m, 5), non-decreasing
    edges[:, 0] = 0.0
    edges[:, 1:4] = np.arccos(np.minimum(np.maximum(c, -1.0), 1.0))
    edges[:, 4] = math.pi
    lo, hi = edges[:, :-1, None], edges[:, 1:, None]
    half = 0.5 * (hi - lo)
    th = 0.5 * (hi + lo) + half * _GL_X  # (m, 4, n)
    F = law.force_t(v_x, v0 + V[:, None, None] * np.cos(th), normal_load)
    F1 = (2.0 / math.pi) * np.sum(half * _GL_W * F * np.cos(th), axis=(1, 2))
    return F1 / V


# short table of the usual falling branch: from the peak of N_DF, where the slip minimum
# v0 - V touches the SHE creep range (V ~ v0 - v_sat), to just past reversal
_U_SHORT = np.array([0.2, 0.4, 0.6, 0.8, 1.0])
_U_SHORT_TAIL = np.array([1.003, 1.01, 1.03, 1.1])


def _saturation_slip(law: CreepLaw, normal_load: float) -> float:
    """Slip velocity [m/s] where the SHE law saturates at zero slip friction: 3 mu(0) N V/K."""
    return (3.0 * float(law.friction.mu(0.0)) * normal_load * law.rolling_speed
            / law.lateral_creep_coefficient)


def amplitude_table(law: CreepLaw, v_x: float, v0: float, normal_load: float,
                    short: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(V, N_DF(V)) on a table of amplitudes around and above |v0| (one vectorised call)."""
    scale = max(abs(v0), 1e-3)
    if short:
        peak = max(1.0 - _saturation_slip(law, normal_load) / scale, 0.05)
        u = np.concatenate([[0.8 * peak], peak + (1.0 - peak) * _U_SHORT, _U_SHORT_TAIL])
    else:
        u = _U_TABLE
    V = u * scale
    return V, describing_function(law, v_x, v0, normal_load, V)


def _falling_brackets(V: np.ndarray, N: np.ndarray, target: np.ndarray):
    """Index k of the first table step after the maximum with N[k] < target (or -1)."""
    kmax = int(np.argmax(N))
    below = N[kmax:][None, :] < target[:, None]
    ok = below.any(axis=1) & (target < N[kmax]) & (kmax < N.size - 1)
    return np.where(ok, kmax + np.argmax(below, axis=1), -1), kmax


def solve_amplitudes(law: CreepLaw, v_x: float, v0: float, normal_load: float,
                     target: np.ndarray, rtol: float = 1e-5) -> np.ndarray:
    """Slip amplitudes V [m/s] with N_DF(V) = target, on the falling (stable) branch.

    NaN where no such amplitude exists (target above the maximum of N_DF: no limit cycle
    on the falling branch; or below its minimum).
    """
    target = np.asarray(target, dtype=float)
    out = np.full(target.shape, np.nan)
    if target.size == 0:
        return out
    # the short table brackets the usual case; it is trusted only if its maximum is an
    # interior point (the peak of N_DF just below v0 lies inside it)
    V, N = amplitude_table(law, v_x, v0, normal_load, short=True)
    k, kmax = _falling_brackets(V, N, target)
    if kmax == 0 or np.any(k < 0):
        V, N = amplitude_table(law, v_x, v0, normal_load)
        k, kmax = _falling_brackets(V, N, target)
    has = k > 0
    if not has.any():
        return out
    k = k[has]
    tgt = target[has]
    lo, hi = V[k - 1], V[k]
    out[has] = bracketed_roots(
        lambda v, idx: describing_function(law, v_x, v0, normal_load, v) - tgt[idx],
        lo, hi, N[k - 1] - tgt, N[k] - tgt, xtol=rtol * hi)
    return out
