#!/usr/bin/env bash
# Compile time of a 1M-triangle OBJ scene, split by phase, next to tobj's own
# load time of the same file; runs alternate, medians are printed. The scene
# is compiled twice: with the default `bvh` intersector (the BVH build is the
# `accel` phase) and with `linear` (no BVH).
# Usage: bench/compile-1m.sh [RUNS]   (default 7)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-7}
work=${TMPDIR:-/tmp}/kiln-bench
mkdir -p "$work"
[ -f "$work/grid1m.obj" ] || python3 bench/gen_grid_obj.py 708 "$work/grid1m.obj"
for variant in bvh linear; do
  cat > "$work/grid1m-$variant.xml" <<XML
<scene>
  <camera eye="0.5 2 -1" view="0 -1 1" fov="50" width="64" height="64"/>
  <intersector type="$variant"/>
  <light type="directional" direction="0 -1 0" power="1"/>
  <triangleMesh filename="grid1m.obj"><material><diffuse/></material></triangleMesh>
</scene>
XML
done
cp "$work/grid1m-bvh.xml" "$work/grid1m.xml"
cargo build --release -q -p scenec --bin scenec --example tobj_load
log="$work/compile-1m.log"
: > "$log"
for i in $(seq "$runs"); do
  ./target/release/examples/tobj_load "$work/grid1m.obj" | sed 's/.* in \([0-9.]*\) ms/tobj tobj \1/' >> "$log"
  for variant in bvh linear; do
    s=$(date +%s.%N)
    ./target/release/scenec "$work/grid1m-$variant.xml" -o "$work/grid1m-$variant.bin" --timings --force 2>&1 \
      | awk -v v="$variant" '/^  [a-z]+ +[0-9.]+ ms/ {print v, $1, $2}' >> "$log"
    e=$(date +%s.%N)
    echo "$variant wall $(echo "($e - $s) * 1000" | bc)" >> "$log"
  done
done
python3 - "$log" <<'PY'
import sys, statistics, collections
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    v, k, x = line.split()
    d[(v, k)].append(float(x))
med = {k: statistics.median(x) for k, x in d.items()}
tobj = med[("tobj", "tobj")]
print(f"tobj::load_obj alone: median {tobj:.1f} ms (min {min(d[('tobj', 'tobj')]):.1f}, n={len(d[('tobj', 'tobj')])})")
for v in ["bvh", "linear"]:
    print(f"\nscenec, intersector {v}:")
    for k in ["parse", "resolve", "assets", "bake", "emit", "accel", "analyse", "write", "save", "total", "wall"]:
        if (v, k) in med:
            print(f"  {k:8} median {med[(v, k)]:9.1f} ms   (min {min(d[(v, k)]):.1f}, max {max(d[(v, k)]):.1f})")
    t = med[(v, "total")]
    s = med.get((v, "save"), 0.0)
    a = med.get((v, "accel"), 0.0)
    print(f"  overhead over tobj, blob in memory: {100 * ((t - s) / tobj - 1):.0f}%;"
          f" with saving: {100 * (t / tobj - 1):.0f}%;"
          f" without the BVH build and saving: {100 * ((t - s - a) / tobj - 1):.0f}%")
PY
