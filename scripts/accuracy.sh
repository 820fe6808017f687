#!/usr/bin/env bash
# Measures what accuracy costs in time with `kernel converge` and writes
# docs/accuracy.md, its plots (docs/accuracy/*.png) and CSVs
# (docs/accuracy/*.csv). Scene variants are derived from scenes/*.xml with
# sed (or written inline) under a temporary folder.
# Usage: scripts/accuracy.sh      (about 5 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p scenec -p kernel
K=./target/release/kernel
SC=./target/release/scenec
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ln -s "$PWD/scenes/assets" "$work/assets"
out=docs/accuracy
mkdir -p "$out"
rm -f "$out"/*.csv "$out"/*.png
start=$(date +%s)

# variant NAME SRC.xml SED-SCRIPT: writes $work/NAME.xml and compiles it.
variant() {
  sed -e "$3" "$2" > "$work/$1.xml"
  "$SC" "$work/$1.xml" -o "$work/$1.bin" > /dev/null
}
PT='<renderer type="pathtracing" samplesPerPixel="16"\/>'
set_renderer() { echo "s|$PT|$1|"; }
converge() { echo "+ kernel converge $*" | sed "s|$work/||g" >&2; "$K" converge "$@"; }

# --- Cornell box, 128 x 128 ------------------------------------------------
cb=scenes/cornell-box.xml
size='s/width="256" height="256"/width="128" height="128"/'
variant cb-pt "$cb" "$size"
variant cb-direct "$cb" "$size; $(set_renderer '<renderer type="pathtracing" directOnly="true"/>')"
variant cb-rt "$cb" "$size; $(set_renderer '<renderer type="recursiveRaytracing" maxDepth="5"/>')"
variant cb-rc "$cb" "$size; $(set_renderer '<renderer type="raycasting"/>')"
variant cb-linear "$cb" "$size; s|<intersector type=\"bvh\"/>|<intersector type=\"linear\"/>|"
grep -q 'type="linear"' "$work/cb-linear.xml"
c=$out/cornell.csv
ref=$work/cornell-ref.exr
converge "$work/cb-pt.bin" --max-spp 128 --reference-spp 2048 --save-reference "$ref" \
  --csv "$c" --label cornell
converge "$work/cb-direct.bin" --max-spp 128 --reference "$ref" --csv "$c" --append --label "cornell directOnly"
converge "$work/cb-rt.bin" --max-spp 128 --reference "$ref" --csv "$c" --append --label cornell
converge "$work/cb-rc.bin" --max-spp 1 --reference "$ref" --csv "$c" --append --label cornell

# --- compound-material (glossy tori), 160 x 128 -------------------------------
cm=scenes/compound-material.xml
variant cm-pt "$cm" ""
variant cm-direct "$cm" "$(set_renderer '<renderer type="pathtracing" directOnly="true"/>')"
variant cm-rt "$cm" "$(set_renderer '<renderer type="recursiveRaytracing" maxDepth="5"/>')"
variant cm-rc "$cm" "$(set_renderer '<renderer type="raycasting"/>')"
g=$out/compound.csv
gref=$work/compound-ref.exr
converge "$work/cm-pt.bin" --max-spp 128 --reference-spp 2048 --save-reference "$gref" \
  --csv "$g" --label compound
converge "$work/cm-direct.bin" --max-spp 128 --reference "$gref" --csv "$g" --append --label "compound directOnly"
converge "$work/cm-rt.bin" --max-spp 128 --reference "$gref" --csv "$g" --append --label compound
converge "$work/cm-rc.bin" --max-spp 1 --reference "$gref" --csv "$g" --append --label compound

# --- texture filtering: nearest against bilinear ----------------------------
# A checker floor running into the distance: magnified near the camera,
# minified (many texels per pixel) far away. A directional light and
# nothing else to hit, so pixel antialiasing is the only thing sampled.
texture() { # FILTER
  cat > "$work/tex-$1.xml" <<EOF
<scene>
  <camera eye="0 1 3" view="0 -0.35 -1" fov="45" width="128" height="96"/>
  <renderer type="pathtracing" samplesPerPixel="16"/>
  <light type="directional" direction="0 -1 0" power="3.14159265"/>
  <triangleMesh>
    <material><diffuse><albedo><texture type="$1" filename="assets/checker.png" repeat="true"/></albedo></diffuse></material>
    <polygon>
      <vertex v="-4 0 3" t="0 0"/> <vertex v="4 0 3" t="4 0"/> <vertex v="4 0 -40" t="4 21.5"/> <vertex v="-4 0 -40" t="0 21.5"/>
    </polygon>
  </triangleMesh>
</scene>
EOF
  "$SC" "$work/tex-$1.xml" -o "$work/tex-$1.bin" > /dev/null
}
texture nearest
texture bilinear
t=$out/texture.csv
converge "$work/tex-nearest.bin" --max-spp 256 --reference-spp 4096 --save-reference "$work/tex-nearest-ref.exr" \
  --csv "$t" --label nearest
converge "$work/tex-bilinear.bin" --max-spp 256 --reference-spp 4096 --save-reference "$work/tex-bilinear-ref.exr" \
  --csv "$t" --append --label bilinear
converge "$work/tex-bilinear.bin" --spp 256 --reference "$work/tex-nearest-ref.exr" \
  --csv "$t" --append --label "bilinear vs nearest reference"

# --- intersectors: linear against bvh ---------------------------------------
i=$out/intersector.csv
converge "$work/cb-pt.bin" --max-spp 64 --reference "$ref" --csv "$i" --label "cornell bvh"
# 32 triangles: the renderer traces the bvh blob without its tree (every
# triangle, 16 at a time in lanes); the tree itself for comparison.
converge "$work/cb-pt.bin" --max-spp 64 --reference "$ref" --csv "$i" --append --label "cornell bvh tree" \
  --blob-intersector
converge "$work/cb-linear.bin" --max-spp 64 --reference "$ref" --csv "$i" --append --label "cornell linear"
# The tori (3842 triangles) at 40 x 32: linear tests every triangle.
small='s/width="160" height="128"/width="40" height="32"/'
variant cms-bvh "$cm" "$small"
variant cms-linear "$cm" "$small; s|$PT|&\n  <intersector type=\"linear\"/>|"
grep -q 'type="linear"' "$work/cms-linear.xml"
sref=$work/compound-small-ref.exr
converge "$work/cms-bvh.bin" --max-spp 8 --reference-spp 1024 --save-reference "$sref" \
  --csv "$i" --append --label "compound 40x32 bvh"
converge "$work/cms-linear.bin" --max-spp 8 --reference "$sref" --csv "$i" --append --label "compound 40x32 linear"
# Bit for bit: the same render through both intersectors.
same() { # A.bin B.bin SPP
  "$K" "$1" -o "$work/a.pfm" --spp "$3" -q
  "$K" "$2" -o "$work/b.pfm" --spp "$3" -q
  if cmp -s "$work/a.pfm" "$work/b.pfm"; then
    echo identical
  else
    local bytes rmse
    bytes=$(cmp -l "$work/a.pfm" "$work/b.pfm" | wc -l)
    rmse=$("$K" converge "$2" --reference "$work/a.pfm" --spp "$3" -q | awk -F, 'NR == 2 { print $5 }')
    echo "NOT identical ($bytes of $(stat -c %s "$work/a.pfm") bytes of the PFM differ; RMSE between the two images $(printf %.2e "$rmse"))"
  fi
}
same_cb=$(same "$work/cb-pt.bin" "$work/cb-linear.bin" 16)
same_cm=$(same "$work/cms-bvh.bin" "$work/cms-linear.bin" 8)
# ... and the error columns of the CSV, level by level.
errors_equal() { # LABEL-A LABEL-B
  local a b
  a=$(awk -F, -v l="$1" '$2 == l { print $3, $5, $6 }' "$i")
  b=$(awk -F, -v l="$2" '$2 == l { print $3, $5, $6 }' "$i")
  if [ -n "$a" ] && [ "$a" = "$b" ]; then echo "equal at every level"; else echo "NOT equal"; fi
}
err_cb=$(errors_equal "cornell bvh" "cornell linear")
err_tree=$(errors_equal "cornell bvh tree" "cornell linear")
err_cm=$(errors_equal "compound 40x32 bvh" "compound 40x32 linear")
ratio() { # BVH-LABEL LINEAR-LABEL: linear time / bvh time at the largest level
  awk -F, -v a="$1" -v b="$2" '$2 == a { t1 = $4 } $2 == b { t2 = $4 } END { printf "%.1f", t2 / t1 }' "$i"
}
ratio_cb=$(ratio "cornell bvh" "cornell linear")
ratio_tree=$(ratio "cornell bvh" "cornell bvh tree")
ratio_cm=$(ratio "compound 40x32 bvh" "compound 40x32 linear")

# --- plots --------------------------------------------------------------------
plot() { # NAME TITLE CSV... : prints the summary table
  local name=$1 title=$2
  shift 2
  "$K" converge plot "$@" -o "$out/$name.png" --title "$title"
}
sum_cb=$(plot cornell "Cornell box 128x128: RMSE against time (pathtracing reference)" "$c")
plot cornell-spp "Cornell box 128x128: RMSE against samples per pixel" "$c" --x spp > /dev/null
sum_cm=$(plot compound "compound-material 160x128: RMSE against time (pathtracing reference)" "$g")
plot compound-relmse "compound-material: relative MSE against samples per pixel" "$g" --x spp --metric relmse > /dev/null
sum_tx=$(plot texture "Texture filtering: RMSE against time" "$t")
sum_in=$(plot intersector "Intersectors: RMSE against time" "$i")
elapsed=$(( $(date +%s) - start ))

# --- the document ---------------------------------------------------------------
table() { # CSV: every row as Markdown
  echo "| series | renderer | spp | seconds | RMSE | relMSE |"
  echo "|---|---|---:|---:|---:|---:|"
  awk -F, 'NR > 1 { printf "| %s | %s | %d | %.4f | %.4e | %.4e |\n", $2, $1, $3, $4, $5, $6 }' "$1"
}
slope() { # SUMMARY LABEL RENDERER: the RMSE/spp slope of that series
  echo "$1" | awk -F'|' -v l="$2" -v r="$3" '{ gsub(/^ +| +$/, "", $2); gsub(/^ +| +$/, "", $3); gsub(/ /, "", $9) } $2 == l && $3 == r { print $9 }'
}
when=$(date -u +%Y-%m-%d)
cpu=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //' || echo unknown)
doc=docs/accuracy.md
tmp=$work/accuracy.md
{
cat <<EOF
# What accuracy costs in time

Written by \`scripts/accuracy.sh\` on $when, on a machine with $(nproc) cores
($cpu), in ${elapsed} s. **Timings are noisy**: the machine is shared with
other engineers' builds, so a level can take longer than the next one up.
The errors do not depend on the machine: same blob, same seed, same image.

## How it is measured

\`kernel converge SCENE.bin\` renders the scene at 1, 2, 4, ... samples per
pixel (each level a separate render with its own timing and the same seed),
compares each image with a reference and writes one CSV row per level:
\`renderer,label,spp,seconds,rmse,relmse\`.

- **seconds**: wall time of the render proper, on $(nproc) threads (not loading the blob,
  building the scene or writing files).
- **RMSE**: \`sqrt(mean over pixels and channels of (x - ref)^2)\`, linear radiance.
- **relMSE**: the relative MSE of the denoising literature,
  \`mean over pixels and channels of (x - ref)^2 / (ref^2 + 1e-2)\`.
- **slope**: least squares of ln(RMSE) against ln(spp) over a series' levels
  (\`kernel converge plot\` prints it). For an unbiased renderer the RMSE falls
  as spp^-1/2 (slope -1/2), the relative MSE as spp^-1 (slope -1). Each plot
  has a dashed guide line of that slope through the first point of its
  longest series.

The reference is a \`pathtracing\` render at 16 x the largest level (2048 or
4096 spp) with another seed (its noise is independent of the levels', so the
measured MSE is a level's MSE plus the reference's, which is 1/16 of the
largest level's). **Every renderer of a scene is measured against the same
pathtracing reference**, so the biased renderers (\`recursiveRaytracing\`,
\`raycasting\`, and \`pathtracing directOnly\`, which leaves out indirect light)
show their error floor, their bias, instead of converging to zero.

Levels share samples: with the same seed the first N samples of the 2N-spp
level are those of the N-spp level, so the errors of one series are
correlated, and one rare bright path (a firefly) found at some level stays in
every level above it: it shows as a step or a plateau rather than as scatter.

The kernel reads images for \`converge\` references only (EXR or PFM). See
\`kernel converge --help\`; to put several renderers or settings on one plot,
run them with the same \`--csv\` and \`--append\`, or draw several CSVs with
\`kernel converge plot A.csv B.csv -o plot.png\`. The CSVs of this page are
in [\`accuracy/\`](accuracy/).

## Renderers: error against time

### Cornell box (\`scenes/cornell-box.xml\` at 128 x 128)

Diffuse walls lit by a small area light: most of the light that reaches the
boxes' shadowed sides and the ceiling is indirect.

![Cornell box: RMSE against time](accuracy/cornell.png)

![Cornell box: RMSE against spp](accuracy/cornell-spp.png)

$sum_cb

$(table "$c")

### Glossy: \`scenes/compound-material.xml\` (160 x 128)

Four tori with diffuse + phong lobes (sharpness 8 to 300) on a diffuse
floor, lit by a point light: direct light is exact per sample, the noise
comes from the glossy and diffuse bounces and the antialiasing.

![compound-material: RMSE against time](accuracy/compound.png)

![compound-material: relative MSE against spp](accuracy/compound-relmse.png)

$sum_cm

$(table "$g")

### What the slopes say

- **pathtracing** (unbiased): RMSE slope $(slope "$sum_cb" cornell pathtracing) on the
  Cornell box and $(slope "$sum_cm" compound pathtracing) on the tori, close to the -1/2 of
  Monte Carlo, and steeper than it: pixel positions follow the R2
  low-discrepancy sequence, which integrates a pixel's area (its edges,
  and with them much of the direct light) faster than random samples
  would, so it can beat -1/2 while the path-space noise is plain Monte
  Carlo. Fireflies (rare long paths to the small lamp) make single levels
  step instead of scatter.
  The relative MSE, which weighs dark and bright pixels alike, falls with
  slope $(echo "$sum_cb" | awk -F'|' '$2 ~ /^ cornell $/ && $3 ~ /pathtracing/ { gsub(/ /, "", $10); print $10 }')
  and $(echo "$sum_cm" | awk -F'|' '$2 ~ /^ compound $/ && $3 ~ /pathtracing/ { gsub(/ /, "", $10); print $10 }') (-1 expected): a
  steeper RMSE slope comes from the brightest pixels, which dominate the
  RMSE: most likely, on the Cornell box, the pixels on the edge of the
  lamp seen from below (radiance 17 against about 0.5 around it), a
  pixel-area integral that the R2 jitter converges faster than spp^-1/2
  (not separated out here).
- **pathtracing directOnly** and **recursiveRaytracing** are biased: they
  leave out light (all indirect light, resp. diffuse interreflection), so
  against the pathtracing reference their RMSE flattens at that bias
  (slopes $(slope "$sum_cb" "cornell directOnly" pathtracing) and
  $(slope "$sum_cb" cornell recursiveRaytracing) on the Cornell box, whose light is largely
  indirect; $(slope "$sum_cm" "compound directOnly" pathtracing) and
  $(slope "$sum_cm" compound recursiveRaytracing) on the tori). They are faster per sample
  and win at low time budgets, but no amount of time brings them below
  their floor. On the Cornell box, whose materials are all diffuse, the two
  give nearly the same errors (on the Cornell plots the directOnly curve
  lies under the recursiveRaytracing one): \`recursiveRaytracing\` follows only phong
  lobes, so it is light sampling alone, and \`directOnly\`'s MIS gives
  light sampling almost all the weight for a lamp that subtends far more
  solid-angle density than the cosine lobe (the power heuristic's weight is
  about 0.9998); \`recursiveRaytracing\` is faster since it traces no
  continuation ray. On the tori it follows the glossy lobes, so it sits
  below \`directOnly\`.
- **raycasting** takes one ray through each pixel centre: it ignores
  \`--spp\` (with a warning) and is a single point, the cheapest and, with
  no antialiasing, no indirect light and no glossy reflections, the least
  accurate.

## Texture filtering: nearest against bilinear

A checker floor running into the distance (inline in \`scripts/accuracy.sh\`):
magnified near the camera, minified far away, under a directional light with
nothing else to hit, so the only thing sampled is the pixel area
(antialiasing). Each filter is measured against its own reference (4096 spp):
nearest and bilinear reconstruct different continuous textures, and neither
is "right". The third series is bilinear at 4096 spp against the nearest
reference: how far apart the two filters' images are.

![texture filtering: RMSE against time](accuracy/texture.png)

$sum_tx

$(table "$t")

Bilinear blurs texel edges, so its pixels vary less within their area and
its error against its own reference is lower at every spp. The timings do
not separate the two filters: four texel fetches instead of one cost less
than the noise of this shared machine. With only pixel positions sampled
(R2 low-discrepancy jitter), both converge faster than -1/2 (RMSE slopes
$(slope "$sum_tx" nearest pathtracing) and $(slope "$sum_tx" bilinear pathtracing)). The two filters' converged images are far
apart (the third row): the choice of filter changes the image by much more
than the sampling error of any level here.

## Intersectors: linear against bvh

The same blob with \`<intersector type="linear">\` instead of \`bvh\`: the same
closest hits (SEMANTICS §10), so the same image. Checked here:

- bit for bit, the two rendered images are **$same_cb** on the Cornell box
  (128 x 128, 16 spp) and **$same_cm** on the tori at 40 x 32 (8 spp)
  (\`cmp\` of the PFM outputs);
- the RMSE and relMSE columns of the CSV are **$err_cb** for the Cornell box and
  **$err_cm** for the tori; for the Cornell box through its tree
  (\`--blob-intersector\`) against linear, **$err_tree**.
$(if [ "$same_cb$same_cm" != identicalidentical ]; then echo "
**Not always bit for bit.** SEMANTICS §10 promises the same closest hit (ties broken
by triangle order), so any difference means some ray got a different hit from the two
intersectors (when this was first run: one pixel of the Cornell box at 16 spp, none at
1 or 4 spp, most likely a ray through an edge or corner shared by two triangles). It
changes the error only in the last digits, but it is a bug to look at, not noise."; fi)

Otherwise only the time differs: at the largest level the linear intersector
took ${ratio_cb} x the bvh's time on the Cornell box and ${ratio_cm} x on the tori
(3842 triangles). The Cornell box has 32 triangles, so the renderer traces its bvh
blob without the tree (\`geometry::flat\`: every triangle, sixteen at a time in
AVX-512 lanes, the same hits); through the tree itself (series "cornell bvh tree",
\`kernel converge --blob-intersector\`) it takes ${ratio_tree} x the time without it.

![intersectors: RMSE against time](accuracy/intersector.png)

$sum_in

$(table "$i")
EOF
# Measured by hand (see the text): a quoted heredoc, so that its code
# spans stay as written.
cat <<'EOF'

## BVH build effort against trace time

`scenec --bvh-build median|fast|sah` (default `sah`; the option is part of
the blob's content hash) sets how much work the BVH build does: `median`
splits every node at the object median of its widest axis down to leaves of
at most 4 (no cost model), `fast` prices 8 bins per node with the SAH,
`sah` 32 bins (16 below 256 triangles) plus an exact sweep of every split
below 16 triangles. Measured on this machine, quiet, 2026-12-14 (build: the
`accel` phase of `scenec --timings`, median of 3, which also counts the
8-wide collapse and the reordering of triangles into leaf order, the same
for every effort; trace: `bench/ab-kernels.sh 5`, 1M incoherent rays, 1
thread, and `kernel ... --spp 64 --threads 1` for the tori):

| scene | effort | build ms | SAH cost | trace |
|---|---|---|---|---|
| 1M-triangle grid | median | 173 | 16.31 | closest 6.14, any 7.07 Mrays/s |
| | fast | 211 | 13.18 | closest 6.96, any 7.99 (9 runs: 6.58 / 7.21) |
| | sah | 213 | 13.20 | closest 6.87, any 7.61 (9 runs: 6.48 / 7.18) |
| tori (`compound-material`, 3842 triangles), 160x128, 64 spp | median | 1.5 | — | 1.72 s |
| | fast | 2.2 | — | 1.18 s |
| | sah | 2.3 | — | 1.15 s |

The median build saves a fifth of the build on the grid, whose regular
layout it splits almost as well as the SAH (trace 7-11% slower), and costs
50% more trace time on the tori, whose triangles cluster. `fast` and `sah`
trace the same within noise on both (the grid's extra bins buy nothing);
`sah` stays the default because it is never worse and its extra build time
is small next to the rest of the `accel` phase (collapse and reordering,
about 100 ms of the 213).

Also tuned against trace time (`docs/performance.md`, "trace-speed-2"): the
SAH's traversal cost, 3 for large scenes (3, 4 and 5 trace the same on the
grid, 2 or less is slower) and 1 for scenes of up to 4096 triangles
(smaller leaves; the Cornell box's 8-spp render went from 1.35 to 0.94 s
of CPU time).

Without a BVH at all (`linear`, no build), the "Intersectors" section
above gives the cost in time on the Cornell box and the tori.
EOF
} > "$tmp"
mv "$tmp" "$doc"
echo "wrote $doc and $out/ in ${elapsed} s"
