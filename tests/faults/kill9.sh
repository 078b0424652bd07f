#!/usr/bin/env bash
# kill -9 during mission-edit -i at random moments: after every trial the file is the old or the
# new version (sha256), never partial, and the next edit goes through. KILL_TRIALS trials (200, about
# 16 s; also under ctest), random delays from a fixed seed over 0 to 1.4 times one edit's time
# (at least 70 ms; an edit of this 5000-way-point mission takes about 50 ms, most of it fsync).
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
trials=${KILL_TRIALS:-200}
RANDOM=${KILL_SEED:-10}

python3 - <<'PY'
import json
with open("m.jsonl", "w") as f:
    f.write('{"type":"header","schema":"ohby/mission/1","producer":"faults"}\n')
    f.write('{"type":"mission","name":"big","lat_min_deg":47.3,"lat_max_deg":47.5,"lon_min_deg":8.4,"lon_max_deg":8.7,"alt_max_m":120}\n')
    for i in range(5000):
        f.write(json.dumps({"type": "waypoint", "seq": i, "lat_deg": 47.3977 + i * 1e-5,
                            "lon_deg": 8.5456 + (i % 100) * 1e-5, "alt_m": 20}) + "\n")
PY
# The two versions the edits alternate between (way-point 1 at 30 m or at 40 m).
mission-edit -i m.jsonl modify 1 --alt-m 30 || exit 70
h30=$(sha256sum <m.jsonl)
cp m.jsonl v30.jsonl
t0=$(date +%s%N)
mission-edit -i m.jsonl modify 1 --alt-m 40 || exit 70
t1=$(date +%s%N)
h40=$(sha256sum <m.jsonl)
# The delays span 0 to 1.4 times one edit's time here (at least 70 ms), so that kills fall before,
# during and after the write also in a slow (sanitizer) build or on a loaded machine: with a fixed
# 70 ms an ASan build on a busy machine finished no edit in 200 trials.
span_ms=$(( (t1 - t0) * 14 / 10000000 ))
[ "$span_ms" -lt 70 ] && span_ms=70
cur=40
old=0 new=0 bad=0 max_left=0
for ((i = 0; i < trials; i++)); do
  next=$((cur == 40 ? 30 : 40))
  mission-edit -i m.jsonl modify 1 --alt-m $next 2>/dev/null &
  pid=$!
  d_ms=$((RANDOM % span_ms))
  sleep "$((d_ms / 1000)).$(printf %03d $((d_ms % 1000)))"
  kill -9 $pid 2>/dev/null
  wait $pid 2>/dev/null
  h=$(sha256sum <m.jsonl)
  if [ "$h" = "$([ $cur = 40 ] && echo "$h40" || echo "$h30")" ]; then
    old=$((old + 1))
  elif [ "$h" = "$([ $next = 40 ] && echo "$h40" || echo "$h30")" ]; then
    new=$((new + 1)); cur=$next
  else
    bad=$((bad + 1)); cp m.jsonl "partial-$i.jsonl"
  fi
  left=$(find . -maxdepth 1 -name '.m.jsonl.*' | wc -l)
  [ "$left" -gt "$max_left" ] && max_left=$left
done
left_before=$(find . -maxdepth 1 -name '.m.jsonl.*' | wc -l)
mission-edit -i m.jsonl modify 1 --alt-m 30 2>err; st=$?
left_after=$(find . -maxdepth 1 -name '.m.jsonl.*' | wc -l)
ok=1
[ $bad = 0 ] && [ $old -gt 0 ] && [ $new -gt 0 ] && ok=0
result "kill -9 during mission-edit -i ($trials trials)" "mission-edit -i m.jsonl modify 1 --alt-m A & sleep 0-${span_ms}ms; kill -9" \
  "old or new version every time" "$old old, $new new, $bad partial" $ok
ok=1
[ $st = 0 ] && cmp -s m.jsonl v30.jsonl && [ "$left_after" = 0 ] && ok=0
result "kill -9: stale temporaries" "mission-edit -i m.jsonl modify 1 --alt-m 30 (after the trials)" \
  "edit ok, no temporary left" "$left_before stale .m.jsonl.XXXXXX before (at most $max_left), status $st, $left_after after" $ok
finish
