#!/usr/bin/env bash
# Compile time of a 1M-triangle OBJ scene, split by phase, next to tobj's own
# load time of the same file; runs alternate, medians are printed.
# Usage: bench/compile-1m.sh [RUNS]   (default 7)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-7}
work=${TMPDIR:-/tmp}/kiln-bench
mkdir -p "$work"
[ -f "$work/grid1m.obj" ] || python3 bench/gen_grid_obj.py 708 "$work/grid1m.obj"
cat > "$work/grid1m.xml" <<XML
<scene>
  <camera eye="0.5 2 -1" view="0 -1 1" fov="50" width="64" height="64"/>
  <light type="directional" direction="0 -1 0" power="1"/>
  <triangleMesh filename="grid1m.obj"><material><diffuse/></material></triangleMesh>
</scene>
XML
cargo build --release -q -p scenec --bin scenec --example tobj_load
log="$work/compile-1m.log"
: > "$log"
for i in $(seq "$runs"); do
  ./target/release/examples/tobj_load "$work/grid1m.obj" | sed 's/.* in \([0-9.]*\) ms/tobj \1/' >> "$log"
  s=$(date +%s.%N)
  ./target/release/scenec "$work/grid1m.xml" -o "$work/grid1m.bin" --timings 2>&1 \
    | awk '/^  [a-z]+ +[0-9.]+ ms/ {print $1, $2}' >> "$log"
  e=$(date +%s.%N)
  echo "wall $(echo "($e - $s) * 1000" | bc)" >> "$log"
done
python3 - "$log" <<'PY'
import sys, statistics, collections
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    k, v = line.split()
    d[k].append(float(v))
med = {k: statistics.median(v) for k, v in d.items()}
for k in ["tobj", "read", "parse", "resolve", "assets", "bake", "emit", "analyse", "write", "save", "total", "wall"]:
    if k in med:
        print(f"{k:8} median {med[k]:9.1f} ms   (min {min(d[k]):.1f}, max {max(d[k]):.1f}, n={len(d[k])})")
print(f"overhead of scenec up to the blob in memory over tobj: {100 * ((med['total'] - med.get('save', 0)) / med['tobj'] - 1):.0f}%")
print(f"overhead of scenec including saving the blob over tobj: {100 * (med['total'] / med['tobj'] - 1):.0f}%")
print(f"overhead of the scenec process (wall, with writing the blob) over tobj: {100 * (med['wall'] / med['tobj'] - 1):.0f}%")
PY
