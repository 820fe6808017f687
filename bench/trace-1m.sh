#!/usr/bin/env bash
# Ray tracing throughput of `kernel trace` on a 1M-triangle grid, next to
# Embree 4 (the `embreex` wheel from PyPI) on the same mesh and the same rays,
# in the same run. Prints medians as a Markdown table, with the ratios and
# how often Embree's hits agree with ours.
#
# Usage: bench/trace-1m.sh [RUNS] [RAYS]   (defaults 5 and 1000000)
#
# Steps: release build of scenec and kernel; the 708 x 708 quad grid OBJ of
# bench/compile-1m.sh (1,002,528 triangles); scenec --timings RUNS times
# (BVH build: the `accel` phase); `kernel info` must report BVH nodes (the
# script refuses to time the linear intersector); RAYS incoherent rays from
# bench/gen_rays.py (seed 1, the blob's bounds); `kernel trace` closest and
# any hit, 1 and 2 threads (each thread interleaves 8 rays), and 1 thread
# with --one-at-a-time, RUNS times each, the runs alternating; then, in a Python
# virtual environment under the work folder with `embreex` and `numpy`, the
# same OBJ triangulated as tobj does (fan: v0 v1 v2, v0 v2 v3), Embree's
# build timed (rtcCommitScene) and the same rays traced RUNS times on one
# thread (embreex traces one ray at a time on the calling thread).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
nrays=${2:-1000000}
work=${TMPDIR:-/tmp}/kiln-bench
mkdir -p "$work"
log="$work/trace-1m.log"
: > "$log"

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"

# The scene. Its own names, so that bench/compile-1m.sh can run beside it.
[ -f "$work/grid1m.obj" ] || python3 bench/gen_grid_obj.py 708 "$work/grid1m.obj"
cat > "$work/trace1m.xml" <<XML
<scene>
  <camera eye="0.5 2 -1" view="0 -1 1" fov="50" width="64" height="64"/>
  <light type="directional" direction="0 -1 0" power="1"/>
  <triangleMesh filename="grid1m.obj"><material><diffuse/></material></triangleMesh>
</scene>
XML

cargo build --release -q -p scenec --bin scenec
cargo build --release -q -p kernel --bin kernel
scenec=./target/release/scenec
kernel=./target/release/kernel
blob="$work/trace1m.bin"

for i in $(seq "$runs"); do
  "$scenec" "$work/trace1m.xml" -o "$blob" --force --timings 2>&1 \
    | awk '/^  [a-z]+ +[0-9.]+ ms/ {printf "{\"who\":\"scenec\",\"phase\":\"%s\",\"ms\":%s}\n", $1, $2}' >> "$log"
done

info=$("$kernel" info "$blob")
echo "$info" | grep -E '^  (triangles|intersector|bvh)' || true
if ! echo "$info" | grep -q '^  intersector  bvh' || echo "$info" | grep -qi "no BVH nodes"; then
  echo "error: $blob has no BVH nodes (kernel info: linear intersector); not timing it as a BVH" >&2
  exit 1
fi
read -r x0 y0 z0 x1 y1 z1 < <(echo "$info" | python3 -c '
import re, sys
for line in sys.stdin:
    if line.startswith("  bounds"):
        print(" ".join(re.findall(r"-?[0-9][0-9.e+-]*", line)))')
echo "bounds: ($x0 $y0 $z0) - ($x1 $y1 $z1)"

rays="$work/rays-$nrays-s1.bin"
python3 bench/gen_rays.py "$nrays" "$rays" --seed 1 --box "$x0" "$y0" "$z0" "$x1" "$y1" "$z1"

# Our hits, for the agreement check (not timed).
"$kernel" trace "$blob" --rays "$rays" -q --out "$work/hits-closest.bin" > /dev/null
"$kernel" trace "$blob" --rays "$rays" -q --any-hit --out "$work/hits-any.bin" > /dev/null

for i in $(seq "$runs"); do
  for q in closest any; do
    for t in 1 2; do
      flag=""; [ "$q" = any ] && flag="--any-hit"
      json=$("$kernel" trace "$blob" --rays "$rays" --threads "$t" $flag 2> "$work/trace-stderr.txt")
      first=$(sed -n 's/.*map \([0-9.]*\) ms + validate \([0-9.]*\) ms + first ray \([0-9.]*\) ms = \([0-9.]*\) ms.*/"map":\1,"validate":\2,"first":\3,"total":\4/p' "$work/trace-stderr.txt")
      accel=$(sed -n 's/^kernel trace: \([a-z0-9]*\) .*/\1/p' "$work/trace-stderr.txt")
      echo "{\"who\":\"kiln\",\"accel\":\"$accel\",\"query\":\"$q\",\"threads\":$t,\"r\":$json,\"first_ray\":{${first}}}" >> "$log"
    done
    # One ray at a time (no interleaving), as Embree is driven here.
    json=$("$kernel" trace "$blob" --rays "$rays" --threads 1 --one-at-a-time $flag 2> /dev/null)
    echo "{\"who\":\"kiln-one-at-a-time\",\"query\":\"$q\",\"threads\":1,\"r\":$json}" >> "$log"
  done
done

venv="$work/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c 'import embreex, numpy' 2> /dev/null || "$venv/bin/pip" install -q embreex numpy
"$venv/bin/pip" show embreex 2> /dev/null | awk '/^Version/ {print "embreex " $2}'

"$venv/bin/python" - "$work/grid1m.obj" "$rays" "$runs" "$work/hits-closest.bin" "$work/hits-any.bin" >> "$log" <<'PY'
import json, sys, time
import numpy as np
from embreex import rtcore_scene as rs
from embreex.mesh_construction import TriangleMesh

obj, rays_path, runs, hits_closest, hits_any = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
out = lambda **kv: print(json.dumps(kv), flush=True)

# The OBJ as tobj triangulates it: polygons fan-split from their first vertex.
verts, faces = [], []
with open(obj) as f:
    for line in f:
        if line.startswith("v "):
            verts.append(line.split()[1:4])
        elif line.startswith("f "):
            n = len(verts)
            idx = [int(tok.split("/", 1)[0]) for tok in line.split()[1:]]
            idx = [i - 1 if i > 0 else n + i for i in idx]
            for k in range(1, len(idx) - 1):
                faces.append((idx[0], idx[k], idx[k + 1]))
V = np.array(verts, dtype=np.float64).astype(np.float32)
F = np.array(faces, dtype=np.int32)
del verts, faces

R = np.fromfile(rays_path, dtype="<f4").reshape(-1, 6)
O = np.ascontiguousarray(R[:, :3])
D = np.ascontiguousarray(R[:, 3:])
ours_c = np.fromfile(hits_closest, dtype=[("t", "<f4"), ("tri", "<u4")])
ours_a = np.fromfile(hits_any, dtype=[("t", "<f4"), ("tri", "<u4")])
assert len(ours_c) == len(R) == len(ours_a)

# Start TBB's worker threads on a one-triangle scene, so that the first
# timed build does not pay for them.
warm = rs.EmbreeScene()
TriangleMesh(warm, np.eye(3, dtype=np.float32), np.array([[0, 1, 2]], dtype=np.int32))
warm.run(O[:1], D[:1])
del warm

for robust in (True, False):
    name = "embree-robust" if robust else "embree-default"
    for rep in range(runs):
        scene = None  # release the previous one first
        t = time.perf_counter()
        scene = rs.EmbreeScene(robust=robust)
        TriangleMesh(scene, V, F)
        upload = time.perf_counter() - t
        t = time.perf_counter()
        scene.run(O[:1], D[:1])  # commits the scene: Embree's BVH build (TBB, all cores)
        build = time.perf_counter() - t
        out(who=name, phase="upload", ms=upload * 1e3, triangles=len(F))
        out(who=name, phase="build", ms=build * 1e3)
    for rep in range(runs):
        t = time.perf_counter()
        res = scene.run(O, D, output=1)
        s = time.perf_counter() - t
        hit = res["primID"] >= 0
        out(who=name, query="closest", threads=1, r=dict(rays=len(R), hits=int(hit.sum()), seconds=s, mrays_per_s=len(R) / s / 1e6))
        t = time.perf_counter()
        occ = scene.run(O, D, query="OCCLUDED")
        s = time.perf_counter() - t
        ahit = occ >= 0
        out(who=name, query="any", threads=1, r=dict(rays=len(R), hits=int(ahit.sum()), seconds=s, mrays_per_s=len(R) / s / 1e6))
    # Agreement with our hits: same hit/miss, and t within 1e-4 relative.
    ot = ours_c["t"].astype(np.float64)
    et = res["tfar"].astype(np.float64)
    ohit = np.isfinite(ot)
    both = ohit & hit
    t_ok = np.abs(ot - et) <= 1e-4 * np.maximum(np.abs(ot), np.abs(et))
    agree = (~ohit & ~hit) | (both & t_ok)
    out(who=name, agreement="closest", rays=len(R), agree=int(agree.sum()),
        ours_hit_embree_miss=int((ohit & ~hit).sum()), ours_miss_embree_hit=int((~ohit & hit).sum()),
        t_differs=int((both & ~t_ok).sum()))
    oa = ours_a["t"] == 0.0
    out(who=name, agreement="any", rays=len(R), agree=int((oa == ahit).sum()),
        ours_hit_embree_miss=int((oa & ~ahit).sum()), ours_miss_embree_hit=int((~oa & ahit).sum()))
    del scene
PY

echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$log" <<'PY'
import json, statistics, sys
from collections import defaultdict
recs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
med = statistics.median
phases = defaultdict(list)
runs = defaultdict(list)
firsts = defaultdict(list)
agree = {}
accels = set()
for r in recs:
    if "phase" in r:
        phases[(r["who"], r["phase"])].append(r["ms"])
    elif "agreement" in r:
        agree[(r["who"], r["agreement"])] = r
    else:
        runs[(r["who"], r["query"], r["threads"])].append(r["r"])
        if "accel" in r:
            accels.add(r["accel"])
        if r.get("first_ray"):
            for k, v in r["first_ray"].items():
                firsts[k].append(v)

def mr(key):
    v = runs.get(key)
    return (med(x["mrays_per_s"] for x in v), med(x["seconds"] for x in v), v[0]["hits"], max(x["mrays_per_s"] for x in v)) if v else None

rays = next(iter(runs.values()))[0]["rays"]
print(f"\nkiln intersector: {', '.join(sorted(accels))}")
print(f"\n{rays} rays; medians of {len(next(iter(runs.values())))} runs\n")
print("| tracer | query | threads | Mrays/s | seconds | best Mrays/s | hits |")
print("|---|---|---|---|---|---|---|")
for key in sorted(runs, key=lambda k: (k[1], k[0] != "kiln", k[0], k[2])):
    m, s, h, best = mr(key)
    print(f"| {key[0]} | {key[1]} | {key[2]} | {m:.2f} | {s:.3f} | {best:.2f} | {h} |")

print("\n| ratio | closest | any |")
print("|---|---|---|")
for emb in ("embree-robust", "embree-default"):
    for t in (1, 2):
        cells = []
        for q in ("closest", "any"):
            a, b = mr(("kiln", q, t)), mr((emb, q, 1))
            cells.append(f"{a[0] / b[0]:.2f}" if a and b else "n/a")
        label = f"kiln {t} thread{'s' if t > 1 else ''} / {emb} 1 thread"
        print(f"| {label} | {cells[0]} | {cells[1]} |")
    cells = []
    for q in ("closest", "any"):
        a, b = mr(("kiln-one-at-a-time", q, 1)), mr((emb, q, 1))
        cells.append(f"{a[0] / b[0]:.2f}" if a and b else "n/a")
    print(f"| kiln 1 thread, one ray at a time / {emb} 1 thread | {cells[0]} | {cells[1]} |")
for q in ("closest", "any"):
    a, b = mr(("kiln", q, 2)), mr(("kiln", q, 1))
    if a and b:
        print(f"kiln 2-thread speed-up, {q}: {a[0] / b[0]:.2f}x")

tris = next((r["triangles"] for r in recs if "triangles" in r), None)
print("\n| build | median ms | Mtris/s | runs |")
print("|---|---|---|---|")
acc = "accel" if ("scenec", "accel") in phases else None
for key in sorted(phases):
    who, ph = key
    if who == "scenec" and ph not in ("accel", "total"):
        continue
    ms = med(phases[key])
    rate = f"{tris / ms / 1e3:.2f}" if tris and ph in ("accel", "build") else "-"
    print(f"| {who} {ph} | {ms:.1f} | {rate} | {len(phases[key])} |")
if acc is None:
    print("(scenec --timings has no `accel` phase yet: its total is shown)")

if firsts:
    f = {k: med(v) for k, v in firsts.items()}
    print(f"\nkernel trace, medians over {len(firsts['total'])} runs: map {f['map']:.3f} ms, "
          f"validate {f['validate']:.1f} ms, first ray {f['first']:.3f} ms; "
          f"open to first hit {f['total']:.1f} ms")

print()
for (who, q), a in sorted(agree.items()):
    extra = ", ".join(f"{k} {v}" for k, v in a.items() if k not in ("who", "agreement", "rays", "agree"))
    print(f"agreement {who} {q}: {100 * a['agree'] / a['rays']:.4f}% of {a['rays']} ({extra})")
PY
