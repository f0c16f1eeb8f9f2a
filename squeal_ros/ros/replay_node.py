"""``squeal_replay``: republish a rosbag2 bag (MCAP or sqlite3) with its recorded timing.

The bag is opened read-only with ``rosbags``; payloads are forwarded as the recorded CDR
bytes (no deserialization) through one rclpy publisher per topic, whose QoS is derived from
the recorded offered profiles (all reliable -> reliable, else best effort; all
transient_local -> transient_local; depth = the largest recorded, at least 1) unless
overridden.  ``/clock`` (``rosgraph_msgs/Clock``) carries the bag time: before every message
and at ``clock_frequency`` in between, so nodes started with ``use_sim_time:=true`` follow
the bag.  A recorded ``/clock`` topic is not republished while ``clock`` is on.

Parameters:

* ``bag`` (string): bag directory, or a ``.mcap`` / ``.db3`` file;
* ``rate`` (double, 1.0): playback speed factor (recorded spacing / rate);
* ``loop`` (bool): start again at ``start_offset`` after the end (``/clock`` jumps back);
* ``start_offset`` (double, s): skip the first seconds of the bag;
* ``topics`` (string array): republish only these bag topics (default: all);
* ``remap`` (string array of ``from:=to``): publish bag topic ``from`` as ``to`` (a relative
  ``to`` is resolved in the node namespace); the usual ``--ros-args -r`` rules apply too;
* ``required_topics`` (string array, default ``['/squeal/kinematics']``): bag topics that
  must be present (an empty array disables the check);
* ``paced`` (bool): lock-step mode for tests and validation -- ignore the recorded timing;
  after each message of ``paced_topics`` wait until a new message arrives on
  ``paced_output`` (``squeal/modes``, i.e. the prediction), at most ``paced_timeout`` s;
* ``qos_overrides`` (string array of ``topic:policy=value[,policy=value]``, policies
  ``reliability``, ``durability``, ``history``, ``depth``) and
  ``qos_profile_overrides_path`` (a YAML file in the ``ros2 bag play
  --qos-profile-overrides-path`` format);
* ``clock`` (bool, true), ``clock_frequency`` (double, 20 Hz wall; 0 = only with messages);
* ``wait_for_subscribers`` (double, s): before starting, wait up to this long until every
  publisher has a subscriber (0 = do not wait);
* ``progress_period`` (double, 2 s wall), ``verify`` (bool, true: read the selected part of
  the bag once before publishing, so a damaged file is reported before anything is sent),
  ``autostart`` (bool, true).

Errors (missing path, unreadable or truncated bag, missing topics, unknown message types,
invalid parameters) are raised as :class:`~squeal_ros.bag.BagError` /
``ValueError`` from the constructor, or reported by :attr:`SquealReplayNode.error` when
found during playback; ``squeal-replay`` then prints one line naming the problem and exits
with status 1.  The bag is never modified.
"""

from __future__ import annotations

import importlib
import math
import sys
import threading
import time
from typing import Any, Dict, List, Optional

import rclpy
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ..bag import BagError, bag_topics, iter_bag, normalize_topic, open_bag
from . import process

CLOCK_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
PACED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE)
DEFAULT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)


def message_class(msgtype: str, topic: str = ''):
    """rclpy message class of ``pkg/msg/Name``; BagError naming the topic otherwise."""
    parts = msgtype.split('/')
    where = f'topic {topic}: ' if topic else ''
    if len(parts) != 3 or parts[1] != 'msg':
        raise BagError(f'{where}unsupported message type {msgtype!r} (expected pkg/msg/Name)')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise BagError(f'{where}unknown message type {msgtype} (not installed in this ROS '
                       'environment; exclude the topic with the "topics" parameter)') from None


def qos_from_recorded(profiles) -> QoSProfile:
    """Publisher QoS from a connection's recorded offered profiles (rosbags ``Qos``)."""
    if not profiles:
        return QoSProfile(history=DEFAULT_QOS.history, depth=DEFAULT_QOS.depth,
                          reliability=DEFAULT_QOS.reliability,
                          durability=DEFAULT_QOS.durability)
    rel = all(p.reliability.name == 'RELIABLE' for p in profiles)
    tl = all(p.durability.name == 'TRANSIENT_LOCAL' for p in profiles)
    depth = max([int(p.depth) for p in profiles] + [1])
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE if rel
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if tl
                      else DurabilityPolicy.VOLATILE)


_POLICIES = {
    'reliability': lambda v: ReliabilityPolicy[v.upper()],
    'durability': lambda v: DurabilityPolicy[v.upper()],
    'history': lambda v: HistoryPolicy[v.upper()],
    'depth': lambda v: int(v),
}
# policies of the ros2 bag override format that do not change delivery here (accepted and
# left at their defaults, with a warning)
_IGNORED_POLICIES = ('deadline', 'lifespan', 'liveliness', 'liveliness_lease_duration',
                     'avoid_ros_namespace_conventions')


def apply_qos_override(qos: QoSProfile, policies: Dict[str, Any], topic: str) -> QoSProfile:
    """A copy of ``qos`` with ``{policy: value}`` applied; ValueError naming the bad entry."""
    out = QoSProfile(history=qos.history, depth=qos.depth, reliability=qos.reliability,
                     durability=qos.durability)
    for key, value in policies.items():
        if str(key) in _IGNORED_POLICIES:
            continue
        conv = _POLICIES.get(str(key))
        if conv is None:
            raise ValueError(f'QoS override for {topic}: unknown policy {key!r} (use '
                             + ', '.join(_POLICIES) + ')')
        try:
            setattr(out, str(key), conv(str(value)))
        except (KeyError, ValueError):
            raise ValueError(f'QoS override for {topic}: invalid {key} {value!r}') from None
    return out


def parse_qos_overrides(items: List[str], path: str = '') -> Dict[str, Dict[str, Any]]:
    """``topic:policy=value,...`` entries and an optional ros2-bag-style YAML file."""
    out: Dict[str, Dict[str, Any]] = {}
    if path:
        import yaml
        try:
            with open(path) as fh:
                doc = yaml.safe_load(fh) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ValueError(f'qos_profile_overrides_path {path!r}: {exc}') from None
        if not isinstance(doc, dict):
            raise ValueError(f'qos_profile_overrides_path {path!r}: expected a mapping '
                             'topic: {policy: value}')
        for topic, pol in doc.items():
            if not isinstance(pol, dict):
                raise ValueError(f'qos_profile_overrides_path {path!r}: {topic}: expected a '
                                 'mapping of policies')
            out.setdefault(normalize_topic(str(topic)), {}).update(pol)
    for item in items:
        topic, sep, rest = item.rpartition(':')
        if not sep or not topic or '=' not in rest:
            raise ValueError(f'qos_overrides entry {item!r}: expected topic:policy=value')
        for kv in rest.split(','):
            k, _, v = kv.partition('=')
            out.setdefault(normalize_topic(topic), {})[k.strip()] = v.strip()
    return out


def parse_remap(items: List[str]) -> Dict[str, str]:
    """``from:=to`` entries -> ``{normalized from: to}``; ValueError for a malformed one."""
    out = {}
    for item in items:
        src, sep, dst = item.partition(':=')
        if not sep or not src.strip() or not dst.strip():
            raise ValueError(f'remap entry {item!r}: expected from:=to')
        out[normalize_topic(src)] = dst.strip()
    return out


class SquealReplayNode(Node):
    """Bag player; see the module docstring for parameters and behaviour."""

    def __init__(self, node_name: str = 'squeal_replay', **kwargs: Any):
        super().__init__(node_name, **kwargs)
        self._declare()
        p = {n: self._value(n) for n in self._names}
        for n in ('topics', 'remap', 'required_topics', 'qos_overrides', 'paced_topics'):
            p[n] = list(p[n] or [])
        self.params = p
        self.bag_path = p['bag']
        self.error: Optional[str] = None
        self.finished = threading.Event()
        self.stats = {'published': 0, 'loops': 0, 'paced_timeouts': 0, 'clock': 0}
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None
        self._cond = threading.Condition()
        self._outputs = 0
        self._setup()  # BagError / ValueError: the node is unusable
        if p['autostart']:
            self.start()

    # ------------------------------------------------------------------ parameters
    def _declare(self) -> None:
        def d(text, lo=None, hi=None):
            # read at start-up only: refuse live sets rather than ignore them silently
            desc = ParameterDescriptor(description=text, read_only=True)
            if lo is not None:
                desc.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi,
                                                                step=0.0)]
            return desc

        spec = [
            ('bag', '', d('rosbag2 bag directory or .mcap/.db3 file (opened read-only)')),
            ('rate', 1.0, d('playback rate factor (recorded spacing / rate) [-]', 1e-3, 1e4)),
            ('loop', False, d('restart at start_offset after the end')),
            ('start_offset', 0.0, d('start this far into the bag [s]', 0.0, 1e9)),
            ('topics', Parameter.Type.STRING_ARRAY,
             d('bag topics to republish (empty: all)')),
            ('remap', Parameter.Type.STRING_ARRAY, d('topic remapping, entries from:=to')),
            ('required_topics', ['/squeal/kinematics'],
             d('bag topics that must be present ([] disables the check)')),
            ('paced', False, d('lock-step: after each paced_topics message wait for a '
                               'message on paced_output (ignores the recorded timing)')),
            ('paced_topics', ['/squeal/kinematics', '/squeal/friction'],
             d('bag topics that wait for a prediction in paced mode')),
            ('paced_output', 'squeal/modes', d('topic whose messages release the next paced '
                                               'message')),
            ('paced_timeout', 5.0, d('longest wait for paced_output [s]', 1e-3, 3600.0)),
            ('qos_overrides', Parameter.Type.STRING_ARRAY,
             d('QoS overrides, entries topic:policy=value[,policy=value]')),
            ('qos_profile_overrides_path', '', d('YAML QoS overrides (ros2 bag play format)')),
            ('clock', True, d('publish /clock from bag time')),
            ('clock_frequency', 20.0, d('/clock rate between messages [Hz wall] (0: only '
                                        'with messages)', 0.0, 1e4)),
            ('wait_for_subscribers', 0.0, d('wait up to this long for subscribers before '
                                            'starting [s] (0: no wait)', 0.0, 3600.0)),
            ('progress_period', 2.0, d('progress log period [s wall] (0: off)', 0.0, 3600.0)),
            ('verify', True, d('read the selected part of the bag once before publishing')),
            ('autostart', True, d('start playing at construction')),
        ]
        for name, default, desc in spec:
            self.declare_parameter(name, default, desc)
        self._names = [s[0] for s in spec]

    def _value(self, name: str) -> Any:
        try:
            return self.get_parameter(name).value
        except ParameterUninitializedException:  # string arrays declared without default
            return []

    # ------------------------------------------------------------------ set-up
    def _setup(self) -> None:
        p = self.params
        self._remap = parse_remap(p['remap'])
        overrides = parse_qos_overrides(p['qos_overrides'], p['qos_profile_overrides_path'])
        reader = open_bag(self.bag_path)
        try:
            topics = bag_topics(reader)
            self._start_ns = int(reader.start_time)
            self._end_ns = int(reader.end_time) - 1 if reader.message_count else \
                int(reader.start_time)
            listing = ', '.join(f'{t} ({typ}, {n})' for t, (typ, n) in topics.items()) \
                or 'none'
            wanted = [normalize_topic(t) for t in p['topics'] if t.strip()]
            missing = [t for t in wanted if t not in topics]
            if missing:
                raise BagError(f'bag {self.bag_path} has no topic ' + ', '.join(missing)
                               + f' (its topics: {listing})')
            required = [normalize_topic(t) for t in p['required_topics'] if t.strip()]
            missing = [t for t in required if t not in topics]
            if missing:
                raise BagError(f'bag {self.bag_path} lacks the expected topic(s) '
                               + ', '.join(missing) + f' (its topics: {listing})')
            selected = wanted or list(topics)
            if p['clock'] and '/clock' in selected:
                selected.remove('/clock')
                self.get_logger().info('the recorded /clock is not republished '
                                       '(clock:=true publishes bag time)')
            self._paced = {normalize_topic(t) for t in p['paced_topics']} & set(selected) \
                if p['paced'] else set()
            if p['paced'] and not self._paced:
                raise BagError(f'paced mode: bag {self.bag_path} has none of the paced topics '
                               + ', '.join(p['paced_topics']) + f' (its topics: {listing})')
            self._conns = [c for c in reader.connections if c.topic in set(selected)]
            if not sum(c.msgcount for c in self._conns):
                raise BagError(f'bag {self.bag_path} has no messages on the selected topics '
                               + ', '.join(selected))
            offset = int(round(p['start_offset'] * 1e9))
            if self._start_ns + offset > self._end_ns:
                raise BagError(f'start_offset {p["start_offset"]:g} s is beyond the end of '
                               f'the bag ({(self._end_ns - self._start_ns) * 1e-9:.3f} s)')
            self._first_ns = self._start_ns + offset
            self._pubs: Dict[str, Any] = {}
            self._out_name: Dict[str, str] = {}
            for t in selected:
                cls = message_class(topics[t][0], t)
                profiles = [pr for c in self._conns if c.topic == t
                            for pr in (getattr(c.ext, 'offered_qos_profiles', None) or [])]
                qos = qos_from_recorded(profiles)
                if t in overrides:
                    qos = apply_qos_override(qos, overrides[t], t)
                name = self._remap.get(t, t)
                self._out_name[t] = name
                self._pubs[t] = self.create_publisher(cls, name, qos)
            self._count = sum(c.msgcount for c in self._conns)
            if p['verify']:
                n = 0
                for _ in iter_bag(reader, self._conns, start=self._first_ns):
                    n += 1
                self._count = n
        finally:
            reader.close()
        self._clock_pub = self.create_publisher(Clock, '/clock', CLOCK_QOS) \
            if p['clock'] else None
        if self._paced:
            self.create_subscription(JointState, p['paced_output'], self._on_output,
                                     PACED_QOS)
        self.get_logger().info(
            f'bag {self.bag_path}: {len(self._pubs)} topics, {self._count} messages, '
            f'{(self._end_ns - self._first_ns) * 1e-9:.3f} s from offset '
            f'{p["start_offset"]:g} s; rate {p["rate"]:g}'
            + (', paced on ' + ', '.join(sorted(self._paced)) if self._paced else '')
            + (', loop' if p['loop'] else ''))

    @property
    def topic_names(self) -> Dict[str, str]:
        """``{bag topic: published topic}`` (after remapping, resolved)."""
        return {t: pub.topic_name for t, pub in self._pubs.items()}

    # ------------------------------------------------------------------ control
    def start(self) -> None:
        """Start playback in a background thread (idempotent)."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name='squeal_replay',
                                            daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Stop playback and wait for the thread."""
        self._stop.set()
        with self._cond:
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join(timeout)

    def destroy_node(self):
        """Stop playback, then destroy the node."""
        self.stop()
        return super().destroy_node()

    def _on_output(self, msg) -> None:
        with self._cond:
            self._outputs += 1
            self._cond.notify_all()

    # ------------------------------------------------------------------ playback
    def _publish_clock(self, t_ns: int) -> None:
        if self._clock_pub is not None:
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(int(t_ns), 1_000_000_000)
            self._clock_pub.publish(msg)
            self.stats['clock'] += 1

    def _wait_subscribers(self) -> None:
        limit = self.params['wait_for_subscribers']
        pubs = list(self._pubs.values())
        if self._paced:  # the paced inputs and the output must be connected
            limit = max(limit, self.params['paced_timeout'])
            pubs = [self._pubs[t] for t in self._paced]
        if limit <= 0:
            return
        end = time.monotonic() + limit
        out = self.resolve_topic_name(self.params['paced_output']) if self._paced else None
        while not self._stop.is_set() and time.monotonic() < end:
            ok = all(p.get_subscription_count() > 0 for p in pubs)
            if out is not None:
                ok = ok and self.count_publishers(out) > 0
            if ok:
                return
            time.sleep(0.01)
        self.get_logger().warn(f'starting without all subscribers after {limit:g} s')

    def _run(self) -> None:
        try:
            self._wait_subscribers()
            while not self._stop.is_set():
                self._play_once()
                if self._stop.is_set():
                    break
                self.stats['loops'] += 1
                if not self.params['loop']:
                    break
                self.get_logger().info(f'looping: restart {self.stats["loops"]} at offset '
                                       f'{self.params["start_offset"]:g} s (/clock jumps '
                                       'back)')
        except BagError as exc:
            self.error = str(exc)
            self.get_logger().error(self.error)
        except Exception as exc:  # never die silently in the playback thread
            self.error = f'replay failed: {type(exc).__name__}: {exc}'
            self.get_logger().error(self.error)
        finally:
            self.finished.set()

    def _play_once(self) -> None:
        p = self.params
        rate = float(p['rate'])
        clock_dt = 1.0 / p['clock_frequency'] if p['clock_frequency'] > 0 else math.inf
        reader = open_bag(self.bag_path)
        n = 0
        span = max(self._end_ns - self._first_ns, 1)
        wall0 = time.monotonic()
        next_progress = wall0 + p['progress_period'] if p['progress_period'] > 0 else math.inf
        last_clock = wall0
        self._publish_clock(self._first_ns)
        t = self._first_ns
        try:
            for conn, t, raw in iter_bag(reader, self._conns, start=self._first_ns):
                if self._stop.is_set():
                    return
                paced = conn.topic in self._paced
                if not self._paced:  # recorded timing x rate
                    target = wall0 + (t - self._first_ns) * 1e-9 / rate
                    while True:
                        now = time.monotonic()
                        if now >= target or self._stop.is_set():
                            break
                        if now - last_clock >= clock_dt:
                            self._publish_clock(self._first_ns + int((now - wall0) * rate * 1e9))
                            last_clock = now
                        pause = min(target - now, 0.05)
                        if math.isfinite(clock_dt):
                            pause = min(pause, max(clock_dt - (now - last_clock), 0.0))
                        time.sleep(max(pause, 0.0))
                self._publish_clock(t)
                last_clock = time.monotonic()
                with self._cond:
                    before = self._outputs
                self._pubs[conn.topic].publish(raw)
                n += 1
                self.stats['published'] += 1
                if paced:
                    with self._cond:
                        ok = self._cond.wait_for(
                            lambda: self._outputs > before or self._stop.is_set(),
                            p['paced_timeout'])
                    if not ok:
                        self.stats['paced_timeouts'] += 1
                        self.get_logger().warn(
                            f'paced: no message on {p["paced_output"]} within '
                            f'{p["paced_timeout"]:g} s after {conn.topic} at bag time '
                            f'{(t - self._start_ns) * 1e-9:.3f} s (input refused?); going on',
                            throttle_duration_sec=2.0)
                now = time.monotonic()
                if now >= next_progress:
                    next_progress = now + p['progress_period']
                    self._log_progress(n, t, span)
        finally:
            reader.close()
        wall = time.monotonic() - wall0
        self.get_logger().info(
            f'reached the end of the bag {self.bag_path}: {n} messages, bag time '
            f'{(t - self._start_ns) * 1e-9:.3f} s, {wall:.2f} s wall'
            + (f' ({self.stats["paced_timeouts"]} paced timeouts)' if self._paced else ''))

    def _log_progress(self, n: int, t: int, span: int) -> None:
        pct = 100.0 * (t - self._first_ns) / span
        self.get_logger().info(
            f'{n}/{self._count} messages ({pct:.1f} %), bag time '
            f'{(t - self._start_ns) * 1e-9:.2f} / {(self._end_ns - self._start_ns) * 1e-9:.2f}'
            f' s' + (f', loop {self.stats["loops"] + 1}' if self.params['loop'] else ''))


def main(args=None) -> int:
    """Entry point of ``squeal-replay`` (``ros2 run squeal_ros squeal-replay``).

    Exits 0 at the end of the bag (never, with ``loop``), 1 when the bag or a parameter is
    unusable or the bag is found damaged during playback.
    """
    handlers = process.init(args)
    node = None
    executor = None
    rc = 0
    try:
        try:
            node = SquealReplayNode()
        except Exception as exc:  # BagError, ValueError, rclpy parameter exceptions
            print(f'squeal_replay: error: {exc}', file=sys.stderr)
            return 1
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        process.spin(executor, node.finished.is_set)
        end = time.monotonic() + 0.5  # let DDS deliver the last samples
        while rclpy.ok() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        if node.error:
            print(f'squeal_replay: error: {node.error}', file=sys.stderr)
            rc = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        process.shutdown(executor, [node], handlers)
    return rc


if __name__ == '__main__':
    sys.exit(main())
