"""The predictor node's input rules, in one place: used by the node and by the offline
validation (``squeal-validate``), so that both turn the same messages into the same
prediction inputs.

A message is parsed by name (:mod:`.conversions`), checked against the parameter ranges
(``Predictor.check_inputs``) and against its age (``inputs.timeout``); the measured fields
are stored and overlay the ``kinematics.*`` / ``friction.*`` parameters; a friction estimate
older than ``inputs.friction_timeout`` gives way to the parameters again.  Times are
nanoseconds of the node clock (bag time under ``use_sim_time``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Dict, Optional, Tuple

from ..config import SquealConfig
from ..model import FrictionState, Kinematics, Predictor
from . import conversions as conv

KINEMATICS_TOPIC = 'squeal/kinematics'
FRICTION_TOPIC = 'squeal/friction'


def stamp_ns(stamp) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


@dataclass(frozen=True)
class StoredInput:
    """Measured fields of one accepted message, its stamp and its arrival [ns]."""

    values: Dict[str, float]
    stamp_ns: int
    received_ns: int

    @property
    def measured(self) -> Tuple[str, ...]:
        """Names of the model fields this message measured."""
        return tuple(self.values)


class InputState:
    """Latest accepted kinematics and friction, and the rules that accept them."""

    def __init__(self, timeout: float = 1.0, friction_timeout: float = 10.0):
        self.timeout = float(timeout)  # s, 0 = no staleness check
        self.friction_timeout = float(friction_timeout)  # s, 0 = never falls back
        self.latest: Dict[str, Optional[StoredInput]] = {KINEMATICS_TOPIC: None,
                                                         FRICTION_TOPIC: None}
        # memo of the inputs built last: (config, stored input, result), by identity
        self._defaults: tuple = (None, None, None)
        self._memo: Dict[str, tuple] = {}

    def reset(self) -> None:
        """Forget all inputs (e.g. at cleanup)."""
        self.latest = {KINEMATICS_TOPIC: None, FRICTION_TOPIC: None}
        self._memo = {}

    def defaults(self, cfg: SquealConfig) -> Tuple[Kinematics, FrictionState]:
        """The ``kinematics.*`` and ``friction.*`` parameters as inputs (built once per
        configuration)."""
        if self._defaults[0] is not cfg:
            self._defaults = (cfg, Kinematics.from_config(cfg.kinematics),
                              FrictionState.from_config(cfg.friction))
        return self._defaults[1], self._defaults[2]

    def _overlay(self, topic: str, cfg: SquealConfig, base, inp: Optional[StoredInput]):
        """``base`` with the measured fields of ``inp`` (memoised: the node and the
        validation ask for the same inputs several times per update)."""
        if inp is None:
            return base
        memo = self._memo.get(topic)
        if memo is not None and memo[0] is cfg and memo[1] is inp:
            return memo[2]
        value = replace(base, **inp.values)
        self._memo[topic] = (cfg, inp, value)
        return value

    def parse(self, topic: str, msg, predictor: Predictor, now_ns: int) -> StoredInput:
        """Validated :class:`StoredInput` from one JointState; ConfigError names the field.

        A zero ``header.stamp`` means "now"; a stamp older than ``timeout`` is refused
        (stale), checked only once the clock runs (``now_ns`` > 0).
        """
        cfg = predictor.config
        kin0, fr0 = self.defaults(cfg)
        if topic == KINEMATICS_TOPIC:
            value, measured = conv.kinematics_from_joint_state(msg, kin0, topic)
            predictor.check_inputs(value, self.friction(now_ns, cfg)[0])
        elif topic == FRICTION_TOPIC:
            value, measured = conv.friction_from_joint_state(msg, fr0, topic)
            predictor.check_inputs(self.kinematics(cfg), value)
        else:
            raise ValueError(f'not an input topic: {topic}')
        ns = stamp_ns(msg.header.stamp)
        if ns and now_ns and self.timeout > 0:
            age = (now_ns - ns) * 1e-9
            if age > self.timeout:
                raise conv.InputError(f'{topic}.header.stamp', round(age, 6),
                                      f'stale: message is {age:.3g} s old '
                                      f'(inputs.timeout = {self.timeout:g} s)')
        stored = StoredInput({f: getattr(value, f) for f in measured}, ns or now_ns, now_ns)
        # once accepted, the inputs built from it are ``value`` itself (same defaults, same
        # fields): the predictor then sees the objects it has just checked
        self._memo[topic] = (cfg, stored, value)
        return stored

    def accept(self, topic: str, inp: StoredInput) -> None:
        """Store an accepted input as the latest of its topic."""
        self.latest[topic] = inp

    def kinematics(self, cfg: SquealConfig) -> Kinematics:
        """Measured kinematics over the current ``kinematics.*`` parameters."""
        return self._overlay(KINEMATICS_TOPIC, cfg, self.defaults(cfg)[0],
                             self.latest[KINEMATICS_TOPIC])

    def friction(self, now_ns: int, cfg: SquealConfig) -> Tuple[FrictionState, bool]:
        """(friction state, measured?): the parameters once the estimate is too old."""
        fr = self.latest[FRICTION_TOPIC]
        limit = self.friction_timeout
        base = self.defaults(cfg)[1]
        if fr is None or (limit > 0 and (now_ns - fr.received_ns) * 1e-9 > limit):
            return base, False
        return self._overlay(FRICTION_TOPIC, cfg, base, fr), True

    def output_stamp_ns(self, now_ns: int) -> int:
        """Stamp of the outputs: the newest stamp of the inputs in use (else now)."""
        stamps = [i.stamp_ns for i in self.latest.values() if i is not None]
        return max(stamps) if stamps else now_ns
