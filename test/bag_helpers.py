"""Helpers shared by the replay and validation tests: small bags written with rosbags."""

from rclpy.serialization import serialize_message
from rclpy.time import Time
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

T0 = 1_000_000_000_000_000_000  # bag start [ns]
STORE = get_typestore(Stores.ROS2_JAZZY)
_Z = QosTime(0, 0)


def qos(rel=QosReliability.RELIABLE):
    """A recorded (offered) QoS profile, reliable by default."""
    return Qos(QosHistory.KEEP_LAST, 10, rel, QosDurability.VOLATILE, _Z, _Z,
               QosLiveliness.AUTOMATIC, _Z, False)


QOS = qos()


def stamp(t):
    """builtin_interfaces/Time at t [s] after the bag start."""
    return Time(nanoseconds=T0 + int(round(t * 1e9))).to_msg()


def write_bag(path, messages, storage=StoragePlugin.MCAP, store=STORE):
    """messages: [(t [s], topic, msgtype, rclpy message or raw CDR bytes)]; returns path."""
    w = Writer(path, version=9, storage_plugin=storage)
    conns = {}
    with w:
        for t, topic, typ, msg in sorted(messages, key=lambda m: m[0]):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=store,
                                                offered_qos_profiles=[qos()])
            raw = msg if isinstance(msg, bytes) else serialize_message(msg)
            w.write(conns[topic], T0 + int(round(t * 1e9)), raw)
    return path
