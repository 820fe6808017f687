#!/usr/bin/env bash
# scenes/cornell-box.xml path traced by kiln and by Mitsuba 3 (the `mitsuba`
# wheel from PyPI, variants llvm_ad_rgb and scalar_rgb) with the same
# geometry, materials, light and camera, at the same samples per pixel.
# Prints, as Markdown tables: the image means, the relative MSE of kiln
# against Mitsuba next to the seed-against-seed noise floor of each, a block
# test that finds where the images differ beyond noise, and the wall times.
#
# Usage: bench/mitsuba-cornell.sh [SPP] [RUNS]   (defaults 64 and 3)
#   REF_SPP=N  spp of the Mitsuba llvm_ad_rgb reference (default 1024; 0: none)
#
# Steps: Debian's libllvm19 if missing (Dr.Jit's LLVM backend loads it through
# DRJIT_LIBLLVM_PATH); a Python virtual environment at target/mitsuba-venv
# with pinned mitsuba and numpy; release build of scenec and kernel;
# bench/mitsuba_cornell.py converts the XML (ElementTree; the subset this
# scene uses, anything else is refused) into a Mitsuba scene (PLY shapes,
# see the equivalence notes at the top of that file) and checks that its
# Russian roulette starts where kiln's does (rr-check); kiln renders seeds 1
# and 2 on 2 threads and on 1 thread, RUNS times each before Mitsuba and
# RUNS times after it (time: the process's wall time, the blob compiled
# beforehand; the kernel's own closing line is logged beside it; the two
# series' medians are printed apart, so that a machine whose speed drifts
# during the run shows it); each Mitsuba variant renders in a fresh process, seeds 1,
# 2, then RUNS - 1 more: the first render of the process is "cold" (for
# llvm_ad_rgb it traces and JIT-compiles the kernels, with an empty kernel
# cache: HOME points at a new folder, so ~/.drjit is empty), the others are
# "warm"; then one more process per variant on 1 thread (dr.set_thread_count),
# warm renders only counted; then the reference. The comparison writes
# docs/gallery/cornell-{kiln,mitsuba,diff}.png.
set -euo pipefail
cd "$(dirname "$0")/.."
spp=${1:-64}
runs=${2:-3}
ref_spp=${REF_SPP:-1024}
work=${TMPDIR:-/tmp}/kiln-bench/mitsuba-cornell
rm -rf "$work"
mkdir -p "$work"
log="$work/times.jsonl"
: > "$log"
now() { date +%s.%N; }

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
awk '$1 > 0.5 {print "warning: load " $1 " before the run: the timings will be off" > "/dev/stderr"}' /proc/loadavg

# Dr.Jit's LLVM backend needs a shared libLLVM: Debian's libllvm19.
if ! dpkg -s libllvm19 > /dev/null 2>&1; then
  apt-get update -q > /dev/null
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q libllvm19 > /dev/null
fi
DRJIT_LIBLLVM_PATH=$(dpkg -L libllvm19 | grep -m1 '/libLLVM-19\.so$' || dpkg -L libllvm19 | grep -m1 '/libLLVM\.so\.19')
export DRJIT_LIBLLVM_PATH
echo "libllvm19 $(dpkg-query -W -f '${Version}' libllvm19): $DRJIT_LIBLLVM_PATH"

venv=target/mitsuba-venv
mitsuba_version=3.9.1
numpy_version=2.4.6
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c "import mitsuba, numpy, sys; sys.exit(mitsuba.__version__ != '$mitsuba_version' or numpy.__version__ != '$numpy_version')" 2> /dev/null \
  || "$venv/bin/pip" install -q "mitsuba==$mitsuba_version" "numpy==$numpy_version"
py="$venv/bin/python"
"$py" -c 'import mitsuba, drjit, numpy; print(f"mitsuba {mitsuba.__version__}, drjit {drjit.__version__}, numpy {numpy.__version__}")'

cargo build --release -q -p scenec --bin scenec
cargo build --release -q -p kernel --bin kernel
# Copies, so that a rebuild in this tree during the run changes nothing here.
cp ./target/release/scenec ./target/release/kernel "$work/"
scenec=$work/scenec
kernel=$work/kernel
echo "kiln: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . 2> /dev/null || echo ' (work tree modified)')"

scene=scenes/cornell-box.xml
blob="$work/cornell.bin"
"$scenec" "$scene" -o "$blob" > /dev/null
"$py" bench/mitsuba_cornell.py convert "$scene" "$work/mitsuba"
# Mitsuba's rr_depth against kiln's roulette rule (exits 1 if they differ).
"$py" bench/mitsuba_cornell.py rr-check "$work/mitsuba"
read -r width height < <("$py" -c 'import json, sys; c = json.load(open(sys.argv[1]))["camera"]; print(c["width"], c["height"])' "$work/mitsuba/scene.json")
echo "scene: $scene, ${width}x${height}, $spp spp, $runs runs; Mitsuba reference: $ref_spp spp"

# kiln. The image does not depend on the thread count, so the 1-thread runs
# only time.
kiln=1
if ! "$kernel" "$blob" -o "$work/probe.pfm" --spp 1 -q 2> "$work/probe.txt"; then
  echo "kiln: $(cat "$work/probe.txt") -- comparing Mitsuba with itself only" >&2
  kiln=0
fi
# kiln_runs PHASE: RUNS renders of each seed on 2 and on 1 thread.
kiln_runs() {
  for i in $(seq "$runs"); do
    for t in 2 1; do
      for s in 1 2; do
        t0=$(now)
        "$kernel" "$blob" -o "$work/kiln-t$t-s$s.pfm" --spp "$spp" --seed "$s" --threads "$t" 2> "$work/kiln-stderr.txt"
        t1=$(now)
        echo "{\"who\":\"kiln\",\"phase\":\"$1\",\"threads\":$t,\"seed\":$s,\"spp\":$spp,\"seconds\":$(awk "BEGIN {print $t1 - $t0}")}" >> "$log"
        echo "threads $t: $(tr '\r' '\n' < "$work/kiln-stderr.txt" | grep -v '^ *$' | tail -n1)" >> "$work/kiln-summaries.txt"
      done
    done
  done
}
if [ "$kiln" = 1 ]; then
  kiln_runs before
  tail -n2 "$work/kiln-summaries.txt"
  cmp -s "$work/kiln-t1-s1.pfm" "$work/kiln-t2-s1.pfm" || echo "warning: kiln's image depends on the thread count" >&2
fi

# Mitsuba.
variants="llvm_ad_rgb scalar_rgb"
seeds=$(seq -s, 1 "$((runs + 1))")
for v in $variants; do
  home=$(mktemp -d "$work/home-XXXX")  # empty ~/.drjit: the first llvm render compiles
  HOME="$home" "$py" bench/mitsuba_cornell.py render "$work/mitsuba" "$v" "$spp" "$seeds" "$work/$v" >> "$log"
  "$py" bench/mitsuba_cornell.py render "$work/mitsuba" "$v" "$spp" "$seeds" "$work/$v-t1" --threads 1 \
    | sed 's/"who": "mitsuba"/"who": "mitsuba", "pinned": 1/' >> "$log"
done
# kiln again, after Mitsuba (the same images).
if [ "$kiln" = 1 ]; then
  kiln_runs after
fi
if [ "$ref_spp" -gt 0 ]; then
  "$py" bench/mitsuba_cornell.py render "$work/mitsuba" llvm_ad_rgb "$ref_spp" 1000 "$work/ref" \
    | sed 's/"who": "mitsuba"/"who": "reference"/' >> "$log"
fi

echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"

"$py" - "$work" "$spp" "$runs" "$ref_spp" "$kiln" "$width" "$height" <<'PY'
import json, sys
work, spp, runs, ref_spp, kiln, w, h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == "1", int(sys.argv[6]), int(sys.argv[7])
images = {}
if kiln:
    images.update({"kiln-s1": f"{work}/kiln-t2-s1.pfm", "kiln-s2": f"{work}/kiln-t2-s2.pfm"})
variants = ["llvm_ad_rgb", "scalar_rgb"]
for v in variants:
    images.update({f"{v}-s1": f"{work}/{v}-s1.npy", f"{v}-s2": f"{work}/{v}-s2.npy"})
if ref_spp:
    images["ref"] = f"{work}/ref-s1000.npy"
json.dump(dict(images=images, spp=spp, ref_spp=ref_spp, width=w, height=h, mitsuba_variants=variants,
               times=f"{work}/times.jsonl", runs=runs, gallery="docs/gallery" if kiln else f"{work}/gallery"),
          open(f"{work}/manifest.json", "w"), indent=1)
PY
"$py" bench/mitsuba_cornell.py compare "$work/manifest.json" | tee "$work/report.md"
