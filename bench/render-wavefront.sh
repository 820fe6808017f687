#!/usr/bin/env bash
# Path tracing with the rays of a wavefront interleaved (the default) against
# `--one-at-a-time` (each ray traced alone), same binary, same image, on a
# memory-bound scene and on the Cornell box. Prints medians as Markdown.
#
# Usage: bench/render-wavefront.sh [RUNS]   (default 5)
#
# Scenes: "room", the 708 x 708 grid of bench/compile-1m.sh as a floor and,
# turned over, as a ceiling 0.3 above it (2,005,056 triangles, 238 MiB blob),
# a point light between them, 160 x 160 at 16 spp; scenes/cornell-box.xml
# (32 triangles, below the 16K-triangle threshold of interleaving) at 16 spp.
# Each is rendered RUNS times per mode and thread count (1 and 2), the modes
# alternating; the script checks that both modes write the same image.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
work=${TMPDIR:-/tmp}/kiln-bench
mkdir -p "$work"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
cargo build --release -q -p scenec --bin scenec
cargo build --release -q -p kernel --bin kernel
[ -f "$work/grid1m.obj" ] || python3 bench/gen_grid_obj.py 708 "$work/grid1m.obj"
cat > "$work/room2m.xml" <<XML
<scene>
  <camera eye="0.5 0.15 -0.2" view="0 0 1" fov="60" width="160" height="160"/>
  <renderer type="pathtracing" samplesPerPixel="16"/>
  <intersector type="bvh"/>
  <light type="point" position="0.5 0.15 0.5" power="1 1 1"/>
  <triangleMesh id="g" filename="grid1m.obj"><material><diffuse><albedo value="0.8"/></diffuse></material></triangleMesh>
  <sceneGraphNode>
    <transformation><translation offset="0 0.3 1"/><rotationX angle="180"/></transformation>
    <triangleMesh ref="g"/>
  </sceneGraphNode>
</scene>
XML
./target/release/scenec "$work/room2m.xml" -o "$work/room2m.bin" > /dev/null
./target/release/scenec scenes/cornell-box.xml -o "$work/cornell.bin" > /dev/null
log="$work/render-wavefront.log"
: > "$log"
for i in $(seq "$runs"); do
  for scene in room2m cornell; do
    for t in 1 2; do
      for mode in interleaved one-at-a-time; do
        flag=""; [ "$mode" = one-at-a-time ] && flag=--one-at-a-time
        out="$work/wf-$scene-$mode.pfm"
        s=$(./target/release/kernel "$work/$scene.bin" -o "$out" --spp 16 --threads "$t" $flag 2>&1 \
          | sed -n 's/.* in \([0-9.]*\) s,.*/\1/p')
        echo "$scene $t $mode $s" >> "$log"
      done
      cmp -s "$work/wf-$scene-interleaved.pfm" "$work/wf-$scene-one-at-a-time.pfm" \
        || { echo "error: $scene: the two modes wrote different images" >&2; exit 1; }
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$log" <<'PY'
import statistics, sys
from collections import defaultdict
d = defaultdict(list)
for line in open(sys.argv[1]):
    scene, t, mode, s = line.split()
    d[(scene, int(t), mode)].append(float(s))
print("\n| scene | threads | interleaved s | one at a time s | speed-up |")
print("|---|---|---|---|---|")
for scene in ("room2m", "cornell"):
    for t in (1, 2):
        a = statistics.median(d[(scene, t, "interleaved")])
        b = statistics.median(d[(scene, t, "one-at-a-time")])
        print(f"| {scene} | {t} | {a:.3f} | {b:.3f} | {b / a:.2f}x |")
print(f"\nmedians of {len(next(iter(d.values())))} runs; images identical in every run")
PY
