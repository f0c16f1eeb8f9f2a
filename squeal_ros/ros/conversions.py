"""Message conversions: ``sensor_msgs/JointState`` <-> model inputs, predictions -> messages.

Inputs are name-keyed: each ``name[i]`` / ``position[i]`` pair of a JointState sets one
field; names that are not present keep the default passed in (the ``kinematics.*`` /
``friction.*`` parameters).  ``velocity`` and ``effort`` are ignored but, when not empty,
must have the length of ``name`` (the JointState convention).

Kinematics names (``squeal/kinematics``): ``rolling_speed`` [m/s], ``angle_of_attack``
[rad], ``curve_radius`` [m], ``normal_load`` [N], ``lateral_contact_position`` [m],
``contact_angle`` [rad], ``longitudinal_creepage`` [-].

Friction names (``squeal/friction``): ``friction_coefficient`` [-] (the static coefficient
mu_s), ``dynamic_ratio`` [-], ``decay`` [s/m].  The law itself is the ``friction.law``
parameter.

Per-mode output (``squeal/modes``): ``name`` = wheel mode label, ``position`` = frequency
[Hz], ``velocity`` = growth rate [1/s], ``effort`` = limit-cycle vibration velocity amplitude
at the contact [m/s, 0-peak] (NaN where no limit cycle was found).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray, MultiArrayDimension

from ..config import ConfigError
from ..model import FrictionState, Kinematics, Prediction

KINEMATICS_NAMES: Dict[str, str] = {f.name: f.name for f in dataclasses.fields(Kinematics)}
FRICTION_NAMES: Dict[str, str] = {'friction_coefficient': 'static_coefficient',
                                  'dynamic_ratio': 'dynamic_ratio', 'decay': 'decay'}


class InputError(ConfigError):
    """An input message that cannot be used: names the field, the value and the reason."""


def _values(msg: JointState, names: Mapping[str, str], topic: str,
            prefix: str) -> Dict[str, float]:
    """``{model field: value}`` from a JointState, with length/name/finiteness checks."""
    n = len(msg.name)
    if len(msg.position) != n:
        raise InputError(f'{topic}.position', len(msg.position),
                         f'has {len(msg.position)} entries for {n} names')
    for arr in ('velocity', 'effort'):
        m = len(getattr(msg, arr))
        if m not in (0, n):
            raise InputError(f'{topic}.{arr}', m, f'has {m} entries for {n} names '
                             '(must be empty or match name)')
    out: Dict[str, float] = {}
    for name, value in zip(msg.name, msg.position):
        field = names.get(name)
        if field is None:
            raise InputError(f'{topic}.name', name, 'unknown name; expected any of '
                             + ', '.join(names))
        if field in out:
            raise InputError(f'{topic}.name', name, 'duplicated name')
        value = float(value)
        if not math.isfinite(value):
            raise InputError(f'{prefix}.{field}', value, f'{name} must be finite')
        out[field] = value
    return out


def kinematics_from_joint_state(msg: JointState, defaults: Kinematics,
                                topic: str = 'squeal/kinematics'
                                ) -> Tuple[Kinematics, Tuple[str, ...]]:
    """Kinematics from a JointState (missing names: ``defaults``) and the measured fields.

    Raises :class:`InputError` for mismatched lengths, unknown or duplicated names and
    NaN/inf values.  Ranges are checked by ``Predictor.check_inputs``.
    """
    vals = _values(msg, KINEMATICS_NAMES, topic, 'kinematics')
    return dataclasses.replace(defaults, **vals), tuple(vals)


def friction_from_joint_state(msg: JointState, defaults: FrictionState,
                              topic: str = 'squeal/friction'
                              ) -> Tuple[FrictionState, Tuple[str, ...]]:
    """Friction state from a JointState (missing names: ``defaults``) and the measured fields."""
    vals = _values(msg, FRICTION_NAMES, topic, 'friction')
    return dataclasses.replace(defaults, **vals), tuple(vals)


def _joint_state(values: Sequence[Tuple[str, float]], stamp: Optional[Time],
                 frame_id: str) -> JointState:
    msg = JointState()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.name = [n for n, _ in values]
    msg.position = [float(v) for _, v in values]
    return msg


def _fields_joint_state(obj, names: Mapping[str, str], fields: Optional[Sequence[str]],
                        stamp: Optional[Time], frame_id: str) -> JointState:
    """JointState of the model fields of ``obj`` under their message names ``names``."""
    chosen = list(names) if fields is None else list(fields)
    return _joint_state([(n, getattr(obj, names[n])) for n in chosen], stamp, frame_id)


def kinematics_to_joint_state(kin: Kinematics, stamp: Optional[Time] = None,
                              frame_id: str = '',
                              fields: Optional[Sequence[str]] = None) -> JointState:
    """JointState for ``squeal/kinematics`` (all fields, or only ``fields``)."""
    return _fields_joint_state(kin, KINEMATICS_NAMES, fields, stamp, frame_id)


def friction_to_joint_state(fr: FrictionState, stamp: Optional[Time] = None,
                            frame_id: str = '',
                            fields: Optional[Sequence[str]] = None) -> JointState:
    """JointState for ``squeal/friction`` (all numeric fields, or only ``fields``)."""
    return _fields_joint_state(fr, FRICTION_NAMES, fields, stamp, frame_id)


def unstable_frequencies_msg(pred: Prediction) -> Float64MultiArray:
    """Unstable frequencies [Hz], ascending (empty when stable)."""
    freqs = sorted(float(f) for f in pred.frequencies_hz)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='frequency_hz', size=len(freqs),
                                          stride=len(freqs))]
    msg.data = freqs
    return msg


def sound_power_level_msg(pred: Prediction) -> Float64:
    """Conservative sound power level [dB re 1 pW] (NaN when stable)."""
    return Float64(data=float(pred.sound_power_level_db))


def modes_msg(pred: Prediction, stamp: Optional[Time] = None,
              frame_id: str = '') -> JointState:
    """One entry per unstable frequency (ascending): mode, Hz, 1/s, m/s."""
    msg = JointState()
    if stamp is not None:
        msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    items = sorted(pred.unstable, key=lambda u: u.frequency_hz)
    msg.name = [str(u.mode) for u in items]
    msg.position = [float(u.frequency_hz) for u in items]
    msg.velocity = [float(u.growth_rate_per_s) for u in items]
    msg.effort = [float(u.amplitude_m_s) for u in items]
    return msg


def alarm_msg(pred: Prediction) -> Bool:
    """True when squeal is predicted."""
    return Bool(data=bool(pred.squeal))


def modes_from_msg(msg: JointState) -> List[Dict[str, float]]:
    """Decode a ``squeal/modes`` message into dicts (mode, frequency_hz, growth, amplitude)."""
    return [{'mode': n, 'frequency_hz': p, 'growth_rate_per_s': v, 'amplitude_m_s': e}
            for n, p, v, e in zip(msg.name, msg.position, msg.velocity, msg.effort)]
