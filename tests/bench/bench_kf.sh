#!/usr/bin/env bash
# Throughput of kf-fuse (15 states, 200 Hz imu, 1 Hz GPS, nav at 10 Hz) on this machine: samples/s
# by wall-clock and by CPU time (user + sys, steadier on a shared machine), best of 3 runs, and the
# ratio to a parse-only run (rec-cat --count) of the same ins-run output.
# usage: bench_kf.sh BUILD_DIR [TURNS]   (TURNS of a 60 s turn-and-leg pattern; 40: ~2,600 s, 525,000 samples)
set -euo pipefail
build=$1
turns=${2:-40}
bin=$build/tools
tmp=$(mktemp -d /tmp/ohby-bench-kf-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
python3 - "$turns" > "$tmp/profile.jsonl" <<'PY'
import json, sys
print(json.dumps({"type": "header", "schema": "ohby/segment/1", "producer": "bench_kf.sh", "time": "sim"}))
print(json.dumps({"type": "segment", "kind": "start", "t_s": 0, "lat_deg": 47.4, "lon_deg": 8.55, "h_m": 500,
                  "yaw_deg": 30, "speed_mps": 0}))
print(json.dumps({"type": "segment", "kind": "hold", "duration_s": 60}))
print(json.dumps({"type": "segment", "kind": "speed", "speed_mps": 15, "transition_s": 6}))
for i in range(int(sys.argv[1])):
    s = 1 if i % 2 == 0 else -1
    print(json.dumps({"type": "segment", "kind": "turn", "roll_deg": 28 * s, "turn_deg": 180 * s, "transition_s": 3}))
    print(json.dumps({"type": "segment", "kind": "hold", "duration_s": 30}))
PY
"$bin/nav-sim" -i "$tmp/profile.jsonl" --seed 1 --gyro-bias-dph 20 -15 10 --gyro-bias-instability-dph 3.5 \
  --gyro-corr-time-s 1000 --gyro-arw-dpsh 0.25 --accel-bias-mg 2 -1.5 1 --accel-vrw-mpsh 0.03 --gps-rate-hz 1 \
  --gps-h-std-m 1 --gps-v-std-m 2 --truth-rate-hz 0 \
  | "$bin/ins-run" --align-s 30 --yaw-deg 30 --rate-hz 10 -o "$tmp/ins.jsonl"
n=$("$bin/rec-cat" --only imu --count "$tmp/ins.jsonl" | awk '$1 == "imu" {print $2}')
times() {  # best wall-clock and best CPU seconds of three runs: "wall cpu"
  local bw= bc=
  for _ in 1 2 3; do
    /usr/bin/time -o "$tmp/time" -f "%e %U %S" "$@" > /dev/null 2> /dev/null
    read -r w u s < "$tmp/time"
    bw=$(python3 -c "b='$bw'; print(min($w, float(b)) if b else $w)")
    bc=$(python3 -c "b='$bc'; c=$u+$s; print(min(c, float(b)) if b else c)")
  done
  echo "$bw $bc"
}
read -r base_w base_c <<< "$(times "$bin/rec-cat" --count "$tmp/ins.jsonl")"
row() {
  local name=$1; shift
  local w c
  read -r w c <<< "$(times "$@")"
  python3 -c "print(f'{\"$name\":<44} {$n/$w:>10,.0f} samples/s wall  {$n/max($c,1e-9):>10,.0f} samples/s CPU  {$c/max($base_c,1e-9):5.2f} x baseline CPU')"
}
echo "bench_kf: $n imu samples at 200 Hz, 1 Hz GPS (ins-run output, JSONL); best of 3; baseline = rec-cat --count"
row "baseline: rec-cat --count" "$bin/rec-cat" --count "$tmp/ins.jsonl"
row "kf-fuse, nav at 10 Hz, imu not forwarded" "$bin/kf-fuse" -i "$tmp/ins.jsonl" --drop-imu
row "kf-fuse, nav at 10 Hz, imu forwarded" "$bin/kf-fuse" -i "$tmp/ins.jsonl"
