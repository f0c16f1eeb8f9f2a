"""Wheels the tests use besides the bundled FE default (docs/model.md §11)."""

from pathlib import Path

# analytic ring-on-rubber wheel (tools/make_wheel_modes.py): no tangential-normal coupling at
# the nominal running circle, which the closed-form model tests need
RING_WHEEL = str(Path(__file__).resolve().parent / 'data' / 'ring_wheel_modes.yaml')
