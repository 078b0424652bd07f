#!/usr/bin/env bash
# examples/reliability.sh — issue 10: the full fault table and the load tests, run on demand (not by
# ctest; the fast fault tests of tests/faults are). Prints Markdown tables on stdout.
#
#   examples/reliability.sh [BUILD] [faults|load|all]     (default: build all)
#
# Environment: LOAD_RECORDS (10000000), SMALL_RECORDS (1000000), MISSIONS (1000), KILL_TRIALS (500).
set -u -o pipefail
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-build}
case $build in /*) ;; *) build=$src/$build ;; esac
what=${2:-all}
tools=$build/tools
faults=$src/tests/faults
for t in nav-sim ins-run kf-fuse elos-plan mission-edit; do
  [ -x "$tools/$t" ] || { echo "reliability.sh: $tools/$t: not built (make -f Makefile.examples build)" >&2; exit 66; }
done
[ -x /usr/bin/time ] || { echo "reliability.sh: /usr/bin/time missing (apt-get install time)" >&2; exit 69; }
work=$(mktemp -d /tmp/ohby-reliability-XXXXXX)
trap 'rm -rf "$work"' EXIT
export PATH="$tools:$PATH" LC_ALL=C

# peak RSS [MiB] and wall time [s] from a GNU time -v log
rss_mib() { awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$1"; }
wall_s() { awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; i++) s = s * 60 + p[i]; printf "%.2f", s}' "$1"; }

# A straight 10 m/s flight of N IMU records at 200 Hz (first 6 s at rest for the alignment).
profile() {
  local records=$1
  local hold_s=$(( records / 200 - 10 ))
  cat <<EOF
{"type":"header","schema":"ohby/segment/1","producer":"reliability.sh","time":"sim"}
{"type":"segment","kind":"start","t_s":0,"lat_deg":47.4,"lon_deg":8.55,"h_m":500,"yaw_deg":30,"speed_mps":0}
{"type":"segment","kind":"hold","duration_s":6}
{"type":"segment","kind":"speed","speed_mps":10,"transition_s":4}
{"type":"segment","kind":"hold","duration_s":$hold_s}
EOF
}

# nav-sim | ins-run | kf-fuse [KF_OPTION...] > file, each stage under GNU time; prints one table row.
pipeline() {
  local records=$1 tag=$2
  shift 2
  local kf_opts=("$@")
  profile "$records" >"$work/p-$tag.jsonl"
  /usr/bin/time -v -o "$work/t-sim-$tag" nav-sim -i "$work/p-$tag.jsonl" --truth-rate-hz 0 --gps-rate-hz 5 -q \
    | /usr/bin/time -v -o "$work/t-ins-$tag" ins-run --align-s 5 --yaw-deg 30 --rate-hz 1 -q \
    | tee >(grep -c '"type":"imu"' >"$work/n-$tag") \
    | /usr/bin/time -v -o "$work/t-kf-$tag" kf-fuse --rate-hz 1 -q "${kf_opts[@]}" >"$work/kf-$tag.jsonl"
  local st=("${PIPESTATUS[@]}")
  sleep 0.2
  local kf_nav
  kf_nav=$(grep -c '"type":"nav"' "$work/kf-$tag.jsonl")
  echo "| nav-sim \\| ins-run \\| kf-fuse${kf_opts[*]:+ ${kf_opts[*]}} | $(cat "$work/n-$tag") imu records | status ${st[0]} ${st[1]} ${st[3]} | $(rss_mib "$work/t-sim-$tag") | $(rss_mib "$work/t-ins-$tag") | $(rss_mib "$work/t-kf-$tag") | $kf_nav kf nav records | $(wall_s "$work/t-kf-$tag") s |"
  rm -f "$work/kf-$tag.jsonl"
}

load() {
  echo "### Load"
  echo
  echo "| pipeline | input | exit statuses | nav-sim peak RSS [MiB] | ins-run peak RSS [MiB] | kf-fuse peak RSS [MiB] | output | wall |"
  echo "|---|---|---|---|---|---|---|---|"
  pipeline "${SMALL_RECORDS:-1000000}" small
  pipeline "${LOAD_RECORDS:-10000000}" large
  # The smoother keeps its covariances: a 1-hour 200 Hz log (issue 5: must fit in 1 GiB).
  pipeline 720000 hour --smooth --drop-imu
  echo
  # elos-plan --jobs 2 over 1,000 missions: the example hall mission moved by a different offset
  # each time, so every mission is planned on its own grid.
  local n=${MISSIONS:-1000}
  mkdir -p "$work/missions"
  python3 - "$src/tests/data/plan/hall-mission.jsonl" "$work/missions" "$n" <<'EOF'
import json, sys
src, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
lines = [json.loads(l) for l in open(src) if l.strip()]
for i in range(n):
    dlat, dlon = (i % 40) * 0.004, (i // 40) * 0.006
    with open(f"{out}/m{i:04d}.jsonl", "w") as f:
        for r in lines:
            r = dict(r)
            for k in ("lat_deg", "lat_min_deg", "lat_max_deg"):
                if k in r: r[k] = round(r[k] + dlat, 9)
            for k in ("lon_deg", "lon_min_deg", "lon_max_deg"):
                if k in r: r[k] = round(r[k] + dlon, 9)
            if r.get("type") == "mission": r["name"] = f"hall-{i}"
            f.write(json.dumps(r, separators=(",", ":")) + "\n")
EOF
  /usr/bin/time -v -o "$work/t-plan" elos-plan --jobs 2 -q --obstacles "$src/tests/data/plan/building.geojson" \
    "$work"/missions/m*.jsonl -o "$work/planned.jsonl"
  local st=$?
  local planned legs failed
  planned=$(grep -c '"type":"mission"' "$work/planned.jsonl")
  legs=$(grep -c '"type":"plan"' "$work/planned.jsonl")
  failed=$(grep '"type":"plan"' "$work/planned.jsonl" | grep -vc '"status":"ok"')
  echo "| batch | missions | exit status | missions out | plan records (legs) | legs failed | peak RSS [MiB] | wall |"
  echo "|---|---|---|---|---|---|---|---|"
  echo "| elos-plan --jobs 2 --obstacles building.geojson | $n | $st | $planned | $legs | $failed | $(rss_mib "$work/t-plan") | $(wall_s "$work/t-plan") s |"
  echo
}

faults_table() {
  echo "### Faults"
  echo
  echo "| fault case | command | expected | result |"
  echo "|---|---|---|---|"
  for s in output inplace inputs serial link_silent; do
    bash "$faults/$s.sh" "$tools" "$src" --table
  done
  KILL_TRIALS=${KILL_TRIALS:-500} bash "$faults/kill9.sh" "$tools" "$src" --table
  if [ -x "$build/tests/fault_truncation" ]; then
    "$build/tests/fault_truncation" --table --stride 1
  else
    echo "| truncation | fault_truncation | every prefix | not built |"
  fi
  echo
}

header() {
  echo "# Reliability results (issue 10)"
  echo
  echo "Produced by \`examples/reliability.sh\` (\`make -f Makefile.examples reliability\`) on $(date -u +%Y-%m-%d),"
  echo "$(nproc) cores, $(basename "$build") build, user $(id -un). A FAIL row is a bug found and not fixed."
  echo
}

case $what in
  faults) faults_table ;;
  load) load ;;
  all) header; faults_table; load ;;
  *) echo "usage: reliability.sh [BUILD] [faults|load|all]" >&2; exit 64 ;;
esac
