#!/usr/bin/env bash
# Interoperability of ohby's mission-upload with node-mavlink (an independent MAVLink v2
# implementation) acting as the vehicle, over a real UDP socket on loopback.
# usage: run.sh TOOLS_DIR   (needs `npm ci` in tests/interop first: make -f Makefile.examples deps does it)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
tools=$(cd "$1" && pwd)
if [ ! -d "$here/node_modules/node-mavlink" ]; then
  echo "node-mavlink is not installed: run 'npm ci' in $here (make -f Makefile.examples deps does)" >&2
  exit 1
fi
tmp=$(mktemp -d /tmp/ohby-interop-XXXXXX)
trap 'kill $VPID 2>/dev/null || true; rm -rf "$tmp"' EXIT
cd "$tmp"
node "$here/vehicle.mjs" --port-file port --log vehicle.log --serve "$here/served.json" --max-run-s 60 2>vehicle.err &
VPID=$!
for _ in $(seq 200); do [ -s port ] && break; sleep 0.05; done
[ -s port ] || { echo "node vehicle did not start:" >&2; cat vehicle.err >&2; exit 1; }
mu() { timeout 30 "$tools/mission-upload" --link "udp:127.0.0.1:$(cat port)" "$@"; }
mission=$here/../cli/mission-upload/square.jsonl

# 1. ohby downloads the mission node-mavlink serves.
mu download > served.jsonl
python3 "$here/check.py" download "$here/served.json" served.jsonl
# 2. start: upload (mission + fence), ohby's own verification by download, MISSION_START.
mu start -i "$mission" --save sent.jsonl
python3 "$here/check.py" upload "$mission" vehicle.log
# 3. stop (pause, then download: the remaining way-points), continue, cancel with RTL.
mu stop > remaining.jsonl
grep -q '"type":"waypoint"' remaining.jsonl
mu continue
mu cancel --rtl
python3 "$here/check.py" commands vehicle.log 300 193:0 193:1 193:0 20
grep -q '"event":"cleared","mission_type":0' vehicle.log
echo "ok interop: download, start, stop, continue, cancel --rtl against node-mavlink"
