#!/usr/bin/env bash
# Planner speed bars of issue 7 on the shared Moving AI maps, measured by `elos-plan bench`, run
# RUNS times (default 2: the machine is shared, so compare runs and the "median / flood" column).
# usage: bench_plan.sh BUILD_DIR [RUNS] [MOVINGAI_DIR]
# Bars: A* <= 1.5 ms and JPS <= 0.2 ms median on Boston_2_256; JPS <= 2.5 ms on maze512-32-9;
# 3D A* <= 5 ms on Simple.3dmap.
set -euo pipefail
bin=$1/tools/elos-plan
runs=${2:-2}
m=${3:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/data/movingai}
if [ ! -d "$m" ]; then
  echo "bench_plan: $m not found (the shared Moving AI maps): skipped" >&2
  exit 0
fi
for r in $(seq 1 "$runs"); do
  echo "## run $r of $runs"
  "$bin" bench --movingai "$m/Boston_2_256.map" "$m/Boston_2_256.map.scen" --algo astar,jps
  "$bin" bench --movingai "$m/maze512-32-9.map" "$m/maze512-32-9.map.scen" --algo jps,theta
  "$bin" bench --movingai "$m/Simple.3dmap" "$m/Simple.3dmap.3dscen" --algo astar,jps,theta
done
