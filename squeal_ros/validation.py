"""Offline validation: run the predictor over a recorded bag and compare with reference topics.

No DDS is involved: the bag is read with ``rosbags``, every input payload is deserialized
into the rclpy message class and converted by :mod:`squeal_ros.ros.conversions` -- the same
functions the ``squeal_predictor`` node calls -- and :class:`NodeEmulation` applies the node's
input rules (name-keyed values over the parameter defaults, ``Predictor.check_inputs``, the
``inputs.timeout`` staleness check against bag time, the ``inputs.friction_timeout``
fallback, output stamp = newest input stamp).  One prediction is made per accepted input
message, which is exactly what the node does when it is fed in lock-step (replay node,
``paced:=true``).

The reference topic format (``squeal/reference``) and the report figures are documented in
``docs/validation.md``.  Entry point: :func:`validate_bag`; CLI: ``squeal-validate``.
"""

from __future__ import annotations

import json
import math
import statistics
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

from .config import ConfigError, SquealConfig
from .model import Prediction, Predictor

KINEMATICS_TOPIC = '/squeal/kinematics'
FRICTION_TOPIC = '/squeal/friction'
REFERENCE_TOPIC = '/squeal/reference'
REFERENCE_INFO_TOPIC = '/squeal/reference_info'
JOINT_STATE = 'sensor_msgs/msg/JointState'
STRING = 'std_msgs/msg/String'
#: Output topics (relative to the namespace of the input topics) and their types.
OUTPUT_TOPICS = {
    'squeal/unstable_frequencies': 'std_msgs/msg/Float64MultiArray',
    'squeal/sound_power_level': 'std_msgs/msg/Float64',
    'squeal/modes': JOINT_STATE,
    'squeal/alarm': 'std_msgs/msg/Bool',
}
REFERENCE_NAMES = ('squeal', 'frequency_hz', 'level_db', 'window_s')
MODE_PREFIX = 'mode:'


# bag access lives in squeal_ros.bag (shared with the replay node); re-exported here
from .bag import (BagError, bag_custom_data, bag_topics, find_topic, iter_bag,  # noqa: E402
                  normalize_topic, open_bag)


# ---------------------------------------------------------------------------------------
# the node's input rules, without ROS communication
# ---------------------------------------------------------------------------------------
@dataclass
class PredictionRecord:
    """One prediction: bag time of the triggering input, output stamp, the prediction."""

    t_ns: int
    stamp_ns: int
    topic: str
    prediction: Prediction
    compute_ms: float


@dataclass
class Rejection:
    """An input message the node would refuse (no prediction)."""

    t_ns: int
    topic: str
    text: str


class NodeEmulation:
    """The input handling of :class:`~squeal_ros.ros.predictor_node.SquealPredictorNode`,
    through the same :class:`~squeal_ros.ros.inputs.InputState` rules.

    ``feed(kind, msg, now_ns)`` with ``kind`` in ('kinematics', 'friction'), a
    ``sensor_msgs.msg.JointState`` and the node clock (bag time under ``use_sim_time``)
    returns a :class:`PredictionRecord` or a :class:`Rejection`.
    """

    def __init__(self, config: SquealConfig, input_timeout: float = 1.0,
                 friction_timeout: float = 10.0, predictor: Optional[Predictor] = None):
        from .ros.inputs import InputState
        self.predictor = Predictor(config) if predictor is None else predictor
        self.config = self.predictor.config
        self.state = InputState(input_timeout, friction_timeout)

    def feed(self, kind: str, msg, now_ns: int):
        """Process one input message like the node's tick does; see the class docstring."""
        cfg, pred, state = self.config, self.predictor, self.state
        topic = 'squeal/' + kind
        try:
            state.accept(topic, state.parse(topic, msg, pred, now_ns))
        except ConfigError as exc:
            return Rejection(now_ns, topic, f'{exc.name} = {exc.value!r}: {exc.reason}')
        t0 = time.perf_counter()
        try:
            p = pred.predict(state.kinematics(cfg), state.friction(now_ns, cfg)[0])
        except ConfigError as exc:
            return Rejection(now_ns, topic, f'{exc.name} = {exc.value!r}: {exc.reason}')
        except Exception as exc:  # numerical failure: the node reports it and goes on
            return Rejection(now_ns, topic, f'prediction failed: {exc!r}')
        ms = (time.perf_counter() - t0) * 1e3
        return PredictionRecord(now_ns, state.output_stamp_ns(now_ns), topic, p, ms)


# ---------------------------------------------------------------------------------------
# reference topic
# ---------------------------------------------------------------------------------------
@dataclass
class ReferenceSample:
    """One reference detection window (see docs/validation.md)."""

    start_ns: int
    window_s: float  # NaN: not given (the spacing to the next window is used)
    squeal: bool
    frequency_hz: float = math.nan
    level_db: float = math.nan
    mode: str = ''


def reference_from_joint_state(msg, t_ns: int) -> ReferenceSample:
    """Decode a ``squeal/reference`` JointState; ValueError naming the problem."""
    n = len(msg.name)
    if len(msg.position) != n:
        raise ValueError(f'position has {len(msg.position)} entries for {n} names')
    vals: Dict[str, float] = {}
    mode = ''
    for name, v in zip(msg.name, msg.position):
        if name.startswith(MODE_PREFIX):
            if float(v) != 0.0:
                mode = name[len(MODE_PREFIX):]
            continue
        vals[name] = float(v)
    if 'squeal' not in vals:
        raise ValueError('no "squeal" entry (names: ' + ', '.join(msg.name) + ')')
    sq = vals['squeal']
    if sq not in (0.0, 1.0):
        raise ValueError(f'squeal must be 0 or 1, got {sq!r}')
    from .ros.inputs import stamp_ns
    stamp = stamp_ns(msg.header.stamp) or t_ns
    return ReferenceSample(stamp, vals.get('window_s', math.nan), sq == 1.0,
                           vals.get('frequency_hz', math.nan), vals.get('level_db', math.nan),
                           mode)


# ---------------------------------------------------------------------------------------
# comparison
# ---------------------------------------------------------------------------------------
@dataclass
class Window:
    """One evaluation window and its figures (None where not applicable)."""

    start_s: float
    end_s: float
    reference: Optional[bool]
    predicted: Optional[bool]
    predictions: int = 0
    squeal_fraction: float = math.nan
    outcome: str = ''  # TP FP FN TN, or 'no prediction' / 'no reference'
    ref_frequency_hz: float = math.nan
    ref_level_db: float = math.nan
    ref_mode: str = ''
    pred_frequency_hz: float = math.nan  # unstable frequency nearest to the reference
    pred_mode: str = ''                  # mode of that instability
    conservative_frequency_hz: float = math.nan
    conservative_mode: str = ''
    pred_level_db: float = math.nan      # L_W of the conservative estimate
    frequency_error_hz: float = math.nan
    level_error_db: float = math.nan
    mode_match: Optional[bool] = None

    def to_dict(self) -> Dict[str, Any]:
        return {k: _clean(v) for k, v in self.__dict__.items()}


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _median(xs: Iterable[float]) -> float:
    xs = [x for x in xs if isinstance(x, (int, float)) and math.isfinite(x)]
    return float(statistics.median(xs)) if xs else math.nan


def _most_common(xs: Iterable[str]) -> str:
    xs = [x for x in xs if x]
    return Counter(xs).most_common(1)[0][0] if xs else ''


def reference_windows(refs: Sequence[ReferenceSample], window_s: Optional[float]
                      ) -> List[Tuple[float, float, List[ReferenceSample]]]:
    """Evaluation windows ``(start_s, end_s, reference samples)``.

    ``window_s`` None: the reference windows themselves (a sample without ``window_s``
    lasts until the next one; the last one as long as the median spacing).  Otherwise
    consecutive bins of ``window_s`` from the first reference start; a reference sample
    belongs to the bin holding the centre of its window.
    """
    if not refs:
        return []
    refs = sorted(refs, key=lambda r: r.start_ns)
    starts = [r.start_ns * 1e-9 for r in refs]
    gaps = [b - a for a, b in zip(starts, starts[1:]) if b > a]
    default = statistics.median(gaps) if gaps else 1.0
    spans = []
    for i, r in enumerate(refs):
        w = r.window_s if math.isfinite(r.window_s) and r.window_s > 0 else (
            starts[i + 1] - starts[i] if i + 1 < len(refs) and starts[i + 1] > starts[i]
            else default)
        spans.append((starts[i], starts[i] + w, r))
    if window_s is None:
        return [(a, b, [r]) for a, b, r in spans]
    if not window_s > 0:
        raise ValueError('window must be > 0 s')
    t0 = spans[0][0]
    t1 = max(b for _, b, _ in spans)
    n = max(1, int(math.ceil((t1 - t0) / window_s - 1e-9)))
    bins: List[Tuple[float, float, List[ReferenceSample]]] = [
        (t0 + k * window_s, t0 + (k + 1) * window_s, []) for k in range(n)]
    for a, b, r in spans:
        k = min(n - 1, max(0, int(((a + b) / 2 - t0) // window_s)))
        bins[k][2].append(r)
    return bins


def compare(records: Sequence[PredictionRecord], refs: Sequence[ReferenceSample],
            window_s: Optional[float] = None, min_fraction: float = 0.5) -> List[Window]:
    """Per-window comparison of predictions (by output stamp) with the reference.

    A window is *predicted squealing* when at least ``min_fraction`` of its predictions
    found an unstable frequency; its reference is squealing when at least half of its
    reference samples say so.  Windows without prediction or reference are listed but
    not counted in the confusion matrix.
    """
    recs = sorted(records, key=lambda r: r.stamp_ns)
    stamps = [r.stamp_ns * 1e-9 for r in recs]
    import bisect
    out = []
    for a, b, rs in reference_windows(refs, window_s):
        i0, i1 = bisect.bisect_left(stamps, a - 1e-9), bisect.bisect_left(stamps, b - 1e-9)
        ps = [r.prediction for r in recs[i0:i1]]
        w = Window(a, b, None, None, predictions=len(ps))
        if rs:
            sq = [r for r in rs if r.squeal]
            w.reference = len(sq) >= 0.5 * len(rs)
            if w.reference:
                w.ref_frequency_hz = _median(r.frequency_hz for r in sq)
                w.ref_level_db = _median(r.level_db for r in sq)
                w.ref_mode = _most_common(r.mode for r in sq)
        if ps:
            frac = sum(p.squeal for p in ps) / len(ps)
            w.squeal_fraction = frac
            w.predicted = frac >= min_fraction - 1e-12
            sp = [p for p in ps if p.squeal]
            if sp:
                cons = [p.unstable[p.conservative] for p in sp if p.conservative >= 0]
                w.conservative_frequency_hz = _median(u.frequency_hz for u in cons)
                w.conservative_mode = _most_common(u.mode for u in cons)
                w.pred_level_db = _median(p.sound_power_level_db for p in sp)
                if math.isfinite(w.ref_frequency_hz):
                    near = [min(p.unstable, key=lambda u: abs(u.frequency_hz -
                                                              w.ref_frequency_hz))
                            for p in sp]
                    w.pred_frequency_hz = _median(u.frequency_hz for u in near)
                    w.pred_mode = _most_common(u.mode for u in near)
        if w.reference is None:
            w.outcome = 'no reference'
        elif w.predicted is None:
            w.outcome = 'no prediction'
        else:
            w.outcome = {(True, True): 'TP', (True, False): 'FN', (False, True): 'FP',
                         (False, False): 'TN'}[(w.reference, w.predicted)]
        if w.outcome == 'TP':
            w.frequency_error_hz = w.pred_frequency_hz - w.ref_frequency_hz
            w.level_error_db = w.pred_level_db - w.ref_level_db
            if w.ref_mode and w.pred_mode:
                w.mode_match = w.ref_mode == w.pred_mode
        out.append(w)
    return out


def _ratio(a: int, b: int) -> float:
    return a / b if b else math.nan


def _stats(xs: Sequence[float]) -> Dict[str, Any]:
    xs = [x for x in xs if math.isfinite(x)]
    if not xs:
        return {'count': 0, 'mean': None, 'median': None, 'rms': None, 'max_abs': None}
    return {'count': len(xs), 'mean': statistics.fmean(xs), 'median': statistics.median(xs),
            'rms': math.sqrt(statistics.fmean(x * x for x in xs)),
            'max_abs': max(abs(x) for x in xs)}


def summarize(windows: Sequence[Window]) -> Dict[str, Any]:
    """Confusion matrix, precision/recall/F1/accuracy, frequency/level/mode statistics."""
    c = Counter(w.outcome for w in windows)
    tp, fp, fn, tn = (c.get(k, 0) for k in ('TP', 'FP', 'FN', 'TN'))
    prec, rec = _ratio(tp, tp + fp), _ratio(tp, tp + fn)
    f1 = 2 * prec * rec / (prec + rec) if (math.isfinite(prec) and math.isfinite(rec)
                                           and prec + rec > 0) else math.nan
    matched = [w for w in windows if w.outcome == 'TP']
    modes = [w.mode_match for w in matched if w.mode_match is not None]
    cons = [w.conservative_mode == w.ref_mode for w in matched
            if w.ref_mode and w.conservative_mode]
    return {
        'windows': len(windows),
        'evaluated': tp + fp + fn + tn,
        'no_prediction': c.get('no prediction', 0),
        'no_reference': c.get('no reference', 0),
        'confusion': {'TP': tp, 'FP': fp, 'FN': fn, 'TN': tn},
        'precision': _clean(prec), 'recall': _clean(rec), 'f1': _clean(f1),
        'accuracy': _clean(_ratio(tp + tn, tp + fp + fn + tn)),
        'specificity': _clean(_ratio(tn, tn + fp)),
        'frequency_error_hz': _stats([w.frequency_error_hz for w in matched]),
        'frequency_error_rel': _stats([w.frequency_error_hz / w.ref_frequency_hz
                                       for w in matched if w.ref_frequency_hz]),
        'level_error_db': _stats([w.level_error_db for w in matched]),
        'mode_agreement': _clean(_ratio(sum(modes), len(modes))),
        'mode_compared': len(modes),
        'conservative_mode_agreement': _clean(_ratio(sum(cons), len(cons))),
    }


# ---------------------------------------------------------------------------------------
# the whole run
# ---------------------------------------------------------------------------------------
@dataclass
class ValidationResult:
    """Everything :func:`validate_bag` found; :meth:`to_dict` is the JSON report."""

    bag: str
    topics: Dict[str, str]
    records: List[PredictionRecord]
    rejections: List[Rejection]
    references: List[ReferenceSample]
    reference_errors: List[str]
    windows: List[Window]
    summary: Dict[str, Any]
    reference_info: str = ''
    custom_data: Dict[str, str] = field(default_factory=dict)
    timing: Dict[str, float] = field(default_factory=dict)
    settings: Dict[str, Any] = field(default_factory=dict)
    output_bag: Optional[str] = None
    origin_ns: int = 0  # bag start; the report shows times relative to it

    def to_dict(self) -> Dict[str, Any]:
        """JSON-ready figures (NaN -> null)."""
        preds = [{'t': r.t_ns * 1e-9, 'stamp': r.stamp_ns * 1e-9, 'topic': r.topic,
                  'squeal': r.prediction.squeal,
                  'frequencies_hz': [u.frequency_hz for u in r.prediction.unstable],
                  'modes': [u.mode for u in r.prediction.unstable],
                  'sound_power_level_db': _clean(r.prediction.sound_power_level_db)}
                 for r in self.records]
        info: Any = self.reference_info
        try:
            info = json.loads(self.reference_info) if self.reference_info else None
        except ValueError:
            pass
        return {'bag': self.bag, 'origin_s': self.origin_ns * 1e-9, 'topics': self.topics,
                'settings': self.settings,
                'summary': self.summary, 'timing': self.timing,
                'reference_info': info, 'custom_data': self.custom_data,
                'inputs_rejected': len(self.rejections),
                'rejections': [{'t': r.t_ns * 1e-9, 'topic': r.topic, 'reason': r.text}
                               for r in self.rejections[:50]],
                'reference_errors': self.reference_errors[:50],
                'windows': [w.to_dict() for w in self.windows],
                'predictions': preds, 'output_bag': self.output_bag}


def _read_params(config_path: Optional[str]) -> Dict[str, Any]:
    if not config_path:
        return {}
    from .config import read_params_file
    return read_params_file(config_path, 'squeal_predictor')  # ConfigError reaches the CLI


def validate_bag(bag: str | Path, config: Optional[SquealConfig] = None, *,
                 window_s: Optional[float] = None, min_fraction: float = 0.5,
                 input_timeout: float = 1.0, friction_timeout: float = 10.0,
                 kinematics_topic: str = KINEMATICS_TOPIC,
                 friction_topic: str = FRICTION_TOPIC,
                 reference_topic: str = REFERENCE_TOPIC,
                 output_bag: Optional[str | Path] = None,
                 require_reference: bool = True) -> ValidationResult:
    """Run the predictor over ``bag`` and compare with its reference topic.

    Raises :class:`BagError` (unreadable bag, no kinematics topic, wrong message types, no
    reference topic when ``require_reference``) and ConfigError (invalid configuration).
    """
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    config = SquealConfig() if config is None else config
    reader = open_bag(bag)
    try:
        topics = bag_topics(reader)
        names = list(topics)
        kin_t = find_topic(names, kinematics_topic)
        if kin_t is None:
            raise BagError(f'bag {bag} has no {normalize_topic(kinematics_topic)} topic; '
                           'its topics: ' + (', '.join(f'{t} ({typ})' for t, (typ, _) in
                                                        topics.items()) or 'none'))
        fr_t = find_topic(names, friction_topic)
        ref_t = find_topic(names, reference_topic)
        if ref_t is None and require_reference:
            raise BagError(f'bag {bag} has no reference topic '
                           f'{normalize_topic(reference_topic)} (see docs/validation.md); '
                           'its topics: ' + ', '.join(names))
        for t in (kin_t, fr_t, ref_t):
            if t is not None and topics[t][0] != JOINT_STATE:
                raise BagError(f'bag {bag}: topic {t} has type {topics[t][0]}, expected '
                               f'{JOINT_STATE}')
        info_t = find_topic(names, REFERENCE_INFO_TOPIC)
        kinds = {kin_t: 'kinematics'}
        if fr_t:
            kinds[fr_t] = 'friction'
        conns = [c for c in reader.connections
                 if c.topic in kinds or c.topic in (ref_t, info_t)]
        emu = NodeEmulation(config, input_timeout, friction_timeout)
        records: List[PredictionRecord] = []
        rejections: List[Rejection] = []
        refs: List[ReferenceSample] = []
        ref_errors: List[str] = []
        ref_info = ''
        t_start = time.perf_counter()
        n_inputs = 0
        for conn, t, raw in iter_bag(reader, conns):
            if conn.topic in kinds:
                n_inputs += 1
                try:
                    msg = deserialize_message(raw, JointState)
                except Exception as exc:  # a corrupt payload: name it, never a traceback
                    raise BagError(f'{bag}: cannot decode {conn.topic} at bag time '
                                   f'{t * 1e-9:.3f} s as sensor_msgs/JointState: {exc}') from None
                res = emu.feed(kinds[conn.topic], msg, t)
                (records if isinstance(res, PredictionRecord) else rejections).append(res)
            elif conn.topic == ref_t:
                try:
                    refs.append(reference_from_joint_state(
                        deserialize_message(raw, JointState), t))
                except Exception as exc:
                    ref_errors.append(f'{ref_t} at {t * 1e-9:.3f} s: {exc}')
            elif conn.topic == info_t and conn.msgtype == STRING:
                from std_msgs.msg import String
                ref_info = deserialize_message(raw, String).data
        wall = time.perf_counter() - t_start
        custom = bag_custom_data(reader)
        origin_ns = int(reader.start_time)
        if not ref_info:
            ref_info = custom.get('squeal_ros.reference', '')
    finally:
        reader.close()
    windows = compare(records, refs, window_s, min_fraction)
    summary = summarize(windows)
    compute = [r.compute_ms for r in records]
    timing = {'inputs': n_inputs, 'predictions': len(records), 'wall_s': wall,
              'updates_per_s': n_inputs / wall if wall > 0 else math.nan,
              'predict_ms_median': _median(compute),
              'predict_ms_max': max(compute) if compute else math.nan}
    ns = kin_t[:-len('squeal/kinematics')] if kin_t.endswith('squeal/kinematics') else '/'
    res = ValidationResult(
        str(bag), {'kinematics': kin_t, 'friction': fr_t or '', 'reference': ref_t or ''},
        records, rejections, refs, ref_errors, windows, summary, ref_info, custom,
        {k: _clean(v) for k, v in timing.items()},
        {'window_s': window_s, 'min_fraction': min_fraction, 'input_timeout_s': input_timeout,
         'friction_timeout_s': friction_timeout, 'friction_law': config.friction.law,
         'track_model': config.track.model}, origin_ns=origin_ns)
    if output_bag:
        res.output_bag = write_prediction_bag(output_bag, records, ns, source=str(bag))
    return res


# ---------------------------------------------------------------------------------------
# outputs: prediction bag, Markdown, JSON, PNG
# ---------------------------------------------------------------------------------------
def write_prediction_bag(path: str | Path, records: Sequence[PredictionRecord],
                         namespace: str = '/', source: str = '') -> str:
    """MCAP rosbag2 bag of the node's output topics, one set per prediction, at the bag
    time of the triggering input (messages built by the node's conversion functions)."""
    from rclpy.serialization import serialize_message
    from rclpy.time import Time
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from . import __version__
    from .ros import conversions as conv

    path = Path(path)
    if path.exists():
        raise BagError(f'output bag {path} already exists (it is never overwritten)')
    store = get_typestore(Stores.ROS2_JAZZY)
    z = QosTime(0, 0)

    def qos(depth, durability):
        return Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, durability, z, z,
                   QosLiveliness.AUTOMATIC, z, False)

    ns = namespace if namespace.endswith('/') else namespace + '/'
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    with writer:
        conns = {}
        for rel, typ in OUTPUT_TOPICS.items():
            dur = QosDurability.TRANSIENT_LOCAL if rel == 'squeal/alarm' else \
                QosDurability.VOLATILE
            conns[rel] = writer.add_connection(ns + rel, typ, typestore=store,
                                               offered_qos_profiles=[qos(
                                                   1 if rel == 'squeal/alarm' else 10, dur)])
        writer.set_custom_data('squeal_ros.version', str(__version__))
        writer.set_custom_data('squeal_ros.source_bag', source)
        writer.set_custom_data('squeal_ros.producer', 'squeal-validate (offline predictor)')
        for r in records:
            stamp = Time(nanoseconds=r.stamp_ns).to_msg()
            p = r.prediction
            for rel, msg in (('squeal/unstable_frequencies', conv.unstable_frequencies_msg(p)),
                             ('squeal/sound_power_level', conv.sound_power_level_msg(p)),
                             ('squeal/modes', conv.modes_msg(p, stamp)),
                             ('squeal/alarm', conv.alarm_msg(p))):
                writer.write(conns[rel], r.t_ns, serialize_message(msg))
    return str(path)


def _f(x, fmt='.1f') -> str:
    return '–' if x is None or (isinstance(x, float) and not math.isfinite(x)) else \
        format(x, fmt)


def report_markdown(res: ValidationResult, plot: Optional[str] = None,
                    plot_note: str = '') -> str:
    """The Markdown report."""
    s = res.summary
    c = s['confusion']
    lines = [f'# Squeal validation: `{res.bag}`', '']
    ws = res.settings['window_s']
    wtext = 'reference windows' if ws is None else f'{ws:g} s bins'
    lines += ['| item | value |', '|---|---|',
              f'| inputs | `{res.topics["kinematics"]}`, `{res.topics["friction"] or "-"}` |',
              f'| reference | `{res.topics["reference"] or "-"}` |',
              f'| input messages / predictions / refused | {res.timing["inputs"]} / '
              f'{res.timing["predictions"]} / {len(res.rejections)} |',
              f'| reference samples (undecodable) | {len(res.references)} '
              f'({len(res.reference_errors)}) |',
              f'| windows (evaluated / no prediction / no reference) | {s["windows"]} '
              f'({s["evaluated"]} / {s["no_prediction"]} / {s["no_reference"]}) |',
              f'| window | {wtext}, predicted squeal when >= {res.settings["min_fraction"]:g} of its '
              'predictions squeal |',
              f'| model | friction law {res.settings["friction_law"]}, track '
              f'{res.settings["track_model"]} |',
              f'| throughput | {_f(res.timing["updates_per_s"], ".0f")} updates/s '
              f'(median prediction {_f(res.timing["predict_ms_median"], ".2f")} ms) |', '']
    if res.reference_info:
        lines += ['Reference: ' + _reference_text(res.reference_info), '']
    lines += ['## Squeal detection (per window)', '',
              '| | reference squeal | reference silent |', '|---|---|---|',
              f'| **predicted squeal** | TP = {c["TP"]} | FP = {c["FP"]} |',
              f'| **predicted silent** | FN = {c["FN"]} | TN = {c["TN"]} |', '',
              f'precision {_f(s["precision"], ".3f")}, recall {_f(s["recall"], ".3f")}, '
              f'F1 {_f(s["f1"], ".3f")}, accuracy {_f(s["accuracy"], ".3f")}, '
              f'specificity {_f(s["specificity"], ".3f")}', '']
    fe, le = s['frequency_error_hz'], s['level_error_db']
    lines += ['## Matched events (TP windows)', '',
              '| figure | count | mean | median | rms | max abs |', '|---|---|---|---|---|---|',
              f'| frequency error [Hz] (nearest predicted - reference) | {fe["count"]} | '
              f'{_f(fe["mean"])} | {_f(fe["median"])} | {_f(fe["rms"])} | '
              f'{_f(fe["max_abs"])} |',
              f'| level error [dB] (predicted L_W - reference) | {le["count"]} | '
              f'{_f(le["mean"])} | {_f(le["median"])} | {_f(le["rms"])} | '
              f'{_f(le["max_abs"])} |', '',
              f'mode agreement (nearest instability): {_f(s["mode_agreement"], ".3f")} of '
              f'{s["mode_compared"]} windows; conservative estimate: '
              f'{_f(s["conservative_mode_agreement"], ".3f")}', '']
    lines += ['## Windows', '', f'Times from the bag start ({res.origin_ns * 1e-9:.3f} s).', '',
              '| start [s] | end [s] | ref | pred (fraction) | outcome | ref f [Hz] | '
              'pred f [Hz] | ref mode | pred mode | ref L_W [dB] | pred L_W [dB] |',
              '|---|---|---|---|---|---|---|---|---|---|---|']
    yn = {True: 'squeal', False: 'silent', None: '–'}
    t0 = res.origin_ns * 1e-9
    for w in res.windows:
        lines.append(
            f'| {w.start_s - t0:.2f} | {w.end_s - t0:.2f} | {yn[w.reference]} | {yn[w.predicted]} '
            f'({_f(w.squeal_fraction, ".2f")}) | {w.outcome} | {_f(w.ref_frequency_hz)} | '
            f'{_f(w.pred_frequency_hz)} | {w.ref_mode or "–"} | {w.pred_mode or "–"} | '
            f'{_f(w.ref_level_db)} | {_f(w.pred_level_db)} |')
    lines.append('')
    if res.rejections:
        lines += ['## Refused input messages', '']
        lines += [f'* {r.t_ns * 1e-9:.3f} s `{r.topic}`: {r.text}'
                  for r in res.rejections[:20]]
        if len(res.rejections) > 20:
            lines.append(f'* ... {len(res.rejections) - 20} more (see report.json)')
        lines.append('')
    if res.reference_errors:
        lines += ['## Undecodable reference messages', '']
        lines += [f'* {e}' for e in res.reference_errors[:20]] + ['']
    if plot:
        lines += ['## Time plot', '', f'![time plot]({plot})', '']
    elif plot_note:
        lines += [f'_{plot_note}_', '']
    if res.output_bag:
        lines += [f'Prediction bag: `{res.output_bag}`', '']
    return '\n'.join(lines)


def _reference_text(info: str) -> str:
    try:
        d = json.loads(info)
    except ValueError:
        return info
    if isinstance(d, dict):
        return '; '.join(f'{k}: {v}' for k, v in d.items()
                         if isinstance(v, (str, int, float)))
    return info


def plot_png(res: ValidationResult, path: str | Path) -> Tuple[Optional[str], str]:
    """Time plot (frequencies and levels, predicted vs reference).  ``(path, note)``;
    path None with a note when matplotlib is not installed."""
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except Exception:
        return None, 'matplotlib is not installed: no time plot (pip install matplotlib)'
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(10, 6))
    o = res.origin_ns
    t = [(r.stamp_ns - o) * 1e-9 for r in res.records for _ in r.prediction.unstable]
    f = [u.frequency_hz for r in res.records for u in r.prediction.unstable]
    ax1.scatter(t, f, s=4, c='tab:blue', label='predicted unstable frequencies')
    rt = [(r.start_ns - o) * 1e-9 for r in res.references if r.squeal]
    ax1.scatter(rt, [r.frequency_hz for r in res.references if r.squeal], s=30,
                marker='x', c='tab:red', label='reference')
    for w in res.windows:
        if w.outcome in ('FP', 'FN'):
            ax1.axvspan(w.start_s - o * 1e-9, w.end_s - o * 1e-9, color='orange', alpha=0.2)
    ax1.set_ylabel('frequency [Hz]')
    ax1.legend(loc='upper right', fontsize=8)
    ax2.plot([(r.stamp_ns - o) * 1e-9 for r in res.records],
             [r.prediction.sound_power_level_db for r in res.records], '.', ms=3,
             label='predicted L_W (conservative)')
    ax2.plot(rt, [r.level_db for r in res.references if r.squeal], 'x', c='tab:red',
             label='reference L_W')
    ax2.set_ylabel('L_W [dB re 1 pW]')
    ax2.set_xlabel('time from bag start [s]')
    ax2.legend(loc='upper right', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return str(path), ''


def write_report(res: ValidationResult, out_dir: str | Path) -> Dict[str, str]:
    """``report.md``, ``report.json`` and (with matplotlib) ``timeplot.png`` in out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    png, note = plot_png(res, out / 'timeplot.png')
    files = {'markdown': str(out / 'report.md'), 'json': str(out / 'report.json')}
    d = _deep_clean(res.to_dict())
    d['plot'] = png
    d['plot_note'] = note or None
    (out / 'report.json').write_text(json.dumps(d, indent=1, allow_nan=False))
    (out / 'report.md').write_text(report_markdown(res, 'timeplot.png' if png else None,
                                                   note))
    if png:
        files['png'] = png
    return files


def _deep_clean(o):
    """NaN/inf -> None everywhere (strict JSON)."""
    if isinstance(o, dict):
        return {k: _deep_clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_deep_clean(v) for v in o]
    return _clean(o)
