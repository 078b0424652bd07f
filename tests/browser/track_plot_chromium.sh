#!/usr/bin/env bash
# Renders track-plot pictures with headless Chromium and checks them: the SVG parses as XML and
# holds the expected layer groups, the legend names exactly the layers drawn, and the screenshot
# is not blank (many colours; red, green, blue and black pixels where those layers are drawn).
# Fails (does not skip) when Chromium is missing: CI installs the Debian package chromium.
# usage: track_plot_chromium.sh TOOLS_DIR SOURCE_DIR
set -euo pipefail
tools=$1
src=$2
chromium=${CHROMIUM:-}
if [ -z "$chromium" ]; then
  for c in chromium chromium-browser google-chrome; do
    if command -v "$c" >/dev/null 2>&1; then chromium=$(command -v "$c"); break; fi
  done
fi
if [ -z "$chromium" ]; then
  echo "FAIL: chromium is not installed (Debian package chromium): the browser test cannot run" >&2
  exit 1
fi
work=$(mktemp -d /tmp/ohby-browser-XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$work"

# Inputs: a planned mission over the campus buildings and zones (2D and 3D), and a short
# simulated flight through ins-run, kf-fuse and nav-eval.
"$tools/elos-plan" --obstacles "$src/examples/obstacles/campus.geojson" "$src/examples/missions/campus.jsonl" -o plan.jsonl
"$tools/elos-plan" --dim 3 --ceiling-m 80 --obstacles "$src/examples/obstacles/campus.geojson" \
  "$src/examples/missions/campus.jsonl" -o plan3d.jsonl
"$tools/ins-run" -i "$src/tests/data/kf/short-sim.jsonl" --init-nav-source truth --drop-imu --rate-hz 10 -o ins.jsonl
"$tools/kf-fuse" -i "$src/tests/data/kf/short-sim.jsonl" --roll-deg 0 --pitch-deg 0 --yaw-deg 30 --drop-imu -o kf.jsonl
"$tools/nav-eval" kf.jsonl --source kf --errors errors.jsonl >/dev/null

"$tools/track-plot" plan.jsonl --obstacles "$src/examples/obstacles/campus.geojson" --panels top -o plan.svg
"$tools/track-plot" plan3d.jsonl --obstacles "$src/examples/obstacles/campus.geojson" -o plan3d.svg
"$tools/track-plot" ins.jsonl kf.jsonl errors.jsonl --title "INS <vs> GPS & filter" -o kf.svg
"$tools/track-plot" "$src/examples/data/sample-flight.jsonl" -o sample.svg

for name in plan plan3d kf sample; do
  size=$(python3 -c "import re,sys; m=re.search(r'width=\"([0-9.]+)\" height=\"([0-9.]+)\"', open('$name.svg').read()); print(f'{round(float(m[1]))},{round(float(m[2]))}')")
  profile=$(mktemp -d "$work/profile-XXXXXX")
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
    --user-data-dir="$profile" --screenshot="$work/$name.png" --window-size="$size" "file://$work/$name.svg" \
    >"$name.chromium.log" 2>&1 || { echo "FAIL: chromium failed on $name.svg:" >&2; tail -5 "$name.chromium.log" >&2; exit 1; }
  [ -s "$name.png" ] || { echo "FAIL: chromium wrote no screenshot of $name.svg" >&2; exit 1; }
done

python3 - "$work" <<'PY'
import struct, sys, zlib
import xml.etree.ElementTree as ET

work = sys.argv[1]
NS = "{http://www.w3.org/2000/svg}"

def png_pixels(path):
    """Decodes an 8-bit RGB or RGBA PNG (stdlib only): (width, height, rows of bytes, channels)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, f"{path}: unsupported PNG {depth} {ctype}"
            ch = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = w * ch
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        for x in range(stride):
            a = line[x - ch] if x >= ch else 0
            b = prev[x]
            c = prev[x - ch] if x >= ch else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return w, h, rows, ch

def colours(path):
    w, h, rows, ch = png_pixels(path)
    distinct, counts = set(), {"red": 0, "green": 0, "blue": 0, "black": 0, "white": 0}
    for row in rows:
        for x in range(0, w * ch, ch):
            r, g, b = row[x], row[x + 1], row[x + 2]
            distinct.add((r, g, b))
            if r > 180 and g < 90 and b < 90: counts["red"] += 1
            elif g > 120 and r < 110 and b < 110: counts["green"] += 1
            elif b > 150 and r < 90 and g < 160: counts["blue"] += 1
            elif r < 60 and g < 60 and b < 60: counts["black"] += 1
            elif r > 245 and g > 245 and b > 245: counts["white"] += 1
    return w, h, len(distinct), counts

def layer_ids(path):
    root = ET.parse(path).getroot()  # raises on malformed XML
    assert root.tag == NS + "svg", f"{path}: root is {root.tag}"
    ids = {e.get("id") for e in root.iter() if e.get("id")}
    all_ids = [e.get("id") for e in root.iter() if e.get("id")]
    assert len(ids) == len(all_ids), f"{path}: duplicate ids"
    legend = next((e for e in root.iter() if e.get("id") == "legend"), None)
    entries = {e.get("data-layer") for e in legend.iter() if e.get("class") == "legend-entry"} if legend is not None else set()
    panel = next((e for e in root.iter() if e.get("id") in ("panel-top", "panel-side")), None)
    drawn = {e.get("id") for e in panel.iter() if (e.get("id") or "").startswith("layer-")} if panel is not None else set()
    return ids, entries, drawn, root

cases = {
    "plan": ({"panel-top", "legend", "scale-bar", "grid", "layer-plan", "layer-waypoints", "layer-obstacles",
              "layer-nofly", "layer-envelope"}, ["red", "black", "blue"]),
    "plan3d": ({"panel-top", "panel-side", "layer-plan", "side-plan", "side-obstacles", "side-waypoints"},
               ["red", "black", "blue"]),
    "kf": ({"panel-top", "panel-errors", "panel-biases", "layer-gps", "layer-nav-ins", "layer-nav-kf",
            "layer-nav-truth", "layer-errors-n", "layer-errors-e", "layer-errors-d", "title"},
           ["red", "green", "blue", "black"]),
    "sample": ({"panel-top", "layer-gps", "layer-nav-kf"}, ["green", "blue"]),
}
failed = False
for name, (want_ids, want_colours) in cases.items():
    ids, entries, drawn, root = layer_ids(f"{work}/{name}.svg")
    missing = want_ids - ids
    w, h, ndistinct, counts = colours(f"{work}/{name}.png")
    print(f"{name}: {w}x{h} px, {ndistinct} colours, {counts}; layers {sorted(drawn)}")
    if missing:
        print(f"FAIL {name}.svg: missing ids {sorted(missing)}"); failed = True
    if entries != drawn:
        print(f"FAIL {name}.svg: legend {sorted(entries)} is not the layers drawn {sorted(drawn)}"); failed = True
    if ndistinct < 20 or counts["white"] > 0.995 * w * h:
        print(f"FAIL {name}.png: blank or nearly ({ndistinct} colours)"); failed = True
    for c in want_colours:
        if counts[c] < 30:
            print(f"FAIL {name}.png: {counts[c]} {c} pixels (layers drawn in {c} expected)"); failed = True
    width = float(root.get("width")); height = float(root.get("height"))
    if (w, h) != (round(width), round(height)):
        print(f"FAIL {name}.png: screenshot {w}x{h} is not the SVG's {width}x{height}"); failed = True
title = next(e for e in ET.parse(f"{work}/kf.svg").getroot().iter() if e.get("id") == "title")
if title.text != "INS <vs> GPS & filter":
    print(f"FAIL kf.svg: title {title.text!r} (escaping)"); failed = True
sys.exit(1 if failed else 0)
PY
