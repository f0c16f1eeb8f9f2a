"""Total mobility at the contact: wheel (modal) + rail + contact springs, in the contact frame.

Y_T = Y_w + Y_r + Y_c with Y_c = diag(s/k_t, s/k_n) (physics.md 9.1).  Entries are returned
as the reciprocal triple (tt, tn, nn) [s/kg] for an array of Laplace variables ``s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from .track import RailMobility
from .wheel import modal_response

Triple = Tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class ContactPoint:
    """What the mobility needs from the current contact: shapes, angle and springs.

    ``phi_t``, ``phi_n`` [1/sqrt(kg)] are the wheel mode shapes in the contact frame;
    ``k_t``, ``k_n`` [N/m] the tangential (lateral) and normal contact stiffnesses;
    ``contact_angle`` [rad] rotates the rail mobility into the contact frame.
    """

    phi_t: np.ndarray
    phi_n: np.ndarray
    k_t: float
    k_n: float
    contact_angle: float


def rotate_rail(y_lat: np.ndarray, y_vert: np.ndarray, angle: float) -> Triple:
    """Rail mobility diag(lateral, vertical) in (y, z) rotated into the contact frame."""
    c, s = math.cos(angle), math.sin(angle)
    return c * c * y_lat + s * s * y_vert, c * s * (y_vert - y_lat), s * s * y_lat + c * c * y_vert


class SystemMobility:
    """Evaluates wheel, rail and total contact-frame mobilities at arbitrary ``s``.

    Real frequencies (s = i w) are exact.  For complex s the rail part, which has no pole
    near the imaginary axis (pad loss factor), is continued by its first-order Taylor
    expansion about i Im(s); the wheel modal sums and the contact springs are exact.
    """

    def __init__(self, omega_r: np.ndarray, zeta_r: np.ndarray, rail: RailMobility):
        self.omega_r = omega_r
        self.zeta_r = zeta_r
        self.rail = rail

    def modal(self, s: np.ndarray) -> np.ndarray:
        """Modal mobility factors H_r(s), shape (modes, len(s))."""
        return modal_response(s, self.omega_r, self.zeta_r)

    def rail_yz(self, s: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Rail (lateral, vertical) mobilities at ``s`` (Taylor-continued off the axis)."""
        s = np.asarray(s, dtype=complex)
        w = np.abs(s.imag)
        y_lat, y_vert = self.rail.mobility(w)
        sigma = s.real
        if np.any(sigma != 0.0):
            d_lat, d_vert = self.rail.derivative(w)
            # dY/ds = -i dY/dw on the imaginary axis
            y_lat = y_lat - 1j * d_lat * sigma
            y_vert = y_vert - 1j * d_vert * sigma
        return y_lat, y_vert

    @staticmethod
    def wheel_from_modal(H: np.ndarray, cp: ContactPoint) -> Triple:
        """Wheel mobility (tt, tn, nn) from modal factors and contact-frame shapes."""
        w = np.stack([cp.phi_t * cp.phi_t, cp.phi_t * cp.phi_n, cp.phi_n * cp.phi_n])
        tt, tn, nn = w @ H
        return tt, tn, nn

    def total(self, s: np.ndarray, cp: ContactPoint, H: np.ndarray | None = None,
              rail: Tuple[np.ndarray, np.ndarray] | None = None) -> Triple:
        """Total contact-frame mobility Y_T(s); cached ``H``/``rail`` may be passed in."""
        s = np.asarray(s, dtype=complex)
        H = self.modal(s) if H is None else H
        tt, tn, nn = self.wheel_from_modal(H, cp)
        r_tt, r_tn, r_nn = rotate_rail(*(self.rail_yz(s) if rail is None else rail),
                                       cp.contact_angle)
        return tt + r_tt + s / cp.k_t, tn + r_tn, nn + r_nn + s / cp.k_n


def loop_terms(tt: np.ndarray, tn: np.ndarray, nn: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """(A, B0): tangential mobility with the normal held, Ytt_c = Ytt - Ytn^2/Ynn, and the
    coupling ratio Ynt/Ynn, so that the open loop is G = c A + s0 mu_N B0 (physics.md 9.1)."""
    ratio = tn / nn
    return tt - tn * ratio, ratio
