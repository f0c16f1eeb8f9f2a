"""``squeal_predictor``: lifecycle node that predicts curve squeal from live inputs.

Inputs (``sensor_msgs/JointState``, sensor-data QoS, overridable through
``qos_overrides.<topic>.subscription.*``):

* ``squeal/kinematics``: ``rolling_speed`` [m/s], ``angle_of_attack`` [rad], ``curve_radius``
  [m], ``normal_load`` [N], ``lateral_contact_position`` [m], ``contact_angle`` [rad],
  ``longitudinal_creepage`` [-] in ``name``/``position``;
* ``squeal/friction``: ``friction_coefficient`` [-], ``dynamic_ratio`` [-], ``decay`` [s/m].

Names that are not sent fall back to the ``kinematics.*`` / ``friction.*`` parameters.

Outputs (reliable, depth 10; ``squeal/modes`` carries the ``header.stamp`` of the newest
input used, the std_msgs outputs have no header and are published together with it):

* ``squeal/unstable_frequencies`` (``std_msgs/Float64MultiArray``): Hz, ascending, empty when
  stable;
* ``squeal/sound_power_level`` (``std_msgs/Float64``): dB re 1 pW, NaN when stable;
* ``squeal/modes`` (``sensor_msgs/JointState``): ``name`` = mode label, ``position`` =
  frequency [Hz], ``velocity`` = growth rate [1/s], ``effort`` = limit-cycle amplitude [m/s];
* ``squeal/alarm`` (``std_msgs/Bool``, reliable + transient_local, depth 1);
* ``/diagnostics``: ``"<node>: inputs"``, ``"<node>: prediction"``, ``"<node>: solver"``.

Scheduling: the input subscriptions keep a queue of one sample; a callback stores the latest
message and predicts at once if the last prediction is at least 1/``solver.max_rate`` old,
otherwise a steady-clock timer runs the next prediction at the next allowed slot, on the
newest complete state.  Messages overwritten while waiting are counted as ``dropped``;
samples replaced in the DDS queue of one are not seen by the node (compare ``received``
with the publisher's count).  The node never falls behind its inputs.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections import deque
from dataclasses import asdict
from typing import Any, Dict, Optional

from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, Float64MultiArray

from ..config import ConfigError, SquealConfig
from ..model import Prediction, Predictor
from . import conversions as conv
from . import process
from .diagnostics import ERROR, OK, WARN, DiagnosticsUpdater
from .inputs import FRICTION_TOPIC, KINEMATICS_TOPIC, InputState, stamp_ns
from .parameters import config_from_node, declare_parameters, node_values, staged_config

OUTPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
# sensor-data QoS with a queue of one: the node always works on the latest input; a
# deeper queue would make it answer stale samples when inputs outpace predictions
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=qos_profile_sensor_data.reliability,
                       durability=qos_profile_sensor_data.durability)
ALARM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)


class SquealPredictorNode(LifecycleNode):
    """Curve squeal predictor as a managed (lifecycle) node; see the module docstring."""

    def __init__(self, node_name: str = 'squeal_predictor', *,
                 config: Optional[SquealConfig] = None, **kwargs: Any):
        super().__init__(node_name, **kwargs)
        self._lock = threading.RLock()
        self._model_lock = threading.Lock()
        declare_parameters(self, config)  # ConfigError if the overrides are invalid
        self._cfg: SquealConfig = config_from_node(self)
        self._node_params: Dict[str, Any] = node_values(
            self, ('autostart', 'inputs.timeout', 'inputs.friction_timeout'))
        self._predictor: Optional[Predictor] = None
        self._staged = None
        self._pubs: Dict[str, Any] = {}
        self._subs = []
        self._tick_timer = None
        self._tick_lock = threading.Lock()  # one tick at a time, whoever triggers it
        self._last_tick = 0.0  # time.monotonic() of the last prediction tick
        self._active = False
        self._reset_state()
        self._inputs_group = MutuallyExclusiveCallbackGroup()
        self._solver_group = MutuallyExclusiveCallbackGroup()
        self.diagnostics = DiagnosticsUpdater(self, hardware_id=self.get_fully_qualified_name(),
                                              period=None)
        self._diag_timer = self.create_timer(1.0, self._periodic_diagnostics,
                                             callback_group=self._inputs_group,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.add_post_set_parameters_callback(self._post_set_parameters)
        self._set_idle_diagnostics('unconfigured')
        if self._node_params['autostart']:
            if self.trigger_configure() == TransitionCallbackReturn.SUCCESS:
                self.trigger_activate()

    # ------------------------------------------------------------------ state
    def _reset_state(self) -> None:
        with self._lock:
            self._pending: Dict[str, Optional[JointState]] = {KINEMATICS_TOPIC: None,
                                                              FRICTION_TOPIC: None}
            # latest accepted inputs and the rules that accept them (shared with
            # squeal-validate, which applies them to recorded messages)
            self._state = InputState(self._node_params['inputs.timeout'],
                                     self._node_params['inputs.friction_timeout'])
            self._errors: Dict[str, str] = {}
            # steady-clock receive times of the last messages, for the input rates
            self._rx_times = {KINEMATICS_TOPIC: deque(maxlen=20),
                              FRICTION_TOPIC: deque(maxlen=20)}
            self._repredict = False
            self._activated_ns = 0
            self.counts = {'received': 0, 'accepted': 0, 'rejected': 0, 'dropped': 0,
                           'ignored_inactive': 0, 'predictions': 0, 'failures': 0}
            self._compute_ms = []
            self.last_prediction: Optional[Prediction] = None

    @property
    def config(self) -> SquealConfig:
        """The configuration currently in use."""
        return self._cfg

    @property
    def predictor(self) -> Optional[Predictor]:
        """The predictor (None unless configured)."""
        return self._predictor

    @property
    def lifecycle_state(self) -> str:
        """Label of the current lifecycle state ('unconfigured', 'inactive', 'active', ...)."""
        return self._state_machine.current_state[1]

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        try:
            cfg = config_from_node(self)
            predictor = Predictor(cfg)
        except Exception as exc:  # ConfigError or a modes file that cannot be read
            self.get_logger().error(f'configure failed: {exc}')
            self.diagnostics.set('solver', ERROR, f'configure failed: {exc}')
            return TransitionCallbackReturn.FAILURE
        with self._model_lock:
            self._cfg, self._predictor = cfg, predictor
        self._reset_state()
        self._pubs = {
            'frequencies': self.create_lifecycle_publisher(
                Float64MultiArray, 'squeal/unstable_frequencies', OUTPUT_QOS),
            'level': self.create_lifecycle_publisher(
                Float64, 'squeal/sound_power_level', OUTPUT_QOS),
            'modes': self.create_lifecycle_publisher(JointState, 'squeal/modes', OUTPUT_QOS),
            'alarm': self.create_lifecycle_publisher(Bool, 'squeal/alarm', ALARM_QOS),
        }
        qos_opts = QoSOverridingOptions.with_default_policies
        self._subs = [
            self.create_subscription(JointState, topic, self._make_callback(topic),
                                     INPUT_QOS,
                                     qos_overriding_options=qos_opts(),
                                     callback_group=self._inputs_group)
            for topic in (KINEMATICS_TOPIC, FRICTION_TOPIC)]
        self._set_idle_diagnostics('inactive')
        self.get_logger().info('configured')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        ret = super().on_activate(state)
        with self._lock:
            self._activated_ns = self._now_ns()
            self._active = True
        self._start_tick_timer()
        self._set_idle_diagnostics('active')
        self._periodic_diagnostics()
        self.get_logger().info('active')
        return ret

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        with self._lock:
            self._active = False
            # inputs waiting for a prediction belong to the session that ends here
            self._pending = {KINEMATICS_TOPIC: None, FRICTION_TOPIC: None}
            self._repredict = False
        self._stop_tick_timer()
        ret = super().on_deactivate(state)
        self._set_idle_diagnostics('inactive')
        return ret

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self._set_idle_diagnostics('unconfigured')
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._release()
        self._set_idle_diagnostics('finalized')
        return TransitionCallbackReturn.SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.get_logger().error(f'error in state {state.label}; releasing the model')
        self._release()
        return TransitionCallbackReturn.SUCCESS

    def _release(self) -> None:
        with self._lock:
            self._active = False
        self._stop_tick_timer()
        for sub in self._subs:
            self.destroy_subscription(sub)
        self._subs = []
        for pub in self._pubs.values():
            self.destroy_lifecycle_publisher(pub)
        self._pubs = {}
        with self._model_lock:
            self._predictor = None
        self._reset_state()

    def _start_tick_timer(self) -> None:
        """Create the (idle) rate-limit timer; inputs arm it, an idle tick disarms it."""
        self._stop_tick_timer()
        period = 1.0 / self._cfg.solver.max_rate
        self._tick_timer = self.create_timer(period, self._tick,
                                             callback_group=self._solver_group,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._tick_timer.cancel()

    def _schedule_tick(self) -> None:
        """Predict now if the rate cap allows, else arm the timer for the next slot."""
        timer = self._tick_timer
        if timer is None:
            return
        if time.monotonic() - self._last_tick >= 1.0 / self._cfg.solver.max_rate:
            self._tick()
        elif timer.is_canceled():
            timer.reset()

    def _stop_tick_timer(self) -> None:
        if self._tick_timer is not None:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = None

    def destroy_node(self):
        """Release the model, timers and the diagnostics publisher, then the node."""
        try:
            self._release()
            self.diagnostics.destroy()
        except Exception:
            pass
        return super().destroy_node()

    # ------------------------------------------------------------------ parameters
    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            staged = staged_config(self._cfg, params)
            predictor = None
            if staged.model_changed:
                with self._model_lock:
                    if self._predictor is not None:
                        predictor = self._predictor.reconfigured(staged.config)
        except ConfigError as exc:
            self._staged = None
            return SetParametersResult(successful=False, reason=str(exc))
        except Exception as exc:  # the model could not be rebuilt with these values
            self._staged = None
            return SetParametersResult(successful=False,
                                       reason=f'cannot rebuild the model: {exc}')
        self._staged = (staged, predictor)
        return SetParametersResult(successful=True)

    def _post_set_parameters(self, params) -> None:
        staged = self._staged
        self._staged = None
        if staged is None:
            return
        change, predictor = staged
        old_rate = self._cfg.solver.max_rate
        with self._model_lock:
            self._cfg = change.config
            if predictor is not None:
                self._predictor = predictor
        self._node_params.update(change.node_values)
        with self._lock:
            self._state.timeout = self._node_params['inputs.timeout']
            self._state.friction_timeout = self._node_params['inputs.friction_timeout']
        if change.model_changed:
            self.get_logger().info('parameters changed: ' + ', '.join(change.model_changed))
        if self._tick_timer is not None and change.config.solver.max_rate != old_rate:
            self._start_tick_timer()
        with self._lock:
            repredict = bool(change.model_changed and self._active
                             and any(self._state.latest.values()))
            self._repredict = self._repredict or repredict
            waiting = any(m is not None for m in self._pending.values())
        if repredict or waiting:  # a new rate timer starts idle: re-arm it for waiting work
            self._schedule_tick()

    # ------------------------------------------------------------------ inputs
    def _make_callback(self, topic: str):
        def callback(msg: JointState) -> None:
            with self._lock:
                self.counts['received'] += 1
                if not self._active:
                    self.counts['ignored_inactive'] += 1
                    return
                if self._pending[topic] is not None:
                    self.counts['dropped'] += 1
                self._pending[topic] = msg
                self._rx_times[topic].append(time.monotonic())
            self._schedule_tick()
        return callback

    # ------------------------------------------------------------------ prediction
    def _tick(self) -> None:
        # input callbacks, the timer and parameter sets may all trigger a tick; with a
        # multi-threaded executor they could overlap: a busy tick leaves the work to the
        # armed timer instead of running a second prediction concurrently
        if not self._tick_lock.acquire(blocking=False):
            if self._tick_timer is not None and self._tick_timer.is_canceled():
                self._tick_timer.reset()
            return
        try:
            self._tick_locked()
        finally:
            self._tick_lock.release()

    def _tick_locked(self) -> None:
        with self._lock:
            if not self._active:
                return
            pending = {t: m for t, m in self._pending.items() if m is not None}
            for t in pending:
                self._pending[t] = None
            repredict, self._repredict = self._repredict, False
        if not pending and not repredict:
            if self._tick_timer is not None:
                self._tick_timer.cancel()  # idle: no polling until the next input
            return
        self._last_tick = time.monotonic()
        with self._model_lock:
            predictor = self._predictor
        if predictor is None:
            return
        now_ns = self._now_ns()
        accepted = False
        for topic in (KINEMATICS_TOPIC, FRICTION_TOPIC):
            msg = pending.get(topic)
            if msg is None:
                continue
            try:
                with self._lock:
                    inp = self._state.parse(topic, msg, predictor, now_ns)
            except ConfigError as exc:
                self._reject(topic, exc)
                continue
            with self._lock:
                self._state.accept(topic, inp)
                self._errors.pop(topic, None)
                self.counts['accepted'] += 1
            accepted = True
        if accepted or repredict:
            self._predict(predictor, now_ns)
        else:
            self._update_input_diagnostics(now_ns)

    def _reject(self, topic: str, exc: ConfigError) -> None:
        stale = exc.reason.startswith('stale:')
        text = f'{exc.name} = {exc.value!r}: {exc.reason}'
        with self._lock:
            self.counts['rejected'] += 1
            self._errors[topic] = text
        self.get_logger().warn(f'{topic}: message refused: {text}', throttle_duration_sec=1.0)
        changed = self._update_input_diagnostics(self._now_ns(), publish=False)
        changed |= self.diagnostics.set('prediction', WARN if stale else ERROR,
                                        f'no prediction from {topic}: {text}',
                                        self._prediction_values(self.last_prediction),
                                        publish_on_change=False)
        if changed:
            self.diagnostics.force_update()

    def _predict(self, predictor: Predictor, now_ns: int) -> None:
        cfg = predictor.config
        with self._lock:
            kin = self._state.kinematics(cfg)
            fr, _ = self._state.friction(now_ns, cfg)
            stamp = Time(nanoseconds=self._state.output_stamp_ns(now_ns)).to_msg()
        t0 = time.perf_counter()
        try:
            with self._model_lock:
                pred = predictor.predict(kin, fr)
        except ConfigError as exc:  # parameters changed under a stored input
            self._reject(KINEMATICS_TOPIC, exc)
            return
        except Exception as exc:  # numerical failure: report, keep running
            with self._lock:
                self.counts['failures'] += 1
            self.get_logger().error(f'prediction failed: {exc!r}', throttle_duration_sec=1.0)
            self.diagnostics.set('solver', ERROR, f'prediction failed: {exc}',
                                 self._solver_values())
            return
        ms = (time.perf_counter() - t0) * 1e3
        with self._lock:
            self.counts['predictions'] += 1
            self._compute_ms = (self._compute_ms + [ms])[-100:]
            self.last_prediction = pred
        self._publish(pred, stamp)
        changed = self._update_input_diagnostics(now_ns, publish=False)
        level = WARN if pred.squeal else OK
        # the text changes only with the number of instabilities (numbers go in the values),
        # so "publish on change" does not follow every prediction
        text = (f'squeal predicted: {len(pred.unstable)} unstable frequencies'
                if pred.squeal else 'stable')
        d = self.diagnostics
        changed |= d.set('prediction', level, text, self._prediction_values(pred, stamp),
                         publish_on_change=False)
        changed |= d.set('solver', OK, 'ok', self._solver_values(), publish_on_change=False)
        if changed:
            d.force_update()

    def _publish(self, pred: Prediction, stamp) -> None:
        pubs = self._pubs
        if not pubs:
            return
        pubs['frequencies'].publish(conv.unstable_frequencies_msg(pred))
        pubs['level'].publish(conv.sound_power_level_msg(pred))
        pubs['modes'].publish(conv.modes_msg(pred, stamp))
        pubs['alarm'].publish(conv.alarm_msg(pred))

    # ------------------------------------------------------------------ diagnostics
    def _prediction_values(self, pred: Optional[Prediction], stamp=None) -> Dict[str, Any]:
        if pred is None:
            return {'squeal': 'unknown'}
        growth = [u.growth_rate_per_s for u in pred.unstable
                  if math.isfinite(u.growth_rate_per_s)]
        vals = {'squeal': pred.squeal, 'unstable_count': len(pred.unstable),
                'unstable_frequencies_hz': [float(f) for f in pred.frequencies_hz],
                'modes': [u.mode for u in pred.unstable],
                'sound_power_level_db': float(pred.sound_power_level_db),
                'total_sound_power_level_db': float(pred.total_sound_power_level_db),
                'max_growth_rate_per_s': float(max(growth)) if growth else math.nan,
                'max_amplitude_m_s': float(pred.max_amplitude_m_s)}
        if stamp is not None:
            vals['input_stamp'] = stamp_ns(stamp) * 1e-9
        for k, v in asdict(pred.kinematics).items():
            vals['kinematics.' + k] = float(v)
        vals['friction.law'] = pred.friction.law
        vals['friction.static_coefficient'] = float(pred.friction.static_coefficient)
        return vals

    def _solver_values(self) -> Dict[str, Any]:
        with self._lock:
            ms = list(self._compute_ms)
            counts = dict(self.counts)
        vals: Dict[str, Any] = {
            'compute_time_ms': ms[-1] if ms else math.nan,
            'compute_time_mean_ms': sum(ms) / len(ms) if ms else math.nan,
            'compute_time_max_ms': max(ms) if ms else math.nan,
            'max_rate_hz': float(self._cfg.solver.max_rate)}
        vals.update(counts)
        return vals

    def _update_input_diagnostics(self, now_ns: int, publish: bool = True) -> bool:
        cfg = self._cfg
        with self._lock:
            kin, fr = self._state.latest[KINEMATICS_TOPIC], self._state.latest[FRICTION_TOPIC]
            errors = dict(self._errors)
            if not self._activated_ns and now_ns:
                # with use_sim_time the clock reads 0 at activation: start the friction
                # watch at the first clock reading
                self._activated_ns = now_ns
            activated = self._activated_ns
            counts = dict(self.counts)
            active = self._active
            rates = {t: ((len(q) - 1) / (q[-1] - q[0]) if len(q) > 1 and q[-1] > q[0]
                         else math.nan) for t, q in self._rx_times.items()}
        timeout = self._node_params['inputs.timeout']
        fr_limit = self._node_params['inputs.friction_timeout']
        defaults = []
        measured_k = set(kin.measured) if kin else set()
        defaults += [f'kinematics.{n}' for n in conv.KINEMATICS_NAMES if n not in measured_k]
        with self._lock:
            _, fr_measured = self._state.friction(now_ns, cfg)
        measured_f = set(fr.measured) if (fr and fr_measured) else set()
        defaults += [f'friction.{f}' for f in conv.FRICTION_NAMES.values()
                     if f not in measured_f]
        problems = []
        level = OK
        for topic, text in errors.items():  # refused messages: ERROR, stale ones: WARN
            problems.append(f'{topic}: {text}')
            level = max(level, WARN if 'stale:' in text else ERROR)
        vals: Dict[str, Any] = {'defaults': defaults or 'none'}
        for topic, inp in ((KINEMATICS_TOPIC, kin), (FRICTION_TOPIC, fr)):
            key = topic.split('/')[-1]
            age = (now_ns - inp.received_ns) * 1e-9 if inp else math.nan
            vals[f'{key}_age_s'] = age
            vals[f'{key}_rate_hz'] = rates[topic]
            if active and inp is not None and timeout > 0 and age > timeout and \
                    topic == KINEMATICS_TOPIC:
                problems.append(f'{topic}: no update for {age:.3g} s '
                                f'(inputs.timeout = {timeout:g} s)')
                level = max(level, WARN)
        since = fr.received_ns if fr else activated
        if active and fr_limit > 0 and since and not fr_measured and \
                (now_ns - since) * 1e-9 > fr_limit:
            problems.append(f'{FRICTION_TOPIC}: missing for {(now_ns - since) * 1e-9:.3g} s '
                            f'(inputs.friction_timeout = {fr_limit:g} s); using friction.* '
                            'parameters')
            level = max(level, WARN)
        vals.update({k: v for k, v in counts.items()})
        if problems:
            message = '; '.join(problems)
        elif not active:
            message = 'inactive'
        elif kin is None and fr is None:
            message = 'waiting for inputs (using parameter defaults)'
        else:
            message = 'ok' + (f' (defaults: {len(defaults)})' if defaults else '')
        return self.diagnostics.set('inputs', level, message, vals, publish_on_change=publish)

    def _set_idle_diagnostics(self, state: str) -> None:
        self.diagnostics.set('inputs', OK, state, {}, publish_on_change=False)
        if self.diagnostics.get('prediction') is None or state != 'active':
            self.diagnostics.set('prediction', OK, f'{state}: no prediction yet'
                                 if state == 'active' else state, {},
                                 publish_on_change=False)
        if self.diagnostics.get('solver') is None or state != 'active':
            self.diagnostics.set('solver', OK, state, self._solver_values(),
                                 publish_on_change=False)
        self.diagnostics.force_update()

    def _periodic_diagnostics(self) -> None:
        if self._active:
            self._update_input_diagnostics(self._now_ns())
            self.diagnostics.set('solver', self.diagnostics.get('solver')[0],
                                 self.diagnostics.get('solver')[1], self._solver_values(),
                                 publish_on_change=False)
        self.diagnostics.force_update()


def main(args=None) -> int:
    """Entry point of ``squeal-predictor`` (``ros2 run squeal_ros squeal-predictor``)."""
    handlers = process.init(args)
    node = None
    executor = None
    rc = 0
    try:
        node = SquealPredictorNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        process.spin(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigError, ParameterException) as exc:
        print(f'squeal_predictor: {exc}', file=sys.stderr)
        rc = 1
    finally:
        process.shutdown(executor, [node], handlers)
    return rc


if __name__ == '__main__':
    sys.exit(main())
