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
# start_vehicle NAME ARGS...: node-mavlink vehicle on a free port, written to NAME.port
start_vehicle() {
  local name=$1; shift
  node "$here/vehicle.mjs" --port-file "$name.port" --log "$name.log" --max-run-s 60 "$@" 2>"$name.err" &
  VPID=$!
  for _ in $(seq 200); do [ -s "$name.port" ] && break; sleep 0.05; done
  [ -s "$name.port" ] || { echo "node vehicle did not start:" >&2; cat "$name.err" >&2; exit 1; }
  PORT=$(cat "$name.port")
}
mu() { timeout 30 "$tools/mission-upload" --link "udp:127.0.0.1:$PORT" "$@"; }
start_vehicle vehicle --serve "$here/served.json"
# the CLI cases' square mission, with two rally points (one relative to home, one AMSL)
mission=$tmp/square-rally.jsonl
{ cat "$here/../cli/mission-upload/square.jsonl"
  echo '{"type":"rally","seq":0,"lat_deg":45.0004,"lon_deg":10.0008,"alt_m":30,"name":"east"}'
  echo '{"type":"rally","seq":1,"lat_deg":44.9995,"lon_deg":9.9995,"alt_m":140,"alt_ref":"amsl"}'; } > "$mission"

# 1. ohby downloads the mission node-mavlink serves.
mu download > served.jsonl
python3 "$here/check.py" download "$here/served.json" served.jsonl
# 2. start: upload (mission + fence + rally), ohby's own verification by download, MISSION_START.
mu start -i "$mission" --save sent.jsonl
python3 "$here/check.py" upload "$mission" vehicle.log
python3 "$here/check.py" rally "$mission" vehicle.log
mu download --mission-type rally > rally.jsonl
[ "$(grep -c '"type":"rally"' rally.jsonl)" = 2 ] || { echo "FAIL rally download from node-mavlink: $(cat rally.jsonl)" >&2; exit 1; }
# 3. stop (pause, then download: the remaining way-points), continue, cancel with RTL.
mu stop > remaining.jsonl
grep -q '"type":"waypoint"' remaining.jsonl
mu continue
mu cancel --rtl
python3 "$here/check.py" commands vehicle.log 300 193:0 193:1 193:0 20
grep -q '"event":"cleared","mission_type":0' vehicle.log
kill $VPID

# 4. MAVLink 2 signing both ways: node-mavlink signs its frames and checks ours.
python3 -c 'import secrets; print(secrets.token_hex(32))' > key.hex
python3 -c 'import secrets; print(secrets.token_hex(32))' > other.hex
start_vehicle signed --signing-key key.hex
mu --signing-key key.hex --require-signing start -i "$mission"
python3 "$here/check.py" upload "$mission" signed.log
if grep -q '"event":"rejected"' signed.log; then echo "FAIL node-mavlink rejected a frame ohby signed" >&2; exit 1; fi
# a wrong key: the vehicle ignores us and we refuse its frames, so no heartbeat is heard (69)
set +e
mu --signing-key other.hex --require-signing --heartbeat-timeout-ms 1000 download > /dev/null 2> wrong.err
status=$?
set -e
[ $status -eq 69 ] || { echo "FAIL wrong signing key: exit $status, expected 69" >&2; cat wrong.err >&2; exit 1; }
grep -q '"event":"rejected","reason":"bad signature"' signed.log || { echo "FAIL vehicle did not see a bad signature" >&2; exit 1; }
echo "ok signing: signed upload accepted both ways; a wrong key is refused (69)"
kill $VPID

# 5. Vehicles as they are in the field (vehicle.mjs modes, no loss here; trials.py runs them at
#    20 % loss). expect STATUS NAME TEXT: the last command's exit status and a text of NAME.err.
expect() {
  [ "$status" = "$1" ] || { echo "FAIL $2: exit $status, expected $1" >&2; cat "$2.err" >&2; exit 1; }
  grep -qF -- "$3" "$2.err" || { echo "FAIL $2: no \"$3\" in:" >&2; cat "$2.err" >&2; exit 1; }
}
# no fence vertex or rally point ever reached the vehicle's mission slot
no_fence_in_mission() {
  python3 - "$1" <<'PY' || exit 1
import json, sys
ups = [json.loads(l) for l in open(sys.argv[1]) if '"uploaded"' in l]
bad = [u for u in ups if u["mission_type"] == 0 and any(i["command"] >= 5000 for i in u["items"])]
last = [u for u in ups if u["mission_type"] == 0][-1]["items"]
if bad or len(last) != 6:
    print(f"FAIL mission slot: {len(last)} items, fence/rally items in {len(bad)} mission uploads"); sys.exit(1)
PY
}
start_vehicle notypes --no-mission-types
set +e; mu start -i "$mission" 2> notypes.err; status=$?; set -e
expect 1 notypes "not sent: fence (8 items), rally (2 items) (AUTOPILOT_VERSION lacks MAV_PROTOCOL_CAPABILITY_MISSION_FENCE/_RALLY)"
no_fence_in_mission notypes.log
kill $VPID
start_vehicle noav --no-mission-types --no-autopilot-version
set +e; mu start -i "$mission" 2> noav.err; status=$?; set -e
expect 1 noav "not sent: fence (8 items), rally (2 items) (fence upload: the vehicle answered with MISSION_REQUEST_INT 0 for mission type 0"
no_fence_in_mission noav.log
kill $VPID
echo "ok no fence protocol: fence and rally skipped with one warning (exit 1), by AUTOPILOT_VERSION or by the answer; mission slot untouched"
start_vehicle nopos --no-position
mu start -i "$mission" 2> nopos-start.err
set +e; mu --timeout-ms 300 stop > nopos-remaining.jsonl 2> nopos.err; status=$?; set -e
expect 0 nopos "position unknown (the vehicle sent no GLOBAL_POSITION_INT): way-point 0 of the remaining mission is the vehicle's home (HOME_POSITION)"
grep -q '"type":"waypoint","seq":1' nopos-remaining.jsonl
mu download > nopos-down.jsonl
[ "$(grep -c '"type":"waypoint"' nopos-down.jsonl)" = 7 ] || { echo "FAIL download without a position stream: $(cat nopos-down.jsonl)" >&2; exit 1; }
kill $VPID
echo "ok no position stream: stop pauses and writes the remaining way-points (position unknown, exit 0); download needs no position"
start_vehicle noclear --ignore-clear-all
mu start -i "$mission"
set +e; mu --timeout-ms 200 cancel --rtl 2> noclear.err; status=$?; set -e
expect 75 noclear "MAV_CMD_NAV_RETURN_TO_LAUNCH was sent anyway and acknowledged: the vehicle is returning to launch"
python3 "$here/check.py" commands noclear.log 300 193:0 20
kill $VPID
echo "ok cancel --rtl: the RTL goes out though MISSION_CLEAR_ALL is not acknowledged (exit 75, said so)"
start_vehicle nopause --ignore-pause
mu start -i "$mission"
set +e; mu --timeout-ms 200 cancel 2> nopause.err; status=$?; set -e
expect 75 nopause "failed step: pause (MAV_CMD_DO_PAUSE_CONTINUE 0)"
# the clear went on after the unanswered pause: what the vehicle holds comes from a download, not
# "its mission, unchanged"
grep -q "unchanged" nopause.err && { echo "FAIL nopause: the cleared mission reported unchanged:" >&2; cat nopause.err >&2; exit 1; }
kill $VPID
echo "ok cancel: a vehicle that ignores the pause is cleared anyway, and the report says what it holds (exit 75)"
start_vehicle silent --silent-mid-transfer-s 4
set +e; mu start -i "$mission" 2> silent.err; status=$?; set -e
expect 69 silent "vehicle silent for"
expect 69 silent "failed step: mission upload; the vehicle holds unknown"
kill $VPID
echo "ok silent mid-transfer: exit 69, the step and the unknown state named"
echo "ok interop: download, start (mission, fence, rally), stop, continue, cancel --rtl, signing, vehicles without fence protocol, position stream, pause or clear ACK, and a silent one, against node-mavlink"
