"""Shared fixtures: small modes files and predictors for the model tests."""

from __future__ import annotations

import os

import pytest
import yaml

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'OFF'  # in-process: never leave the process
os.environ.setdefault('ROS_PYTHON_CHECK_FIELDS', '1')


@pytest.fixture
def modes_file(tmp_path):
    """Factory: write a modes YAML from a list of mode dicts, return its path as str."""
    def make(modes, positions=None):
        doc = {'modes': modes}
        if positions is not None:
            doc['contact_positions'] = positions
        p = tmp_path / f'modes_{len(list(tmp_path.iterdir()))}.yaml'
        p.write_text(yaml.safe_dump(doc))
        return str(p)
    return make


@pytest.fixture
def ctx():
    """A private rclpy Context per test (in-process discovery is OFF)."""
    import rclpy
    from rclpy.context import Context
    context = Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


@pytest.fixture
def stop_cleanly():
    """Send SIGINT to a node subprocess; assert exit code 0 and no traceback."""
    import signal

    def stop(proc, timeout=15.0):
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=timeout)
        assert proc.returncode == 0, err
        assert 'Traceback' not in err, err
        assert 'Traceback' not in out, out
        return out, err
    return stop
