#!/usr/bin/env bash
# Demo: the replay node and the predictor node talking over DDS (localhost only, own domain
# id) on the bundled bag; a monitor prints the unstable frequencies and levels as they
# come; then the offline validation report of the same bag.  Works from a fresh clone
# (creates .venv with scripts/setup.sh when it is missing).
#
#   scripts/demo.sh                 # rate 2x, report in ./demo_report
#   RATE=1 BAG=path/to/bag OUT=dir scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || ./scripts/setup.sh
PY=.venv/bin/python
BAG=${BAG:-bags/benchmark_curve}
RATE=${RATE:-2.0}
OUT=${OUT:-demo_report}
case "$RATE" in *.*|*e*) ;; *) RATE="$RATE.0" ;; esac  # ROS double parameter
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# domain ids 1-100 keep the DDS ports below the ephemeral port range
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$((1 + $$ % 100))}
export PYTHONUNBUFFERED=1

pids=()
cleanup() {
  for p in "${pids[@]:-}"; do
    [ -n "$p" ] && kill -INT "$p" 2>/dev/null || true
  done
  for p in "${pids[@]:-}"; do
    [ -n "$p" ] && wait "$p" 2>/dev/null || true
  done
}
trap cleanup EXIT

echo "== squeal_ros demo: bag $BAG at rate $RATE, ROS_DOMAIN_ID=$ROS_DOMAIN_ID (localhost)"
"$PY" -m squeal_ros.ros.predictor_node --ros-args --params-file config/benchmark.yaml \
  -p use_sim_time:=true -p inputs.timeout:=2.0 --log-level warn &
pids+=($!)
"$PY" -m squeal_ros.cli.monitor --every 1.0 &
pids+=($!)
sleep 3  # let the monitor discover the predictor's publishers (DDS discovery)
# republish the inputs only; wait (up to 20 s) until the predictor has subscribed
"$PY" -m squeal_ros.ros.replay_node --ros-args -p bag:="$BAG" -p rate:="$RATE" \
  -p "topics:=['/squeal/kinematics', '/squeal/friction']" -p wait_for_subscribers:=20.0 \
  -p progress_period:=5.0
sleep 1
cleanup
pids=()

echo
echo "== offline validation (no DDS): squeal-validate $BAG"
"$PY" -m squeal_ros.cli.validate "$BAG" --config config/benchmark.yaml --out "$OUT"
echo "report: $OUT/report.md"
