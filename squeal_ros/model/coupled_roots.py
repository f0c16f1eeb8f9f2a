"""Closed-loop roots of the wheel modes coupled through the contact, rail held fixed.

Two wheel modes coupled by the normal channel of the contact can flutter: their roots
merge and split into a growing and a decaying twin of nearly the same frequency (mode
coupling; Hoffmann et al. 2002 for friction-induced flutter).  Newton's method on
1 - G(s) = 0 started on the imaginary axis converges to either twin; the growing one is
found from the eigenvalues of the small coupled problem itself.  With the rail mobility
held at its value R at the crossing, the loop is a linear eigenvalue problem in the modal
coordinates q, p = s q and the contact-force deviations F_t, F_n (docs/model.md §7.4):

    s q = p
    s p = -w_r^2 q - 2 zeta_r w_r p + phi_t F_t + phi_n F_n
    0   = phi_n . p + R_nt F_t + R_nn F_n + (s / k_n) F_n             (permanent contact)
    0   = F_t - c (phi_t . p + R_tt F_t + R_tn F_n + (s / k_t) F_t) + s0 mu_N F_n  (creep)

the same equations as G = c Ytt_c + s0 mu_N Ynt/Ynn with Y = wheel + R + contact springs.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eig

from .mobility import ContactPoint, rotate_rail
from .wheel import modal_response


def held_rail_roots(omega_r: np.ndarray, zeta_r: np.ndarray, cp: ContactPoint, c,
                    kB, rail_yz: tuple, omega_c: np.ndarray,
                    max_distance: float = 0.5, band: float = 1.5) -> np.ndarray:
    """Per crossing, the most unstable root of the held-rail problem near it [1/s].

    ``rail_yz``: rail (lateral, vertical, cross) mobilities [s/kg] at the crossings
    ``omega_c`` [rad/s] (arrays of their length); ``c`` [N s/m] and ``kB`` = s0 mu_N [-]
    the linearised creep law (scalars, or one per crossing).  The root kept is the one with
    the largest real part among the roots with Im s > 0 within ``max_distance`` omega_c of
    i omega_c (NaN if none); among them, those whose frequency is nearest to the crossing
    (within 2 % of omega_c of the nearest) are preferred, so that of two flutter twins the
    growing one is returned: a Newton start for :func:`.stability.complex_roots`.

    Only the wheel modes within a factor ``band`` of omega_c are modal coordinates; the
    others, whose resonances lie far outside the window searched, are held at their
    mobility at i omega_c with the rail (docs/model.md §7.4), which keeps the eigenproblem
    small for a wheel with many modes (an FE wheel).
    """
    tt, tn, nn = rotate_rail(*rail_yz, cp.contact_angle)
    out = np.full(omega_c.size, np.nan + 1j * np.nan)
    c = np.broadcast_to(np.asarray(c, dtype=float), omega_c.shape)
    kB = np.broadcast_to(np.asarray(kB, dtype=float), omega_c.shape)
    for j, wc in enumerate(omega_c):
        near = (omega_r >= wc / band) & (omega_r <= wc * band)
        far = modal_response(np.array([1j * wc]), omega_r[~near], zeta_r[~near])[:, 0]
        ft, fn = cp.phi_t[~near], cp.phi_n[~near]
        held = (tt[j] + ft * ft @ far, tn[j] + ft * fn @ far, nn[j] + fn * fn @ far)
        s = _held_roots(omega_r[near], zeta_r[near], cp.phi_t[near], cp.phi_n[near],
                        cp.k_t, cp.k_n, c[j], kB[j], held)
        s = s[np.isfinite(s) & (s.imag > 0) & (np.abs(s - 1j * wc) <= max_distance * wc)]
        if s.size:
            off = np.abs(s.imag - wc)
            s = s[off <= off.min() + 0.02 * wc]
            out[j] = s[np.argmax(s.real)]
    return out


def _held_roots(omega_r, zeta_r, phi_t, phi_n, k_t, k_n, c, kB, held) -> np.ndarray:
    """Eigenvalues s of the linear problem of the module docstring, with the held contact
    mobility ``held`` = (R_tt, R_tn, R_nn) [s/kg]: generalised eigenproblem A x = s B x."""
    r_tt, r_tn, r_nn = held
    n = omega_r.size
    m = 2 * n + 2
    A = np.zeros((m, m), dtype=complex)
    B = np.zeros((m, m))
    iq, ip, it, i_n = slice(0, n), slice(n, 2 * n), 2 * n, 2 * n + 1
    A[iq, ip] = np.eye(n)
    A[ip, iq] = -np.diag(omega_r ** 2)
    A[ip, ip] = -np.diag(2.0 * zeta_r * omega_r)
    A[ip, it] = phi_t
    A[ip, i_n] = phi_n
    A[i_n, ip] = phi_n
    A[it, ip] = -c * phi_t
    A[i_n, it], A[i_n, i_n] = r_tn, r_nn
    A[it, it], A[it, i_n] = 1.0 - c * r_tt, -c * r_tn + kB
    B[iq, iq] = np.eye(n)
    B[ip, ip] = np.eye(n)
    B[i_n, i_n] = -1.0 / k_n
    B[it, it] = c / k_t
    return eig(A, B, right=False)
