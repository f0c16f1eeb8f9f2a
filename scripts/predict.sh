#!/usr/bin/env bash
# Quick start: set up .venv if needed, then run squeal-predict on the paper benchmark.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/squeal-predict ] || ./scripts/setup.sh
exec .venv/bin/squeal-predict --config config/benchmark.yaml "$@"
