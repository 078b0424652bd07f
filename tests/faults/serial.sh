#!/usr/bin/env bash
# A serial device unplugged mid-capture: socat joins two ptys, imu-capture --device reads one, NMEA
# from a real receiver log is written into the other, then socat is killed (the pty goes away, as a
# pulled USB adapter does). imu-capture must exit 74 naming the device, with every record of the
# bytes sent written (same records as the same bytes replayed with --file) and the raw log complete.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
command -v socat >/dev/null || { skip "serial: device unplugged" "socat not installed"; finish; }
socat pty,raw,echo=0,link=dev pty,raw,echo=0,link=peer 2>socat.err &
socat_pid=$!
for _ in $(seq 100); do [ -e dev ] && [ -e peer ] && break; sleep 0.05; done
imu-capture --device dev --baud 9600 --timeout-s 20 --raw-log raw.nmea -o live.jsonl 2>err &
cap=$!
sleep 0.3
head -n 120 "$DATA/capture/neo-m8n.log" >sent.nmea
# written in bursts, as a receiver sends its epochs
split -l 20 sent.nmea part.
for p in part.*; do cat "$p" >peer; sleep 0.1; done
sleep 0.5
kill "$socat_pid"; wait "$socat_pid" 2>/dev/null
start=$(date +%s%N)
timeout 15 tail --pid=$cap -f /dev/null; wait $cap; st=$?
took_ms=$(( ($(date +%s%N) - start) / 1000000 ))
imu-capture -q --file sent.nmea -o replay.jsonl 2>/dev/null
live=$(grep -c '"type":"gps"' live.jsonl)
replay=$(grep -c '"type":"gps"' replay.jsonl)
ok=1
[ $st = 74 ] && grep -q "dev" err && [ "$live" = "$replay" ] && [ "$live" -gt 0 ] && \
  cmp -s <(grep -v '^{"type":"header"' live.jsonl) <(grep -v '^{"type":"header"' replay.jsonl) && cmp -s raw.nmea sent.nmea && ok=0
result "serial: device unplugged mid-capture" "imu-capture --device PTY --raw-log raw.nmea; kill socat" \
  "74 naming the device, every record written" \
  "status $st after ${took_ms} ms, \"$(tail -1 err)\", $live gps records live, $replay from the bytes sent, raw log $(cmp -s raw.nmea sent.nmea && echo identical || echo DIFFERENT)" $ok
finish
