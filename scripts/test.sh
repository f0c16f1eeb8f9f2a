#!/usr/bin/env bash
# Run the test suite in .venv (create it first with scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || ./scripts/setup.sh
export ROS_PYTHON_CHECK_FIELDS=1
export ROS_AUTOMATIC_DISCOVERY_RANGE=OFF  # cross-process tests switch to LOCALHOST themselves
exec .venv/bin/python -m pytest -q -p no:cacheprovider "$@"
