#!/usr/bin/env bash
# Renders every scene in scenes/ with its own settings into docs/gallery/
# (PNG, 8-bit sRGB), plus the showcase renders the README shows at higher
# sample counts, and writes docs/gallery/README.md with the time of each.
# Usage: scripts/gallery.sh            (about a minute on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p scenec -p kernel
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=docs/gallery
mkdir -p "$out"
index="$out/README.md"
{
  echo "# Gallery"
  echo
  echo "Every scene in \`scenes/\`, rendered with its own settings by \`scripts/gallery.sh\`"
  echo "($(date -u +%Y-%m-%d), $(nproc) threads). Showcase renders at higher sample counts at the end."
  echo
  echo "| scene | renderer | time | image |"
  echo "|---|---|---|---|"
} > "$index"
render() { # name xml [kernel args...]
  local name=$1 xml=$2
  shift 2
  ./target/release/scenec "$xml" -o "$work/$name.bin" > /dev/null
  local line
  line=$(./target/release/kernel "$work/$name.bin" -o "$out/$name.png" "$@" 2>&1 | tail -n 1)
  local renderer time
  renderer=$(echo "$line" | sed -E 's/^kernel: ([A-Za-z]+) .* at ([0-9]+) spp.*/\1, \2 spp/')
  time=$(echo "$line" | sed -E 's/.* in ([0-9.]+) s,.*/\1 s/')
  echo "| \`$name\` | $renderer | $time | ![$name]($name.png) |" >> "$index"
  echo "$line"
}
for xml in scenes/*.xml; do
  render "$(basename "$xml" .xml)" "$xml"
done
render showcase-cornell-box scenes/cornell-box.xml --spp 1024
render showcase-compound-material scenes/compound-material.xml --spp 256
echo "wrote $index"
