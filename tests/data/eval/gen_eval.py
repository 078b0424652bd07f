#!/usr/bin/env python3
"""Writes truth.jsonl and est.jsonl for the nav-eval tests: errors with known statistics.

Truth: 10 Hz nav records (source truth), 100 s flying east at 10 m/s along the parallel 45 deg N
at h 100 m, level, yaw 90 deg. Estimate: nav records (source kf) at 10 Hz offset by 0.05 s (so
truth is interpolated; it is linear in time, so interpolation is exact) with
  dN = 3 sin(2 pi t / 20) m, dE = 4 m, dD = 1 m     -> horizontal RMS sqrt(16 + 4.5) = 4.5277 m
                                                       vertical RMS 1 m, 3D RMS sqrt(21.5) = 4.6368 m
  dvn = 0.3 m/s                                       -> velocity RMS 0.3 m/s
  droll = +-0.5 deg alternating, dpitch = 0, dyaw = 2 deg  -> roll RMS 0.5, yaw RMS 2 deg
  std: pos n/e/d = 3/5/2 m  -> all within 1 sigma; NEES mean = 0.5 + 0.64 + 0.25 = 1.39
       att roll/pitch/yaw = 0.25/1/1 deg -> roll outside 1 sigma (2x) but within 3 sigma,
       yaw outside 1 sigma, 3 sigma 6 deg: share within 1 sigma = 1/3, within 3 sigma = 1;
       att NEES mean = 4 + 0 + 4 = 8
gps records (1 Hz) are in est.jsonl except between 40 and 60 s: one detected outage 40..60 s.
combined.jsonl holds both streams merged by time (truth first at equal times).
Run in an empty directory: python3 gen_eval.py

python3 gen_eval.py outages writes outages.jsonl instead: one stream of the same truth, gps at
1 Hz with gaps 20..30 s and 50..60 s (two detected outages), and an estimate whose east error is
0.2 m, rising linearly inside the gaps to 1 m (first) and 6 m (second) at their last epoch. With
--settle-s 2: max horiz 1 / 6 m, settled 0.2 / 0.2 m (the second gap is not the first's settling).
python3 gen_eval.py outages tail also stops the gps at 80 s and makes the east error 3 m from
there: a gap the stream ends in, so the second outage's settled error stays 0.2 m.
"""
import json
import math
import sys

a = 6378137.0
f = 1 / 298.257223563
e2 = f * (2 - f)
lat = math.radians(45.0)
h = 100.0
s2 = math.sin(lat) ** 2
RN = a * (1 - e2) / (1 - e2 * s2) ** 1.5
RE = a / math.sqrt(1 - e2 * s2)
lon0 = math.radians(10.0)
v = 10.0


def truth_at(t):
    return lon0 + v * t / ((RE + h) * math.cos(lat))


def dumps(r):
    return json.dumps(r, separators=(",", ":"))


def outages(tail):
    def east_err(t):
        for t0, t1, peak in ((20.0, 30.0, 1.0), (50.0, 60.0, 6.0)):
            if t0 < t < t1:
                return 0.2 + (peak - 0.2) * (t - t0) / (t1 - 0.05 - t0)
        return 3.0 if tail and t > 80.0 else 0.2

    with open("outages.jsonl", "w") as fo:
        fo.write(dumps({"type": "header", "schema": "ohby/nav/1", "producer": "gen_eval 1", "time": "sim"}) + "\n")
        for k in range(0, 1000):
            t = round(k * 0.1, 3)
            nav = {"type": "nav", "t_s": t, "lat_deg": 45.0, "h_m": h, "vn_mps": 0, "ve_mps": v, "vd_mps": 0,
                   "roll_deg": 0, "pitch_deg": 0, "yaw_deg": 90}
            fo.write(dumps(dict(nav, lon_deg=math.degrees(truth_at(t)), source="truth")) + "\n")
            if k % 10 == 0 and not (20 < k / 10 < 30 or 50 < k / 10 < 60 or (tail and k / 10 > 80)):
                fo.write(dumps({"type": "gps", "t_s": t, "lat_deg": 45.0, "lon_deg": math.degrees(truth_at(t)),
                                "h_m": h, "fix": "3d"}) + "\n")
            te = round(t + 0.05, 3)
            lon = truth_at(te) + east_err(te) / ((RE + h) * math.cos(lat))
            fo.write(dumps(dict(nav, t_s=te, lon_deg=math.degrees(lon), source="kf")) + "\n")


if sys.argv[1:2] == ["outages"]:
    outages(sys.argv[2:] == ["tail"])
    sys.exit(0)

with open("truth.jsonl", "w") as ft:
    ft.write(dumps({"type": "header", "schema": "ohby/nav/1", "producer": "gen_eval 1", "time": "sim"}) + "\n")
    for k in range(0, 1001):
        t = k * 0.1
        ft.write(dumps({"type": "nav", "t_s": round(t, 3), "lat_deg": 45.0, "lon_deg": math.degrees(truth_at(t)),
                        "h_m": h, "vn_mps": 0, "ve_mps": v, "vd_mps": 0, "roll_deg": 0, "pitch_deg": 0,
                        "yaw_deg": 90, "source": "truth"}) + "\n")

with open("est.jsonl", "w") as fe:
    fe.write(dumps({"type": "header", "schema": "ohby/nav/1", "producer": "gen_eval 1", "time": "sim"}) + "\n")
    for k in range(0, 1000):
        t = round(k * 0.1 + 0.05, 3)
        dn = 3 * math.sin(2 * math.pi * t / 20)
        de, dd = 4.0, 1.0
        if k % 10 == 0 and not (40 < k / 10 < 60):
            tg = k / 10
            fe.write(dumps({"type": "gps", "t_s": tg, "lat_deg": 45.0, "lon_deg": math.degrees(truth_at(tg)),
                            "h_m": h, "fix": "3d"}) + "\n")
        fe.write(dumps({"type": "nav", "t_s": t,
                        "lat_deg": math.degrees(lat + dn / (RN + h)),
                        "lon_deg": math.degrees(truth_at(t) + de / ((RE + h) * math.cos(lat))),
                        "h_m": h - dd, "vn_mps": 0.3, "ve_mps": v, "vd_mps": 0,
                        "roll_deg": 0.5 if k % 2 == 0 else -0.5, "pitch_deg": 0, "yaw_deg": 92,
                        "pos_n_std_m": 3, "pos_e_std_m": 5, "pos_d_std_m": 2,
                        "roll_std_deg": 0.25, "pitch_std_deg": 1, "yaw_std_deg": 1, "source": "kf"}) + "\n")

records = []
for name in ("truth.jsonl", "est.jsonl"):
    with open(name) as fh:
        for i, line in enumerate(fh):
            r = json.loads(line)
            if r["type"] != "header":
                records.append((r["t_s"], name != "truth.jsonl", i, line))
records.sort()
with open("combined.jsonl", "w") as fc:
    fc.write(dumps({"type": "header", "schema": "ohby/nav/1", "producer": "gen_eval 1", "time": "sim"}) + "\n")
    for rec in records:
        fc.write(rec[3])
