"""Time-domain reference model: wheel modes + nonlinear contact, integrated to the limit cycle.

Same sub-models as the frequency-domain :class:`~.predictor.Predictor` (one definition of
each law, imported, not re-implemented): static contact by :func:`.contact.solve_contact`,
nonlinear normal force :func:`.contact.hertz_normal_force`, Kalker coefficients, the creep
law :meth:`.creep.CreepLaw.force_t` (Kalker + Shen-Hedrick-Elkins, friction coefficient of
:func:`.friction.make_friction_law` at the instantaneous sliding speed, force reversal when
the slip changes sign), wheel modes of :func:`.wheel.load_wheel_modes` rotated into the
contact frame by :func:`.wheel.rotate_shapes`, rail from :func:`.track.make_track`; the
operating point itself comes from :meth:`.predictor.Predictor.operating_point`.

State and equations (deviations from the steady curving state; contact frame t, n)
----------------------------------------------------------------------------------
* wheel modes r (mass-normalised, viscous modal damping)::

      q_r'' + 2 zeta_r w_r q_r' + w_r^2 q_r = phi_t,r (F_t - F_t0) + phi_n,r (N - N0)

  Contact-point wheel displacement/velocity u_w = sum phi q, v_w = sum phi q'.  The
  static load N0 and the steady creep force F_t0 are carried by the (not modelled) rigid
  wheelset; subtracting them is the same as applying the total forces and starting from the
  static modal deflection, exactly, because the modes are linear.
* rail (optional): a strictly proper rational state-space fit of the frequency-domain rail
  mobility, lateral and vertical, rotated by the contact angle (:mod:`.rail_fit`); the rail
  receives -(F - F0).  Rigid track: rail states absent.
* normal contact: N = hertz_normal_force(delta0 + u_rn - u_wn) -- the full Hertz law
  N ~ delta^(3/2), zero on loss of contact (the creep force then vanishes as well).
* tangential: slip velocity v_s = v0 + v_wt - v_rt (wheel minus rail, v0 = V sin(psi));
  F_t = CreepLaw.force_t(v_x, v_s, N), the instantaneous nonlinear law with N the
  instantaneous normal force.

Tangential contact flexibility (physics.md 4.4)
-----------------------------------------------
The frequency-domain model puts the Mindlin spring k_t in series with the creep element.
In the time domain the creep element is a memoryless force law F(v_s); in series with a
massless spring it gives F' = k_t (F^{-1}(F) - v_rel), which on the falling-friction branch
is a massless negative damper (a real root at +k_t/c ~ 7e4 1/s) and F^{-1} is not even
single-valued in saturation: ill-posed.  A contact mass m_c does not cure it -- m_c s^2 -
c s + k_t has both roots in the right half plane for every m_c, i.e. it introduces a
spurious contact-patch chatter at sqrt(k_t/m_c).  We therefore take the *rigid tangential
contact limit* k_t -> inf for the creep channel (physics.md 4.4, second option): the creep
force is an algebraic function of the structural state, which is well posed (the wheel
contact velocity is a state of mass-bearing modes and the fitted rail mobility has no
feed-through).  Cost of the approximation, measured with the frequency-domain model
(``contact.tangential_stiffness_factor`` 1 -> 100, benchmark, rigid track): limit-cycle
slip amplitudes change by < 1e-6 relative, crossing frequencies by < 0.01 Hz, linear growth
rates by < 1.2 %; the spring does move the growth-phase root frequency (0L4 on rigid
track: root 3144.9 Hz vs crossing 3139 Hz with it), which the time domain therefore does
not show.  The series spring only carries the (small) dynamic creep force, whose
deflection rate w F1/k_t ~ 4e-4 m/s is 0.2 % of the slip amplitude.  The normal Hertz
spring is kept (it is between masses and well posed).

Integration
-----------
The system is not stiff in the sense that matters for implicit methods: the fastest
structural dynamics are the wheel modes (< 6.5 kHz), the Hertz normal contact against the
modal masses (~1 kHz here) and, with a rail fit, its fastest pole (~27 kHz, real).  The
stiffest *nonlinear* part is the passage of the slip through the creep (Kalker) range at a
reversal: local slope K/V ~ 1.15e6 N s/m against a modal mass of 34 kg, rate ~ 3e4 1/s.
All of this is resolved by an explicit embedded Runge-Kutta method with steps of a few us,
which are needed anyway for accuracy at 3 kHz (20+ steps per period) and to follow the
sharp force reversal; an implicit method (Radau/BDF) would need the Jacobian of a
non-smooth force and would not take longer steps at this accuracy.  We use
``scipy.integrate.solve_ivp(method='RK45')`` (Dormand-Prince 5(4), adaptive, dense output)
with rtol 1e-6 and per-component absolute tolerances scaled to the expected amplitudes.
The energy terms (work of the creep force on the relative motion, modal dissipation, power
into the rail) are integrated as extra states so the energy balance is exact to the
integration tolerance rather than to the output sampling.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from ..config import ConfigError, SquealConfig, validate
from ._jit import CACHE
from .contact import hertz_normal_force
from .creep import creep_force_t
from .predictor import Predictor
from .rail_fit import RailStateSpace, fit_track
from .track import make_track
from .wheel import WheelModes, load_wheel_modes

TWO_PI = 2.0 * math.pi


def subset_modes(modes: WheelModes, labels: Optional[Sequence[str]]) -> WheelModes:
    """The modes named in ``labels`` (in file order); all modes for None/empty."""
    if not labels:
        return modes
    missing = [lb for lb in labels if lb not in modes.labels]
    if missing:
        raise ValueError(f'unknown mode label(s) {", ".join(missing)}; the modes file has '
                         f'{", ".join(modes.labels)}')
    idx = [i for i, lb in enumerate(modes.labels) if lb in set(labels)]
    return WheelModes(tuple(modes.labels[i] for i in idx), modes.frequency[idx],
                      modes.damping[idx], modes.nodal_diameters[idx],
                      tuple(modes.family[i] for i in idx), modes.contact_positions,
                      modes.shape_t[idx], modes.shape_n[idx], modes.source, modes.name)


def modes_document(modes: WheelModes) -> dict:
    """A modes-file document (for yaml.safe_dump) holding ``modes``."""
    doc: dict = {'wheel': {'name': modes.name or 'subset'}}
    many = modes.contact_positions.size > 1
    if many:
        doc['contact_positions'] = [float(x) for x in modes.contact_positions]
    doc['modes'] = [{'label': lb, 'family': modes.family[i],
                     'nodal_diameters': int(modes.nodal_diameters[i]),
                     'frequency': float(modes.frequency[i]), 'damping': float(modes.damping[i]),
                     'shape_t': [float(x) for x in modes.shape_t[i]] if many
                     else float(modes.shape_t[i, 0]),
                     'shape_n': [float(x) for x in modes.shape_n[i]] if many
                     else float(modes.shape_n[i, 0])}
                    for i, lb in enumerate(modes.labels)]
    return doc


def amplitude_spectrum(t: np.ndarray, x: np.ndarray, t0: float, t1: float,
                       pad: int = 8) -> Tuple[np.ndarray, np.ndarray]:
    """One-sided 0-pk amplitude spectrum of ``x`` on [t0, t1) (Hann window, zero-padded).

    Scaled so that a sinusoid of amplitude A shows a peak of A (x ``pad`` zero padding keeps
    the scalloping loss of the peak below 0.5 %).  The mean is removed first.
    """
    sel = (t >= t0) & (t < t1)
    y = x[sel] - np.mean(x[sel])
    n = y.size
    if n < 8:
        raise ValueError(f'window [{t0}, {t1}) s holds fewer than 8 samples')
    w = np.hanning(n)
    dt = float(t[1] - t[0])
    nfft = 1 << int(math.ceil(math.log2(n * pad)))
    X = np.fft.rfft(y * w, nfft)
    return np.fft.rfftfreq(nfft, dt), 2.0 * np.abs(X) / np.sum(w)


def spectral_peaks(f: np.ndarray, a: np.ndarray, rel: float = 0.02,
                   min_separation_hz: float = 20.0,
                   max_peaks: int = 12) -> List[Tuple[float, float]]:
    """Local maxima of an amplitude spectrum above ``rel`` x the largest, strongest first."""
    if a.size < 3:
        return []
    loc = np.flatnonzero((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])) + 1
    loc = loc[a[loc] >= rel * a.max()]
    loc = loc[np.argsort(-a[loc])]
    out: List[Tuple[float, float]] = []
    for k in loc:
        if all(abs(f[k] - fp) >= min_separation_hz for fp, _ in out):
            out.append((float(f[k]), float(a[k])))
        if len(out) >= max_peaks:
            break
    return out


@dataclass
class SimulationResult:
    """Time series and derived figures of one time-domain simulation.

    Time series at ``sample_rate`` [Hz]: ``wheel_velocity_t``/``_n`` [m/s] (wheel vibration
    velocity at the contact, contact frame), ``rail_velocity_t``/``_n``, ``slip_velocity``
    [m/s] (total lateral slip, wheel minus rail, includes v0), ``tangential_force`` and
    ``normal_force`` [N] (total forces on the wheel), ``modal_velocity`` (modes, samples)
    [sqrt(kg) m/s]; energy accumulators [J] from the integrated energy states:
    ``work_friction`` (dynamic creep force on the relative tangential motion),
    ``work_normal`` (dynamic normal force on the relative normal motion), ``dissipated_wheel``
    and ``power_into_rail`` integrated (``work_rail``).
    """

    t: np.ndarray
    wheel_velocity_t: np.ndarray
    wheel_velocity_n: np.ndarray
    rail_velocity_t: np.ndarray
    rail_velocity_n: np.ndarray
    slip_velocity: np.ndarray
    tangential_force: np.ndarray
    normal_force: np.ndarray
    modal_velocity: np.ndarray
    work_friction: np.ndarray
    work_normal: np.ndarray
    dissipated_wheel: np.ndarray
    work_rail: np.ndarray
    mode_labels: Tuple[str, ...]
    mode_frequency_hz: np.ndarray
    phi_t: np.ndarray
    steady_slip: float
    steady_force: float
    static_load: float
    track_model: str
    method: str
    n_steps: int
    n_rhs: int
    wall_time_s: float
    rail_fit: Optional[dict] = None
    info: Dict[str, float] = field(default_factory=dict)

    @property
    def sample_rate(self) -> float:
        """Output sampling rate [Hz]."""
        return 1.0 / float(self.t[1] - self.t[0])

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.t[-1])

    def spectrum(self, t0: float, t1: float, signal: str = 'wheel_velocity_t'
                 ) -> Tuple[np.ndarray, np.ndarray]:
        """0-pk amplitude spectrum of a time series on [t0, t1)."""
        return amplitude_spectrum(self.t, getattr(self, signal), t0, t1)

    def stationary_window(self) -> Tuple[float, float]:
        """The paper's windows scaled to the duration: last third (0.5-0.75 s for 0.75 s)."""
        T = self.duration
        return (2.0 * T / 3.0, T)

    def components(self, t0: float, t1: float, signal: str = 'wheel_velocity_t',
                   rel: float = 0.03) -> List[Tuple[float, float]]:
        """(frequency [Hz], 0-pk amplitude) of the spectral peaks on [t0, t1).

        Peaks below ``rel`` x the largest are dropped (3 %: just above the first Hann
        side lobe, -31.5 dB), as are peaks closer than 4 unpadded bins to a stronger one.
        """
        f, a = self.spectrum(t0, t1, signal)
        return spectral_peaks(f, a, rel, max(20.0, 4.0 / (t1 - t0)))

    def envelope(self, window_s: float = 0.005) -> Tuple[np.ndarray, np.ndarray]:
        """Running max of |wheel_velocity_t| over non-overlapping windows (times, values)."""
        n = max(int(round(window_s * self.sample_rate)), 1)
        m = self.t.size // n
        v = np.abs(self.wheel_velocity_t[:m * n]).reshape(m, n).max(axis=1)
        return self.t[:m * n].reshape(m, n)[:, -1], v

    def time_to_limit_cycle(self, fraction: float = 0.9) -> float:
        """First time the envelope reaches ``fraction`` of its stationary level [s] (NaN if
        never)."""
        te, ve = self.envelope()
        t0, _ = self.stationary_window()
        ref = float(np.median(ve[te >= t0])) if np.any(te >= t0) else float(ve[-1])
        hit = np.flatnonzero(ve >= fraction * ref)
        return float(te[hit[0]]) if hit.size and ref > 0 else math.nan

    def settling_time(self, tolerance: float = 0.05, window_s: float = 0.01) -> float:
        """Time after which the envelope stays within +-``tolerance`` of its stationary
        level [s] (NaN if it never settles); stricter than :meth:`time_to_limit_cycle`,
        which only marks the first arrival."""
        te, ve = self.envelope(window_s)
        t0, _ = self.stationary_window()
        if not np.any(te >= t0):
            return math.nan
        ref = float(np.median(ve[te >= t0]))
        out = np.flatnonzero(np.abs(ve - ref) > tolerance * ref)
        if out.size == 0:
            return float(te[0])
        return float(te[out[-1] + 1]) if out[-1] + 1 < te.size else math.nan

    def growth(self) -> float:
        """Ratio of the envelope in the last tenth to that in the first tenth of the run."""
        te, ve = self.envelope()
        n = max(ve.size // 10, 1)
        return float(np.max(ve[-n:]) / max(np.max(ve[:n]), 1e-300))

    def modal_rms(self, t0: float, t1: float) -> np.ndarray:
        """RMS contact-point velocity contributed by each mode, |phi_t| rms(q'), on [t0, t1)."""
        sel = (self.t >= t0) & (self.t < t1)
        return np.abs(self.phi_t) * np.sqrt(np.mean(self.modal_velocity[:, sel] ** 2, axis=1))

    def dominant_mode(self, t0: Optional[float] = None, t1: Optional[float] = None) -> str:
        """Label of the mode with the largest rms contact velocity in the window."""
        if t0 is None:
            t0, t1 = self.stationary_window()
        return self.mode_labels[int(np.argmax(self.modal_rms(t0, t1)))]

    def _cycle_window(self, t0: float, t1: float) -> Tuple[float, float, int]:
        """Sub-window of [t0, t1) between upward zero crossings of the wheel tangential
        velocity (linear interpolation), i.e. a whole number of (quasi-)cycles."""
        sel = np.flatnonzero((self.t >= t0) & (self.t < t1))
        v = self.wheel_velocity_t[sel]
        k = np.flatnonzero((v[:-1] < 0.0) & (v[1:] >= 0.0))
        if k.size < 2:
            return t0, t1, 0
        tt = self.t[sel]
        tc = tt[k] - v[k] * (tt[k + 1] - tt[k]) / (v[k + 1] - v[k])
        return float(tc[0]), float(tc[-1]), int(k.size - 1)

    def energy_balance(self, t0: float, t1: float) -> Dict[str, float]:
        """Mean powers [W] over the whole cycles contained in [t0, t1).

        From the integrated energy states (exact to the integration tolerance):
        ``injected_w`` = work rate of the dynamic creep force on the relative tangential
        motion (wheel minus rail), i.e. the power injected by friction; ``normal_w`` =
        work rate of the dynamic Hertz force (conservative, ~0 over cycles);
        ``dissipated_w`` = wheel modal damping + power flowing into the rail;
        ``imbalance`` = |injected + normal - dissipated| / dissipated.  The window is cut
        at upward zero crossings of the wheel velocity so that the stored energy is
        (nearly) the same at both ends; ``storage_w`` is the residual change of wheel modal
        kinetic + elastic energy per unit time (rigid track: exact bookkeeping).
        """
        a, b, n_cyc = self._cycle_window(t0, t1)
        T = b - a

        def d(x):
            return float(np.interp(b, self.t, x) - np.interp(a, self.t, x)) / T

        inj = d(self.work_friction)
        nor = d(self.work_normal)
        dw = d(self.dissipated_wheel)
        dr = d(self.work_rail)
        dis = dw + dr
        return {'window_s': [a, b], 'cycles': n_cyc,
                'frequency_hz': n_cyc / T if n_cyc else math.nan,
                'injected_w': inj, 'normal_w': nor, 'dissipated_w': dis,
                'dissipated_wheel_w': dw, 'into_rail_w': dr, 'storage_w': inj + nor - dis,
                'imbalance': abs(inj + nor - dis) / max(abs(dis), 1e-300)}

    def summary(self, transient: Optional[Tuple[float, float]] = None,
                stationary: Optional[Tuple[float, float]] = None) -> dict:
        """Figures for reports (JSON-serialisable)."""
        T = self.duration
        tr = transient or (0.0, T / 3.0)
        st = stationary or self.stationary_window()
        comps = self.components(*st)
        slip_comps = self.components(*st, signal='slip_velocity')
        sel = (self.t >= st[0]) & (self.t < st[1])
        v = self.wheel_velocity_t[sel]
        return {
            'modes': list(self.mode_labels), 'track_model': self.track_model,
            'duration_s': T, 'sample_rate_hz': self.sample_rate, 'method': self.method,
            'steps': self.n_steps, 'rhs_evaluations': self.n_rhs,
            'wall_time_s': self.wall_time_s,
            'steady_slip_m_s': self.steady_slip, 'steady_force_n': self.steady_force,
            'transient_window_s': list(tr), 'stationary_window_s': list(st),
            'transient_components': [{'frequency_hz': f, 'amplitude_m_s': a}
                                     for f, a in self.components(*tr)],
            'stationary_components': [{'frequency_hz': f, 'amplitude_m_s': a}
                                      for f, a in comps],
            'stationary_slip_components': [{'frequency_hz': f, 'amplitude_m_s': a}
                                           for f, a in slip_comps],
            'dominant_frequency_hz': comps[0][0] if comps else math.nan,
            'dominant_mode': self.dominant_mode(*st),
            'modal_rms_m_s': dict(zip(self.mode_labels, map(float, self.modal_rms(*st)))),
            'stationary_velocity_0pk_m_s': float(np.max(np.abs(v))) if v.size else math.nan,
            'stationary_velocity_pp_m_s': float(np.ptp(v)) if v.size else math.nan,
            'stationary_velocity_rms_m_s': float(np.sqrt(np.mean(v ** 2))) if v.size
            else math.nan,
            'min_normal_force_n': float(np.min(self.normal_force)),
            'loss_of_contact': bool(np.min(self.normal_force) <= 0.0),
            'slip_reversal': bool(np.min(self.slip_velocity) * self.steady_slip < 0.0),
            'time_to_limit_cycle_s': self.time_to_limit_cycle(),
            'settling_time_5pct_s': self.settling_time(0.05),
            'growth_ratio': self.growth(),
            'energy': self.energy_balance(*st),
            'rail_fit': self.rail_fit,
        }


class TimeDomainModel:
    """Wheel modes + nonlinear Hertz/creep contact + rigid or fitted rail, in the time domain.

    >>> m = TimeDomainModel(modes=['0L2'])            # doctest: +SKIP
    >>> r = m.simulate(0.2)                           # doctest: +SKIP
    >>> r.components(0.1, 0.2)[0]                     # doctest: +SKIP
    (677.., 0.224..)
    """

    def __init__(self, config: Optional[SquealConfig] = None,
                 modes: Optional[Sequence[str]] = None, *,
                 wheel_modes: Optional[WheelModes] = None,
                 rail_fit: Optional[RailStateSpace] = None, rail_pairs: int = 7):
        self.config = cfg = validate(SquealConfig() if config is None else config)
        base = load_wheel_modes(cfg.wheel.modes_file or None) if wheel_modes is None \
            else wheel_modes
        # the operating point (contact, creep law, linearisation, contact-frame shapes) is
        # built by the frequency-domain predictor: one definition for both methods
        self.predictor = Predictor(cfg, wheel_modes=subset_modes(base, modes))
        self.modes = self.predictor.modes
        op = self.predictor.operating_point()
        kin = op.kinematics
        self.hertz, self.creep, self.linearisation = op.hertz, op.creep, op.linearisation
        self.v_x, self.v0 = op.linearisation.v_x, op.linearisation.v0
        self.N0 = float(kin.normal_load)
        self.F0 = float(self.creep.force_t(self.v_x, self.v0, self.N0))
        self.phi_t, self.phi_n = op.point.phi_t, op.point.phi_n
        self.angle = float(kin.contact_angle)
        if cfg.track.model != 'rigid' and cfg.rail.contact_height * cfg.rail.contact_offset:
            raise ConfigError('rail.contact_offset', cfg.rail.contact_offset,
                              'the rail roll cross mobility (contact_height x contact_offset '
                              '!= 0) is not represented in the time-domain rail fit')
        self.track_model = cfg.track.model
        if cfg.track.model == 'rigid':
            self.rail = None
        else:
            self.rail = rail_fit if rail_fit is not None else fit_track(
                make_track(cfg.rail, cfg.track, cfg.solver.min_frequency,
                           cfg.solver.max_frequency),
                cfg.solver.min_frequency, cfg.solver.max_frequency, rail_pairs)
        self._assemble()

    # -- state-space assembly ---------------------------------------------------------------
    def _assemble(self) -> None:
        n = self.modes.frequency.size
        self.n_modes = n
        w = self.modes.omega
        self._w2 = w * w
        self._2zw = 2.0 * self.modes.damping * w
        if self.rail is None:
            self._nl = self._nv = 0
            self._Ar = np.zeros((0, 0))
            self._Bl = self._Bv = self._Cl = self._Cv = np.zeros(0)
        else:
            Al, Bl, Cl = self.rail.lateral.state_space()
            Av, Bv, Cv = self.rail.vertical.state_space()
            self._nl, self._nv = Bl.size, Bv.size
            self._Ar = np.zeros((self._nl + self._nv,) * 2)
            self._Ar[:self._nl, :self._nl] = Al
            self._Ar[self._nl:, self._nl:] = Av
            self._Bl, self._Bv, self._Cl, self._Cv = Bl, Bv, Cl, Cv
        nr = self._nl + self._nv
        # layout: q (n), p (n), rail x (nr), u_ry, u_rz, W_fric, W_norm, D_wheel, W_rail
        self._iq = slice(0, n)
        self._ip = slice(n, 2 * n)
        self._ix = slice(2 * n, 2 * n + nr)
        self._iu = 2 * n + nr
        self._ie = self._iu + 2
        self.n_states = self._ie + 4
        c, s = math.cos(self.angle), math.sin(self.angle)
        f64 = np.ascontiguousarray
        self._rhs_args = (
            n, self._nl, self._nv, f64(self._w2, dtype=float), f64(self._2zw, dtype=float),
            f64(self.phi_t, dtype=float), f64(self.phi_n, dtype=float),
            f64(self._Ar, dtype=float), f64(self._Bl, dtype=float), f64(self._Bv, dtype=float),
            f64(self._Cl, dtype=float), f64(self._Cv, dtype=float),
            np.array([c, s, self.hertz.delta, self.hertz.k_n, self.F0, self.N0, self.v0,
                      self.v_x], dtype=float),
            np.array(self.creep.kernel_args, dtype=float))

    def _rail_out(self, x: np.ndarray) -> Tuple[float, float]:
        """Rail (lateral y, vertical z) velocities from the rail states."""
        if self.rail is None:
            return 0.0, 0.0
        return float(self._Cl @ x[:self._nl]), float(self._Cv @ x[self._nl:])

    def contact_forces(self, u_wn, v_wt, u_rn, v_rt):
        """Total (F_t, N) on the wheel for contact displacements/velocities (vectorised)."""
        N = hertz_normal_force(self.hertz.delta + np.asarray(u_rn) - np.asarray(u_wn),
                               self.hertz.k_n, self.hertz.delta)
        v_s = self.v0 + np.asarray(v_wt) - np.asarray(v_rt)
        F = self.creep.force_t(self.v_x, v_s, N)  # zero on loss of contact (N = 0)
        return F, N, v_s

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """Time derivative of the state (compiled: see :func:`_rhs`)."""
        return _rhs(y, *self._rhs_args)

    def initial_state(self, perturbation: float = 1e-3) -> np.ndarray:
        """Steady state plus a tangential wheel velocity ``perturbation`` [m/s] at the
        contact, spread over the modes in proportion to phi_t (minimum-norm split)."""
        y = np.zeros(self.n_states)
        ph = self.phi_t if np.any(self.phi_t != 0) else self.phi_n
        y[self._ip] = perturbation * ph / float(ph @ ph)
        return y

    def simulate(self, duration: float = 0.75, sample_rate: float = 32768.0,
                 perturbation: float = 1e-3, rtol: float = 1e-6, method: str = 'RK45',
                 max_step: Optional[float] = None) -> SimulationResult:
        """Integrate from the perturbed steady state over ``duration`` [s]."""
        if duration <= 0:
            raise ValueError('duration must be > 0')
        n_out = int(math.floor(duration * sample_rate)) + 1
        t_eval = np.arange(n_out) / sample_rate
        y0 = self.initial_state(perturbation)
        # absolute tolerances scaled to the expected vibration levels (0.2 m/s at the contact)
        vscale = 0.25
        atol = np.empty(self.n_states)
        inv = 1.0 / np.maximum(np.abs(self.phi_t) + np.abs(self.phi_n), 1e-3)
        atol[self._ip] = 1e-6 * vscale * inv
        atol[self._iq] = atol[self._ip] / self.modes.omega
        if self.rail is not None:
            atol[self._ix] = 1e-9
        atol[self._iu:self._iu + 2] = 1e-12
        atol[self._ie:] = 1e-6
        # a quarter period of the highest wheel mode caps the step (the error controller
        # alone may step over a mode that is still at the perturbation level); the fast
        # real poles of a rail fit only limit the step through RK45's stability region
        ms = max_step if max_step is not None else 0.25 / float(self.modes.frequency.max())
        t_start = time.perf_counter()
        sol = solve_ivp(self.rhs, (0.0, float(t_eval[-1])), y0, method=method, t_eval=t_eval,
                        rtol=rtol, atol=atol, max_step=ms)
        wall = time.perf_counter() - t_start
        if not sol.success:
            raise RuntimeError(f'time integration failed: {sol.message}')
        Y = sol.y
        q, p, x = Y[self._iq], Y[self._ip], Y[self._ix]
        c, s = math.cos(self.angle), math.sin(self.angle)
        v_wt, v_wn = self.phi_t @ p, self.phi_n @ p
        u_wn = self.phi_n @ q
        if self.rail is None:
            vry = vrz = np.zeros_like(v_wt)
        else:
            vry, vrz = self._Cl @ x[:self._nl], self._Cv @ x[self._nl:]
        ury, urz = Y[self._iu], Y[self._iu + 1]
        v_rt, v_rn = c * vry + s * vrz, -s * vry + c * vrz
        F, N, v_s = self.contact_forces(u_wn, v_wt, -s * ury + c * urz, v_rt)
        e = self._ie
        # solve_ivp does not count steps; Dormand-Prince RK45 uses 6 new evaluations per
        # step (FSAL), DOP853 12; other methods: report the RHS count only
        per_step = {'RK45': 6, 'DOP853': 12}.get(method)
        n_steps = int(sol.nfev // per_step) if per_step else -1
        return SimulationResult(
            t=sol.t, wheel_velocity_t=v_wt, wheel_velocity_n=v_wn, rail_velocity_t=v_rt,
            rail_velocity_n=v_rn, slip_velocity=v_s, tangential_force=F, normal_force=N,
            modal_velocity=p, work_friction=Y[e], work_normal=Y[e + 1],
            dissipated_wheel=Y[e + 2], work_rail=Y[e + 3], mode_labels=self.modes.labels,
            mode_frequency_hz=self.modes.frequency.copy(), phi_t=self.phi_t.copy(),
            steady_slip=self.v0, steady_force=self.F0, static_load=self.N0,
            track_model=self.track_model, method=method, n_steps=n_steps,
            n_rhs=int(sol.nfev), wall_time_s=wall,
            rail_fit=self.rail.summary() if self.rail is not None else None,
            info={'max_step_s': ms, 'rtol': rtol, 'perturbation_m_s': perturbation})


@njit(cache=CACHE)
def _rhs(y, n, nl, nv, w2, zw2, phi_t, phi_n, Ar, Bl, Bv, Cl, Cv, const, creep):
    """State derivative of :class:`TimeDomainModel` (equations in the module docstring).

    Layout of ``y``: q (n), p (n), rail states (nl lateral, nv vertical), rail
    displacements u_ry, u_rz, then the energy accumulators W_fric, W_norm, D_wheel,
    W_rail.  ``const`` = (cos, sin of the contact angle, delta0, k_n, F_t0, N0, v0, v_x);
    ``creep`` = :attr:`.creep.CreepLaw.kernel_args`.  The contact laws are the compiled
    ufuncs :func:`.contact.hertz_normal_force` and :func:`.creep.creep_force_t`, called
    here with scalars: the same definitions as the frequency-domain model's.
    """
    c, s, delta0, k_n, F0, N0, v0, v_x = (const[0], const[1], const[2], const[3],
                                          const[4], const[5], const[6], const[7])
    u_wn = 0.0
    v_wt = 0.0
    v_wn = 0.0
    for r in range(n):
        u_wn += phi_n[r] * y[r]
        v_wt += phi_t[r] * y[n + r]
        v_wn += phi_n[r] * y[n + r]
    x0 = 2 * n
    nr = nl + nv
    vry = 0.0
    vrz = 0.0
    for i in range(nl):
        vry += Cl[i] * y[x0 + i]
    for i in range(nv):
        vrz += Cv[i] * y[x0 + nl + i]
    iu = x0 + nr
    v_rt = c * vry + s * vrz
    v_rn = -s * vry + c * vrz
    u_rn = -s * y[iu] + c * y[iu + 1]
    d = delta0 + u_rn - u_wn
    if d > 0.0:  # in contact: Hertz normal force, creep force at the instantaneous slip
        N = hertz_normal_force(d, k_n, delta0)
        F = creep_force_t(v_x, v0 + v_wt - v_rt, N, creep[0], creep[1], creep[2],
                          creep[3], creep[4], creep[5], creep[6])
    else:  # loss of contact: no force at all
        N = 0.0
        F = 0.0
    dF = F - F0
    dN = N - N0
    dy = np.empty_like(y)
    dissipation = 0.0
    for r in range(n):
        p = y[n + r]
        dy[r] = p
        dy[n + r] = -zw2[r] * p - w2[r] * y[r] + phi_t[r] * dF + phi_n[r] * dN
        dissipation += zw2[r] * p * p
    if nr > 0:
        fy = -(c * dF - s * dN)  # force on the rail, (y, z)
        fz = -(s * dF + c * dN)
        for i in range(nr):
            acc = 0.0
            for j in range(nr):
                acc += Ar[i, j] * y[x0 + j]
            dy[x0 + i] = acc
        for i in range(nl):
            dy[x0 + i] += Bl[i] * fy
        for i in range(nv):
            dy[x0 + nl + i] += Bv[i] * fz
    dy[iu] = vry
    dy[iu + 1] = vrz
    e = iu + 2
    dy[e] = dF * (v_wt - v_rt)  # creep force work on the relative tangential motion
    dy[e + 1] = dN * (v_wn - v_rn)
    dy[e + 2] = dissipation
    dy[e + 3] = -(dF * v_rt + dN * v_rn)  # power into the rail
    return dy


def simulate(config: Optional[SquealConfig] = None, modes: Optional[Sequence[str]] = None,
             duration: float = 0.75, **kwargs) -> SimulationResult:
    """Build a :class:`TimeDomainModel` and run it (keyword arguments go to ``simulate``)."""
    return TimeDomainModel(config, modes).simulate(duration, **kwargs)
