#!/usr/bin/env bash
# Input faults into ins-run and kf-fuse: time going backwards (two imu or gps records swapped) and a
# duplicated imu record. Both must be a clear error naming file:line (exit 65), never integrated
# silently (docs/records.md: t_s must not go backwards; a duplicated sample would integrate the
# same interval twice). And a truncated ULog through imu-capture: 65 naming the byte, -k exit 1.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
python3 - "$DATA/kf/short-sim.jsonl" <<'PY'
import sys
L = open(sys.argv[1]).read().splitlines(True)
imu = [i for i, l in enumerate(L) if '"type":"imu"' in l]
gps = [i for i, l in enumerate(L) if '"type":"gps"' in l]
a, b = imu[800], imu[801]
S = L[:]; S[a], S[b] = S[b], S[a]; open("imu-back.jsonl", "w").writelines(S)
open("imu-dup.jsonl", "w").writelines(L[:b] + [L[a]] + L[b:])
g, h = gps[10], gps[11]
S = L[:]; S[g], S[h] = S[h], S[g]; open("gps-back.jsonl", "w").writelines(S)
print(b + 1, h + 1, file=open("lines", "w"))
PY
read -r imu_line gps_line <lines
# known CASE: a bug found here and not fixed yet (reported); shown in the table, skipped by ctest
known=""

# expect CASE CMD WANT WHERE: status WANT and a one-line message naming WHERE
expect() {
  local case=$1 cmd=$2 want=$3 where=$4 st ok=1
  bash -o pipefail -c "$cmd" >/dev/null 2>err; st=$?
  [ "$st" = "$want" ] && { [ -z "$where" ] || grep -qF -- "$where" err; } && ok=0
  if [ $ok != 0 ] && [ "$case" = "$known" ] && [ $TABLE = 0 ]; then
    skip "$case" "known bug, reported (status $st: integrated silently)"; return
  fi
  result "$case" "$cmd" "$want${where:+, naming $where}" "status $st, \"$(lines_of err)\"" $ok
}
for tool in ins-run kf-fuse; do
  opts="--align-s 5 --yaw-deg 30"
  expect "$tool: imu time goes backwards" "$tool -i imu-back.jsonl $opts" 65 "imu-back.jsonl:$imu_line: field \"t_s\""
  expect "$tool: gps time goes backwards" "$tool -i gps-back.jsonl $opts" 65 "gps-back.jsonl:$gps_line: field \"t_s\""
  expect "$tool: duplicated imu record" "$tool -i imu-dup.jsonl $opts" 65 "imu-dup.jsonl:$imu_line"
done
# kf-fuse after ins-run (the documented pipeline): the duplicate stops ins-run first.
expect "ins-run | kf-fuse: duplicated imu record" "ins-run -i imu-dup.jsonl --align-s 5 --yaw-deg 30 | kf-fuse" 65 "imu-dup.jsonl:$imu_line"

head -c 50000 "$DATA/capture/pyulog_sample_log_small.ulg" >cut.ulg
expect "imu-capture: truncated ULog" "imu-capture --file cut.ulg" 65 "cut.ulg: byte 49990: file ends inside a message"
expect "imu-capture -k: truncated ULog" "imu-capture -k --file cut.ulg" 1 "the last message is cut off"
head -c 30000 "$DATA/capture/pymavlink_test.BIN" >cut.bin
expect "imu-capture: truncated DataFlash" "imu-capture --file cut.bin" 65 "cut.bin: byte"
finish
