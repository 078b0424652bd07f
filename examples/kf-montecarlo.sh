#!/usr/bin/env bash
# Issue 5's accuracy bars over many noise draws: nav-sim flies the 450 s UAV flight with the
# issue's IMU and GPS errors (Makefile.examples KF_SIM) for seeds 1..N, kf-fuse fuses it (forward
# filter, forward with --zupt, RTS smoother), nav-eval scores each run. Prints, per variant, each
# bar's figure over the seeds (median, 90th percentile, worst) and the share of seeds meeting it,
# next to what the filter's own stds predict. One seed is one draw of the sensor noise: a bar met
# on seed 1 alone says little. usage: kf-montecarlo.sh BUILD OUT [N, default 20]
#
# Columns: median, 90th percentile and worst seed (for the within-3-sigma shares: the 10th
# percentile and the lowest), the bar, the seeds meeting it, the figure over all seeds, and what the
# filter's own stds predict for it.
#
# Gate (exit 1): the forward filters must be consistent over the seeds, mean position and attitude
# NEES within 2.4..3.6 (3 is ideal), and the smoother's bars (0.4 m RMS, 1.0 m in outages) must hold
# on 95 % of the seeds. The forward filter's bars are reported, not gated: the README says why they are
# not met (the drift bar is below what these sensors allow any estimator).
set -euo pipefail
build=$1
out=$2
n=${3:-20}
bin=$build/tools
src=$(cd "$(dirname "$0")/.." && pwd)
w=$out/kf-montecarlo
mkdir -p "$w"
rm -f "$w"/*.jsonl
sim_opts=(--gyro-bias-dph 20 -15 10 --gyro-bias-instability-dph 3.5 --gyro-corr-time-s 1000
  --gyro-arw-dpsh 0.25 --accel-bias-mg 2 -1.5 1 --accel-vrw-mpsh 0.03 --gps-rate-hz 1 --gps-h-std-m 1
  --gps-v-std-m 2 --gps-outage 200:230 --gps-outage 330:360)
kf_opts=(--roll-deg 0.1 --pitch-deg -0.1 --yaw-deg 31 --drop-imu -q)
for seed in $(seq 1 "$n"); do
  "$bin/nav-sim" -i "$src/tests/data/kf/uav-450s.jsonl" --seed "$seed" "${sim_opts[@]}" -o "$w/sim.jsonl"
  for v in forward zupt smoother; do
    case $v in
      forward) extra=(); source=kf ;;
      zupt) extra=(--zupt); source=kf ;;
      smoother) extra=(--smooth); source=smoother ;;
    esac
    "$bin/kf-fuse" -i "$w/sim.jsonl" "${kf_opts[@]}" "${extra[@]}" -o "$w/kf.jsonl"
    # Scores: the whole run, and from 100 s on (the yaw bar); the filter's stds for its predictions.
    {
      "$bin/nav-eval" "$w/kf.jsonl" --source "$source" --json | sed "s/^{/{\"seed\":$seed,\"variant\":\"$v\",\"part\":\"all\",/"
      "$bin/nav-eval" "$w/kf.jsonl" --source "$source" --json --from-s 100 | sed "s/^{/{\"seed\":$seed,\"variant\":\"$v\",\"part\":\"from100\",/"
      grep "\"source\":\"$source\"" "$w/kf.jsonl" | grep '"type":"nav"' | python3 -c "
import json, sys
p2 = n = y2 = ny = 0
peak = [0.0, 0.0]
for line in sys.stdin:
    r = json.loads(line)
    h2 = r['pos_n_std_m'] ** 2 + r['pos_e_std_m'] ** 2
    p2 += h2
    n += 1
    if r['t_s'] >= 100:
        y2 += r['yaw_std_deg'] ** 2
        ny += 1
    for o, (a, b) in enumerate(((199.0, 230.0), (329.0, 360.0))):
        if a <= r['t_s'] < b:
            peak[o] = max(peak[o], (h2 / 2) ** 0.5)
print(json.dumps({'seed': $seed, 'variant': '$v', 'type': 'predicted', 'horiz_rms_m': (p2 / n) ** 0.5,
                  'yaw_rms_deg': (y2 / ny) ** 0.5, 'outage_peak_std_m': peak}))
"
    } >>"$w/scores.jsonl"
  done
done
python3 - "$w/scores.jsonl" "$n" <<'EOF'
import json, math, sys

rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith('{"seed"')]
n = int(sys.argv[2])

def pick(variant, kind, part=None):
    return [r for r in rows if r['variant'] == variant and r['type'] == kind and (part is None or r.get('part') == part)]

def outages(variant):
    per_seed = {}
    for r in pick(variant, 'outage', 'all'):
        per_seed.setdefault(r['seed'], []).append(r['max_horiz_m'])
    return [per_seed[s] for s in sorted(per_seed)]

def q(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(math.ceil(p * len(xs))) - 1)]

def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))

def line(name, xs, bar, predicted=''):
    met = sum(x <= bar for x in xs)
    print(f'  {name:<36} {q(xs, 0.5):8.3f} {q(xs, 0.9):8.3f} {max(xs):8.3f} {bar:7.2f} {met:4d}/{len(xs):<3d} {predicted}')

fail = []
print(f'issue-5 flight, nav-sim seeds 1..{n}: figure over the seeds (median, 90th percentile, worst), bar, seeds meeting it')
for v in ('forward', 'zupt', 'smoother'):
    ev = pick(v, 'eval', 'all')
    ev100 = pick(v, 'eval', 'from100')
    pred = pick(v, 'predicted')
    print({'forward': 'forward filter (15 states, closed loop)', 'zupt': 'forward filter with --zupt',
           'smoother': 'RTS smoother'}[v])
    print(f'  {"":<36} {"median":>8} {"p90 *":>8} {"worst":>8} {"bar":>7} {"met":>8}  '
          f'RMS over the seeds; what the filter\'s own stds predict')
    hr = [e['horiz_rms_m'] for e in ev]
    line('horizontal RMS [m]', hr, 0.4 if v == 'smoother' else 0.7,
         f'{rms(hr):.3f} m; {rms([p["horiz_rms_m"] for p in pred]):.3f} m')
    drift = [max(o) for o in outages(v)]
    if len(drift) != len(ev):
        fail.append(f'{v}: {len(ev) - len(drift)} seed(s) without outage records')
    # The chance that both 2-D errors stay inside the bar where the filter's std peaks in each
    # outage (Rayleigh per outage, the two taken as independent): the share of seeds to expect.
    bar = 1.0 if v == 'smoother' else 2.0
    sig = [s for p in pred for s in p['outage_peak_std_m']]
    p_both = sum(math.prod(1 - math.exp(-bar ** 2 / (2 * s * s)) for s in p['outage_peak_std_m']) for p in pred) / len(pred)
    line('max horizontal error in outages [m]', drift, bar,
         f'largest std per axis {min(sig):.2f}-{max(sig):.2f} m: {100 * p_both:.0f} % of seeds')
    if v != 'smoother':
        yr = [e['yaw_rms_deg'] for e in ev100]
        line('yaw RMS after 100 s [deg]', yr, 0.15, f'{rms(yr):.3f} deg; {rms([p["yaw_rms_deg"] for p in pred]):.3f} deg')
    for key, label in (('pos', 'position'), ('att', 'attitude')):
        within = [e[f'{key}_within_3sigma'] for e in ev]
        nees = sum(e[f'{key}_nees_mean'] for e in ev) / len(ev)
        met = sum(x >= 0.99 for x in within)
        print(f'  {label + " within 3 sigma [%]":<36} {100 * q(within, 0.5):8.1f} {100 * q(within, 0.1):8.1f} '
              f'{100 * min(within):8.1f} {99.0:7.1f} {met:4d}/{len(within):<3d} mean NEES {nees:.2f} (3 ideal)')
        if v != 'smoother' and not 2.4 <= nees <= 3.6:
            fail.append(f'{v}: mean {label} NEES {nees:.2f} outside 2.4..3.6')
    if v == 'smoother':
        # On 95 % of the seeds: a bar on every seed would grow stricter with the number of seeds.
        for name, xs, bar in (('horizontal RMS', [e['horiz_rms_m'] for e in ev], 0.4), ('outage drift', drift, 1.0)):
            if sum(x <= bar for x in xs) < 0.95 * len(xs):
                fail.append(f'smoother: {name} within {bar} m on fewer than 95 % of the seeds')
print('* for the within-3-sigma shares: the 10th percentile')
for f in fail:
    print('FAIL:', f)
sys.exit(1 if fail else 0)
EOF
