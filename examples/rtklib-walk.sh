#!/usr/bin/env bash
# Real data (examples/data/rtklib-walk: hand-held MEMS IMU and RTK receiver, walking, 134 s):
# kf-fuse with 15 s GPS outages inserted 25 s after the first IMU sample and every 45 s, in four
# variants {GPS velocity on, off} x {ZUPT off, on}; nav-eval measures, per outage, the largest
# horizontal error against the RTK-fixed epochs inside it and the settled error (largest from 5 s
# after its end to the next outage). usage: rtklib-walk.sh BUILD OUT
#
# Set-up (examples/data/rtklib-walk/PROVENANCE.md has the sources):
# - imu_1730_sf.csv: t_gps1970_s, accel [g], gyro [rad/s], four unused columns; IMU axes to body
#   roll/pitch/yaw 180, 0, -90 deg (imu-capture --mount-rpy-deg), so kf-fuse gets body-frame records.
# - The first 2.5 s are still (|w| < 0.4 deg/s, f within 0.15 m/s^2): --align-s 2.5 levels there.
#   A MEMS gyro cannot gyrocompass, so yaw comes from the GPS course once faster than 0.8 m/s
#   (walking is 1.0-1.4 m/s).
# - Lever arm: the IMU is 0.05 m right of the system origin, which is the antenna (the source's
#   gnss offset is 0), so the antenna in body axes (forward, right, down) from the IMU is
#   l_ba_b = (0, -0.05, 0) m.
# - Noise (imu.json) from the published figures, Gauss-Markov time 3600 s:
#     gyro ARW   0.0038 deg/s/sqrt(Hz) = 0.0038 deg/sqrt(s) * sqrt(3600 s/h) = 0.228 deg/sqrt(h)
#     accel VRW  70 ug/sqrt(Hz) = 70e-6 * 9.80665 m/s^2/sqrt(Hz) * 60 = 0.0412 m/s/sqrt(h)
#     gyro bias  3.8e-5 deg/s^2/sqrt(Hz) driving noise q: GM std = q sqrt(tau/2)
#                = 3.8e-5 * sqrt(1800) deg/s = 1.61e-3 deg/s = 5.80 deg/h
#     accel bias 7 ug/sqrt(Hz): 7e-6 g * sqrt(1800) = 0.297 mg
#   turn-on biases: the still start shows gyro biases of 340-680 deg/h and |f| 1 % above gravity,
#   hence initial stds of 1000 deg/h and 20 mg.
set -euo pipefail
build=$1
out=$2
bin=$build/tools
data=$(cd "$(dirname "$0")" && pwd)/data/rtklib-walk
mkdir -p "$out"
w=$out/rtklib-walk
mkdir -p "$w"
rm -f "$w"/eval-*.txt

xz -dc "$data/imu_1730_sf.csv.xz" >"$w/imu_1730_sf.csv"
xz -dc "$data/gnss_1730_sf.pos.xz" >"$w/gnss_1730_sf.pos"
"$bin/imu-capture" --file "$w/imu_1730_sf.csv" -q \
  --columns t_gps1970_s,fx_g,fy_g,fz_g,wx_radps,wy_radps,wz_radps,-,-,-,- \
  --mount-rpy-deg 180 0 -90 -o "$w/imu.jsonl"
"$bin/imu-capture" --file "$w/gnss_1730_sf.pos" -q -o "$w/gps.jsonl"

# Outage windows in the stream's time base (GPS seconds of week), from the first imu sample.
t0=$(grep -m1 '"type":"imu"' "$w/imu.jsonl" | sed 's/.*"t_s":\([-0-9.e+]*\).*/\1/')
windows=$(awk -v t0="$t0" 'BEGIN { for (s = 25; s + 15 <= 134; s += 45) printf "%.3f:%.3f ", t0 + s, t0 + s + 15 }')
outage_args=()
for win in $windows; do outage_args+=(--gps-outage "$win"); done

# With the published figures alone the filter is overconfident within seconds of walking (roll std
# 0.03 deg, gyro bias estimates beyond 3 deg/s, hundreds of fixes rejected by the gate): they leave
# out what dominates a hand-held MEMS IMU in tight turns, scale-factor and misalignment errors of
# ~0.5-1 % at rates up to 110 deg/s (0.5-1 deg/s while turning) and accelerometer scale and
# vibration errors under +-3 m/s^2 steps. The process noise is raised to cover them: ARW
# 30 deg/sqrt(h) (0.5 deg/sqrt(s)), VRW 1.2 m/s/sqrt(h) (0.02 m/s/sqrt(s)); the gyro bias starts at
# the still window's mean rate (--align-gyro-bias), and the yaw from the course gets a 30 deg std
# (a hand-held unit points up to ~60 deg away from where it goes). The walk starts 8 s after the
# alignment and 3 s before the speed reaches 0.8 m/s: --restart-at-yaw fuses no fixes in those 3 s
# (they would pull the biases and tilt through a yaw ~140 deg wrong) and restarts the filter at the
# course yaw.
common=(--gps "$w/gps.jsonl" --config "$data/imu.json" --gyro-arw-dpsh 30 --accel-vrw-mpsh 1.2
        --align-s 2.5 --align-gyro-bias --yaw-speed-mps 0.8 --yaw-course-std-deg 30 --restart-at-yaw
        --lever-arm-m 0 -0.05 0 --rate-hz 20 --drop-imu -q "${outage_args[@]}")
variants=("vel" "vel+zupt" "novel" "novel+zupt")
for v in "${variants[@]}"; do
  args=()
  case $v in *novel*) args+=(--no-gps-vel) ;; esac
  case $v in *zupt*) args+=(--zupt) ;; esac
  "$bin/kf-fuse" -i "$w/imu.jsonl" "${common[@]}" "${args[@]}" -o "$w/kf-$v.jsonl"
  # Against the RTK-fixed epochs (the truth); the RTK-float epochs (RTKLIB Q 2) as a second,
  # poorer reference: after 87 s there are no fixed epochs. Settled errors from 2 and 5 s after
  # each outage (the last outage ends 2.5 s before the data).
  for fix in rtk_fixed rtk_float; do
    for settle in 2 5; do
      "$bin/nav-eval" "$w/kf-$v.jsonl" --truth "$w/gps.jsonl" --truth-fix "$fix" --settle-s "$settle" \
        -o "$w/eval-$v-$fix-$settle.txt"
    done
  done
done

# The table: per outage and variant, the largest horizontal error inside it / the settled errors [m].
awk -v t0="$t0" '
  FNR == 1 { name = FILENAME; sub(/.*eval-/, "", name); sub(/\.txt$/, "", name)
             settle = name; sub(/.*-/, "", settle); sub(/-[0-9]+$/, "", name); in_out = 0 }
  /^outages/ { in_out = 1; getline; next }
  /^consistency/ { in_out = 0 }
  in_out && NF == 5 { key = sprintf("%.0f", $1 - t0); if (!(key in end)) ks[++n] = key
                      end[key] = sprintf("%.0f", $2 - t0); drift[name, key] = $3; settled[name, settle, key] = $5 }
  END {
    nv = split("vel vel+zupt novel novel+zupt", v, " ")
    print "15 s GPS outages, horizontal error [m]: largest inside the outage / largest from 2 s and"
    print "from 5 s after its end to the next outage (- : no epoch of that truth there)"
    printf "%-9s %-10s", "outage s", "truth"
    for (i = 1; i <= nv; i++) printf " %22s", v[i]
    printf "\n"
    for (j = 1; j <= n; j++) {
      key = ks[j]
      for (f = 1; f <= 2; f++) {
        fix = f == 1 ? "rtk_fixed" : "rtk_float"
        printf "%-9s %-10s", key ".." end[key], fix
        for (i = 1; i <= nv; i++) {
          nm = v[i] "-" fix
          printf " %22s", drift[nm, key] " / " settled[nm, 2, key] " / " settled[nm, 5, key]
        }
        printf "\n"
      }
    }
  }' "$w"/eval-*.txt | tee "$out/rtklib-walk.txt"

# Why the raised process noise: the same run with GPS throughout (no outages), GPS velocity on,
# with the published figures alone and with the raised noise.
{
echo "GPS throughout, horizontal error against the RTK-fixed epochs from 15 s (after the restart at the"
echo "course yaw), and the fixes the gate rejected:"
for noise in published raised; do
  args=(--config "$data/imu.json")
  [ "$noise" = raised ] && args+=(--gyro-arw-dpsh 30 --accel-vrw-mpsh 1.2)
  "$bin/kf-fuse" -i "$w/imu.jsonl" --gps "$w/gps.jsonl" "${args[@]}" --align-s 2.5 --align-gyro-bias \
    --yaw-speed-mps 0.8 --yaw-course-std-deg 30 --restart-at-yaw --lever-arm-m 0 -0.05 0 --rate-hz 20 --drop-imu -q \
    --innovations "$w/innovations-$noise.jsonl" -o "$w/kf-gps-$noise.jsonl"
  rejected=$(grep -c '"accepted":false' "$w/innovations-$noise.jsonl" || true)
  updates=$(grep -c '"kind":"gps_' "$w/innovations-$noise.jsonl" || true)
  "$bin/nav-eval" "$w/kf-gps-$noise.jsonl" --truth "$w/gps.jsonl" --from-s "$(awk -v t="$t0" 'BEGIN { printf "%.3f", t + 15 }')" \
    | awk -v n="$noise" -v r="$rejected" -v u="$updates" \
        '/^horizontal/ { printf "  %-9s RMS %s m, max %s m; %s of %s gps updates rejected\n", n, $2, $3, r, u }'
done
} | tee -a "$out/rtklib-walk.txt"
