#!/usr/bin/env bash
# Rehearses a basin session closed-loop and puts it beside its simulated twin: the bundled
# report in docs/results/twin/. `holdfast basin --dry-run` (QTM and PLC emulators, the plant
# between them, in config/environments/current_and_wind.toml), recorded; the operator resets
# and enables the thrusters, gives a setpoint 8 m north, 4 m east, 10°, lowers a gain, and
# brings the vessel back; then `holdfast twin`. About 75 s of wall time (530 s of vessel time).
#
#   bash scripts/dry_run_twin_example.sh [OUT]     (default docs/results/twin)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-docs/results/twin}"
cargo build --release -q -p holdfast
hf="${CARGO_TARGET_DIR:-target}/release/holdfast"
work="$(mktemp -d)"
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
prefix="dryrun_example_$$_"
# The bundled basin set, its relative paths made absolute, with the example's environment.
sed "s#\"\.\./#\"$PWD/config/#" config/sets/basin.toml > "$work/basin.toml"
sed -i "/^plant_config/a environment = \"$PWD/config/environments/current_and_wind.toml\"" "$work/basin.toml"
"$hf" basin --dry-run --set "$work/basin.toml" --ipc-prefix "$prefix" --record "$work/rec" > "$work/set.log" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q "QTM session with" "$work/set.log" && break; sleep 0.1; done
"$hf" thrusters reset --ipc-prefix "$prefix"
"$hf" thrusters enable --ipc-prefix "$prefix"
"$hf" setpoint --ipc-prefix "$prefix" 8 4 10
sleep 25
"$hf" param set pid.kp_x 3e5 --ipc-prefix "$prefix"
sleep 10
"$hf" setpoint --ipc-prefix "$prefix" 0 0 0
sleep 40
kill -INT "$pid"
wait "$pid"
tail -3 "$work/set.log"
mkdir -p "$out"
"$hf" twin "$work"/rec/*.mcap --out "$work/twin" --label "basin dry run"
cp "$work"/twin/comparison.md "$work"/twin/comparison.json "$work"/twin/*.svg "$out"/
echo "report: $out/comparison.md"
