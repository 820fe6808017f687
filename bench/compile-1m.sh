#!/usr/bin/env bash
# Compile time of a 1M-triangle OBJ scene, split by phase, next to tobj's own
# load time of the same file. Usage: bench/compile-1m.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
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
for i in $(seq "$runs"); do
  ./target/release/examples/tobj_load "$work/grid1m.obj"
done
for i in $(seq "$runs"); do
  ./target/release/scenec "$work/grid1m.xml" -o "$work/grid1m.bin" --timings 2>&1 | grep -E 'timings|  [a-z]' | tr '\n' ' '
  echo
done
