#!/usr/bin/env bash
# Issue 18's car bars over many noise draws: nav-sim drives examples/profiles/car-360s.jsonl (a 360 s
# drive with three stops, turns and a hill) as a ground vehicle with a consumer MEMS IMU mounted
# 90 deg in yaw plus an unknown 3-6 deg misalignment on each axis (signs and sizes from the seed),
# its engine vibrating (1 deg/s, 0.3 m/s^2 rms) and 1 Hz GNSS (1 m / 2 m, 0.1 m/s) with 15 s outages
# every 60 s (60-75, 120-135, ...). kf-fuse is given only the coarse mounting (--mount-rpy-deg 0 0 90)
# and fuses it in variants: no aids, --nhc, --nhc --estimate-mount (and with --level-start: the car
# stands level at the start; with --level-stops: level in roll at every stop), and --nhc with the
# exact mounting
# (a reference); then, the receiver giving positions only (nav-sim --gps-no-vel), without aids,
# --zupt, --nhc --estimate-mount and --zupt --nhc --estimate-mount. nav-eval scores each run.
#
# Prints per variant and outage the median / 90th percentile / worst max horizontal drift over the
# seeds, the mounting estimated against the truth, and per-seed comparisons of each position-only
# aid against no aids. usage: kf-car-montecarlo.sh BUILD OUT [N, default 20] [--gate]
#
# --gate (exit 1): the issue's bars: with --nhc --estimate-mount every outage's median max drift
# <= 5 m and the median mounting error of the observable axes (pitch, yaw) <= 0.5 deg; on
# position-only GNSS, every aid no worse than without (horizontal RMS and worst outage drift within
# 5 % + 0.05 m of the no-aid run) on every seed; with --level-stops too the median mounting error of
# every axis <= 0.5 deg. --gate-ci (the ctest case, a few seeds and
# variants): the drift bar, and on position-only GNSS no aid diverging (no run's horizontal RMS
# above twice the no-aid run's, and the median RMS ratio at most 1.25): the README says what is
# not met of the full bars; with --level-stops the median roll error <= 0.6 deg. VARIANTS="mount
# pos-none pos-zupt" picks variants, SEEDS="3 18" seeds, SIM_EXTRA more nav-sim options (e.g.
# "--accel-misalign-mrad 0 0 0 0 0 0 --gyro-misalign-mrad 0 0 0 0 0 0": orthogonal sensor axes),
# KF_EXTRA more kf-fuse options for every variant.
set -euo pipefail
build=$1
out=$2
n=${3:-20}
gate=${4:-}
bin=${OHBY_BIN:-$build/tools}  # OHBY_BIN: the tools directory (the ctest case)
src=$(cd "$(dirname "$0")/.." && pwd)
w=$out/kf-car-montecarlo
mkdir -p "$w"
rm -f "$w"/scores.jsonl
for seed in ${SEEDS:-$(seq 1 "$n")}; do
  # The misalignment of this seed: 3-6 deg per axis with a random sign (deterministic in the seed).
  read -r mr mp my < <(python3 -c "
import random
r = random.Random($seed)
print(*[round(r.choice((-1, 1)) * r.uniform(3, 6), 2) for _ in range(3)])")
  common=(-i "$src/examples/profiles/car-360s.jsonl" --vehicle ground --imu-grade consumer --seed "$seed"
    --imu-mount-rpy-deg "$mr" "$mp" "$(python3 -c "print(90 + $my)")" --vibration-dps 1 --vibration-mps2 0.3
    --gps-rate-hz 1 --gps-h-std-m 1 --gps-v-std-m 2 --gps-outage-periodic 60:15:60 --truth-rate-hz 10 ${SIM_EXTRA:-})
  "$bin/nav-sim" "${common[@]}" -o "$w/vel.jsonl"
  "$bin/nav-sim" "${common[@]}" --gps-no-vel -o "$w/pos.jsonl"
  # The truth's residual mounting after the coarse 0 0 90: C_s'_b = C(r, p, 90 + y) Rz(90)^T, as a
  # rotation vector (what kf-fuse reports).
  truth=$(python3 -c "
import math
def rz(a): c, s = math.cos(a), math.sin(a); return [[c, -s, 0], [s, c, 0], [0, 0, 1]]
def ry(a): c, s = math.cos(a), math.sin(a); return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
def rx(a): c, s = math.cos(a), math.sin(a); return [[1, 0, 0], [0, c, -s], [0, s, c]]
def mul(a, b): return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def tr(a): return [list(r) for r in zip(*a)]
d = math.radians
C = mul(mul(mul(rz(d(90 + $my)), ry(d($mp))), rx(d($mr))), tr(rz(d(90))))
th = math.acos(max(-1, min(1, (C[0][0] + C[1][1] + C[2][2] - 1) / 2)))
k = th / (2 * math.sin(th)) if th > 1e-12 else 0.5
v = [k * (C[2][1] - C[1][2]), k * (C[0][2] - C[2][0]), k * (C[1][0] - C[0][1])]
print(*[round(math.degrees(x), 4) for x in v])")
  for v in ${VARIANTS:-none nhc mount level stops exact pos-none pos-zupt pos-mount pos-zupt-mount}; do
    in=$w/vel.jsonl
    extra=(--mount-rpy-deg 0 0 90)
    case $v in
      none) ;;
      nhc) extra+=(--nhc) ;;
      mount) extra+=(--nhc --estimate-mount) ;;
      level) extra+=(--nhc --estimate-mount --level-start) ;;
      stops) extra+=(--nhc --estimate-mount --level-stops) ;;
      exact) extra=(--mount-rpy-deg "$mr" "$mp" "$(python3 -c "print(90 + $my)")" --nhc) ;;
      pos-none) in=$w/pos.jsonl ;;
      pos-zupt) in=$w/pos.jsonl; extra+=(--zupt) ;;
      pos-mount) in=$w/pos.jsonl; extra+=(--nhc --estimate-mount) ;;
      pos-zupt-mount) in=$w/pos.jsonl; extra+=(--zupt --nhc --estimate-mount) ;;
    esac
    # 4 outages and the stops are what the figures are about: the alignment is found by kf-fuse.
    "$bin/kf-fuse" -i "$in" --preset consumer --drop-imu "${extra[@]}" ${KF_EXTRA:-} -o "$w/kf.jsonl" 2>"$w/kf.err" || {
      echo "seed $seed $v: kf-fuse failed:" >&2; cat "$w/kf.err" >&2; exit 1; }
    mount=$(sed -n 's/.*residual misalignment.* \(-\?[0-9.]*\) \(-\?[0-9.]*\) \(-\?[0-9.]*\) deg, std \([0-9.]*\) \([0-9.]*\) \([0-9.]*\) deg.*/[\1,\2,\3,\4,\5,\6]/p' "$w/kf.err")
    recov=$(grep -c "^kf-fuse: health: at" "$w/kf.err" || true)
    zupts=$(sed -n 's/.* \([0-9]*\) zupt, .*/\1/p' "$w/kf.err")
    "$bin/nav-eval" "$w/kf.jsonl" --source kf --json --from-s 25 | sed "s/^{/{\"seed\":$seed,\"variant\":\"$v\",\"truth_mount_deg\":[${truth// /,}],\"mount_deg\":${mount:-null},\"health_warnings\":$recov,/" >>"$w/scores.jsonl"
  done
done
python3 - "$w/scores.jsonl" "$n" "$gate" <<'EOF'
import json, math, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith('{"seed"')]
n, gate, ci = int(sys.argv[2]), sys.argv[3] in ('--gate', '--gate-ci'), sys.argv[3] == '--gate-ci'
def q(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(math.ceil(p * len(xs))) - 1)]
def rv2m(v):
    th = math.sqrt(sum(x * x for x in v))
    if th < 1e-15:
        return [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    x, y, z = [e / th for e in v]
    c, s = math.cos(th), math.sin(th)
    C = 1 - c
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s], [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]
def m2rv(C):
    th = math.acos(max(-1, min(1, (C[0][0] + C[1][1] + C[2][2] - 1) / 2)))
    k = th / (2 * math.sin(th)) if th > 1e-12 else 0.5
    return [k * (C[2][1] - C[1][2]), k * (C[0][2] - C[2][0]), k * (C[1][0] - C[0][1])]
def mount_error_deg(true_deg, est_deg):
    # The error rotation C_s_b(true) C_s_b(est)^T as a rotation vector in body axes: x the roll
    # error about the body's x axis, y and z the pointing error of that axis (what the constraint
    # observes). Differences of the rotation vectors' components would mix a roll error into the
    # pitch and yaw in the second order (0.2 deg for a 4 deg roll error with a 4-5 deg mounting).
    T = rv2m([math.radians(x) for x in true_deg])
    E = rv2m([math.radians(x) for x in est_deg])
    TE = [[sum(T[i][k] * E[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    return [math.degrees(x) for x in m2rv(TE)]
def pick(v, t):
    return [r for r in rows if r['variant'] == v and r['type'] == t]
names = {'none': 'no aids', 'nhc': '--nhc', 'mount': '--nhc --estimate-mount',
         'level': '--nhc --estimate-mount --level-start', 'stops': '--nhc --estimate-mount --level-stops', 'exact': '--nhc, exact mounting given',
         'pos-none': 'no aids', 'pos-zupt': '--zupt', 'pos-mount': '--nhc --estimate-mount',
         'pos-zupt-mount': '--zupt --nhc --estimate-mount'}
fail = []
print(f'car-360s, consumer IMU 3-6 deg off its coarse mounting, 15 s outages every 60 s; nav-sim seeds 1..{n}')
print('max horizontal drift in each outage [m]: median / 90th percentile / worst over the seeds')
outs = sorted({(r['start_s'], r['end_s']) for r in rows if r['type'] == 'outage'})
print(f'  {"GNSS":<9} {"variant":<32} ' + ' '.join(f'{f"{a:.0f}-{b:.0f} s":>17}' for a, b in outs) + f'  {"horiz RMS":>9}')
names = {k: t for k, t in names.items() if any(r['variant'] == k for r in rows)}
for v in names:
    cells = []
    for a, b in outs:
        xs = [r['max_horiz_m'] for r in pick(v, 'outage') if r['start_s'] == a]
        cells.append(f'{q(xs, .5):5.2f}/{q(xs, .9):5.2f}/{max(xs):5.1f}')
        if v == 'mount' and q(xs, .5) > 5.0:
            fail.append(f'--nhc --estimate-mount: median drift {q(xs, .5):.2f} m in the {a:.0f}-{b:.0f} s outage > 5 m')
    hr = [r['horiz_rms_m'] for r in pick(v, 'eval')]
    print(f'  {"pos only" if v.startswith("pos") else "pos+vel":<9} {names[v]:<32} ' + ' '.join(f'{c:>17}' for c in cells) + f'  {q(hr, .5):9.2f}')
print('mounting estimated (residual after the coarse 90 deg); error: the rotation C_s_b(true) C_s_b(est)^T, x ~ roll, y ~ pitch, z ~ yaw:')
for v in [x for x in ('mount', 'level', 'stops', 'pos-mount', 'pos-zupt-mount') if x in names]:
    ev = pick(v, 'eval')
    err = [[abs(x) for x in mount_error_deg(r['truth_mount_deg'], r['mount_deg'][:3])] for r in ev]
    sd = [[r['mount_deg'][3 + i] for i in range(3)] for r in ev]
    print(f'  {names[v]:<32} ({"pos only" if v.startswith("pos") else "pos+vel"}) |error| median / worst: ' +
          ', '.join(f'{ax} {q([e[i] for e in err], .5):.2f} / {max(e[i] for e in err):.2f}' for i, ax in enumerate(('x', 'y', 'z'))) +
          ' deg; std median ' + ' '.join(f'{q([s[i] for s in sd], .5):.2f}' for i in range(3)))
    if v == 'mount' and not ci:
        for i, ax in ((1, 'y (pitch)'), (2, 'z (yaw)')):
            if q([e[i] for e in err], .5) > 0.5:
                fail.append(f'--nhc --estimate-mount: median mounting error {ax} {q([e[i] for e in err], .5):.2f} deg > 0.5 deg')
    # --level-stops gives the roll: the issue's 0.5 deg on every axis (--gate); CI guards what it
    # reaches (median roll error 0.39 deg on seeds 1-3, README) against a regression.
    if v == 'stops':
        for i, ax in ((0, 'x (roll)'), (1, 'y (pitch)'), (2, 'z (yaw)')):
            bar = 0.6 if ci else 0.5
            if (i == 0 or not ci) and q([e[i] for e in err], .5) > bar:
                fail.append(f'--nhc --estimate-mount --level-stops: median mounting error {ax} {q([e[i] for e in err], .5):.2f} deg > {bar} deg')
print('position-only GNSS, each aid against no aids, per seed (worse: by more than 5 % + 0.05 m):')
base = {r['seed']: r for r in pick('pos-none', 'eval')}
base_out = {}
for r in pick('pos-none', 'outage'):
    base_out[r['seed']] = max(base_out.get(r['seed'], 0), r['max_horiz_m'])
for v in [x for x in ('pos-zupt', 'pos-mount', 'pos-zupt-mount') if x in names and 'pos-none' in names]:
    worst_out = {}
    for r in pick(v, 'outage'):
        worst_out[r['seed']] = max(worst_out.get(r['seed'], 0), r['max_horiz_m'])
    worse_rms = [s for s, r in sorted((r['seed'], r) for r in pick(v, 'eval')) if r['horiz_rms_m'] > 1.05 * base[s]['horiz_rms_m'] + 0.05]
    worse_out = [s for s in sorted(worst_out) if worst_out[s] > 1.05 * base_out[s] + 0.05]
    ratio = sorted(r['horiz_rms_m'] / base[r['seed']]['horiz_rms_m'] for r in pick(v, 'eval'))
    print(f'  {names[v]:<32} horizontal RMS ratio median {q(ratio, .5):.3f}, worst {ratio[-1]:.3f}; worse RMS on seeds '
          f'{worse_rms or "none"}, worse outage drift on seeds {worse_out or "none"}')
    if ci:
        diverged = [r['seed'] for r in pick(v, 'eval') if r['horiz_rms_m'] > 2 * base[r['seed']]['horiz_rms_m']]
        if diverged or q(ratio, .5) > 1.25:
            fail.append(f'{names[v]} on position-only GNSS: RMS ratio median {q(ratio, .5):.3f}, above twice on seeds {diverged}')
    elif worse_rms or worse_out:
        fail.append(f'{names[v]} on position-only GNSS worse than no aids on seeds {sorted(set(worse_rms + worse_out))}')
hw = sum(r['health_warnings'] for r in rows if r['type'] == 'eval')
print(f'health warnings over all runs: {hw}')
for f in fail:
    print(('FAIL: ' if gate else 'not met: ') + f)
sys.exit(1 if fail and gate else 0)
EOF
