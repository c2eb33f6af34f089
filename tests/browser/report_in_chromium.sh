#!/usr/bin/env bash
# Renders a `form report` page in headless Chromium and checks that the plots are there:
#   report_in_chromium.sh FORM_BINARY
# Simulates a short sequence, runs FORM on it twice (all of it with the map, and its first
# half), writes the report, then loads it with the network off. Checks the rendered DOM
# (plot ids, <svg> count, the inline script's marker attributes) and that a screenshot is
# not blank. Exits 77 (CTest: skipped) when chromium is not installed.
# REPORT_KEEP=DIR keeps the report, DOM and screenshot in DIR.
set -euo pipefail
FORM=${1:?usage: report_in_chromium.sh FORM_BINARY}
CHROME=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROME" ]; then
  echo "report_in_chromium: chromium is not installed (apt-get install chromium): skipped"
  exit 77
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "report_in_chromium: FAIL: $*" >&2; exit 1; }

"$FORM" simulate --duration 6 --out "$WORK/sim" >/dev/null
"$FORM" run "$WORK/sim" -o "$WORK/runs/full" --map -q >/dev/null
"$FORM" run "$WORK/sim" -o "$WORK/runs/half" -n 30 -q >/dev/null
# One run finds its ground truth in the folder, the other gets none: --ground-truth covers both.
cp "$WORK/sim/ground_truth.tum" "$WORK/runs/full/"
"$FORM" report "$WORK/runs/full" "$WORK/runs/half" --ground-truth "$WORK/sim/ground_truth.tum" \
  -o "$WORK/report.html" --title "browser test" >/dev/null

# Self-contained: no URL other than the SVG namespace, no external script/style/img.
if grep -o 'https\?://[^"]*' "$WORK/report.html" | grep -v '^http://www.w3.org/2000/svg$' | grep -q .; then
  fail "report.html refers to an external URL"
fi

run_chrome() {
  timeout 90 "$CHROME" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --disable-extensions \
    --user-data-dir="$(mktemp -d -p "$WORK")" --window-size=1400,2600 --virtual-time-budget=3000 "$@" \
    2>"$WORK/chrome.log"
}
run_chrome --dump-dom "file://$WORK/report.html" >"$WORK/dom.html" || fail "chromium --dump-dom failed: $(tail -3 "$WORK/chrome.log")"
run_chrome --screenshot="$WORK/shot.png" "file://$WORK/report.html" >/dev/null || fail "chromium --screenshot failed"

if [ -n "${REPORT_KEEP:-}" ]; then
  mkdir -p "$REPORT_KEEP"
  cp "$WORK/report.html" "$WORK/dom.html" "$WORK/shot.png" "$REPORT_KEEP/"
fi

# 2 runs x (top view, side view, timing, features), RTE over window, 2 success curves, and
# one map (only the full run wrote map.ply): 12 plots.
for id in traj-top-0 traj-side-0 traj-top-1 traj-side-1 rte-window success-rte1 success-rte30 \
          timing-0 timing-1 features-0 features-1 map-0; do
  grep -q "<svg id=\"$id\"" "$WORK/dom.html" || fail "plot $id missing from the rendered page"
done
grep -q '<svg id="map-1"' "$WORK/dom.html" && fail "map-1 shown although the run has no map.ply"
svgs=$(grep -o '<svg ' "$WORK/dom.html" | wc -l)
[ "$svgs" -eq 12 ] || fail "expected 12 plots, found $svgs"
grep -q "data-script-ran=\"$svgs\"" "$WORK/dom.html" || fail "the page script did not run (no data-script-ran=\"$svgs\")"
wired=$(grep -o 'data-interactive="1"' "$WORK/dom.html" | wc -l)
[ "$wired" -eq "$svgs" ] || fail "the script wired $wired of $svgs plots"

python3 - "$WORK/shot.png" <<'PY' || fail "screenshot check failed"
# Decodes the PNG (8-bit RGB/RGBA, as Chromium writes) and checks it is not blank.
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, w = 8, b"", 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        assert depth == 8 and ctype in (2, 6), f"unexpected PNG type {depth}/{ctype}"
        bpp = 3 if ctype == 2 else 4
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw, stride = zlib.decompress(idat), w * bpp
prev, colors, dark = bytearray(stride), set(), 0
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):  # PNG filters: None, Sub, Up, Average, Paeth
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    for x in range(0, stride, bpp * 4):  # every 4th pixel is plenty
        px = bytes(line[x:x + 3])
        colors.add(px)
        dark += sum(px) < 600
    prev = line
total = h * ((w + 3) // 4)
print(f"screenshot {w}x{h}: {len(colors)} colours, {100.0 * dark / total:.1f}% non-white")
assert len(colors) >= 50, "too few colours: blank page?"
assert dark / total > 0.02, "almost all white: plots not drawn?"
PY

echo "report_in_chromium: ok ($svgs plots rendered, script ran)"
