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
