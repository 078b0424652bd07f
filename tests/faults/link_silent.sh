#!/usr/bin/env bash
# A link that goes silent mid-upload: uav-sim as the vehicle behind a proxy that stops forwarding
# anything (heartbeats too) after the vehicle's third item request. mission-upload start must give
# up within its documented timeouts (docs/mission-upload.md: --item-timeout-ms per item, --retries
# retransmissions, then exit 75; 69 if the heartbeat timeout comes first) with a message, never hang.
# Then the vehicle is SIGSTOPped mid-upload (no proxy): the same, from a frozen peer.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
python3 - <<'PY'
with open("m.jsonl", "w") as f:
    f.write('{"type":"header","schema":"ohby/mission/1","producer":"faults"}\n')
    f.write('{"type":"mission","name":"m","lat_min_deg":44.99,"lat_max_deg":45.01,"lon_min_deg":9.99,"lon_max_deg":10.01,"alt_max_m":120}\n')
    for i in range(40):
        f.write(f'{{"type":"waypoint","seq":{i},"lat_deg":{45 + i * 1e-4},"lon_deg":10.0,"alt_m":{0 if i == 0 else 20}}}\n')
PY
# timed CASE CMD: runs CMD (bounded by timeout 60), sets st and ms
timed() { local t0; t0=$(date +%s%N); timeout 60 bash -c "$1" >/dev/null 2>err; st=$?; ms=$(( ($(date +%s%N) - t0) / 1000000 )); }

start_sim ev.jsonl --max-run-s 40
rm -f proxy.port
python3 "$FAULTS/silent_proxy.py" --to-port "$PORT" --port-file proxy.port --requests 3 --max-run-s 40 2>proxy.err &
proxy=$!
for _ in $(seq 200); do [ -s proxy.port ] && break; sleep 0.025; done
cmd="mission-upload --link udp:127.0.0.1:$(cat proxy.port) --item-timeout-ms 250 --timeout-ms 500 --retries 3 start -i m.jsonl"
timed "$cmd"
# the bound: every step's retries (4 x 500 ms at most) or the 3 s heartbeat timeout, plus start-up
ok=1; { [ $st = 75 ] || [ $st = 69 ]; } && [ $ms -lt 8000 ] && [ "$(wc -l <err)" -ge 1 ] && ok=0
result "link silent mid-upload (proxy drops all after 3 item requests)" "${cmd/127.0.0.1:*--item/PROXY --item}" \
  "75 (or 69) with a message, within the timeouts" "status $st after $ms ms, \"$(tail -1 err)\"" $ok
kill $proxy $SIM_PID 2>/dev/null; wait 2>/dev/null

# A frozen vehicle: SIGSTOP uav-sim right after the upload begins.
start_sim ev2.jsonl --max-run-s 40
cmd="mission-upload --link udp:127.0.0.1:$PORT --item-timeout-ms 250 --timeout-ms 500 --retries 3 start -i m.jsonl"
( sleep 0.005; kill -STOP $SIM_PID 2>/dev/null ) &
timed "$cmd"
kill -CONT $SIM_PID 2>/dev/null; kill $SIM_PID 2>/dev/null; wait 2>/dev/null
ok=1; { [ $st = 75 ] || [ $st = 69 ] || [ $st = 0 ]; } && [ $ms -lt 8000 ] && ok=0
result "vehicle SIGSTOPped mid-upload" "uav-sim & mission-upload ... start; kill -STOP uav-sim after 5 ms" \
  "75 or 69 with a message (0 if the upload beat the stop), within the timeouts" "status $st after $ms ms, \"$(tail -1 err)\"" $ok
finish
