#!/usr/bin/env bash
# usage: bench/ab-kernels.sh RUNS name:kernel:blob ...  (rays from bench/trace-1m.sh, or $RAYS)
# Medians of Mrays/s, closest and any hit, kernel trace --threads 1, the specs interleaved.
runs=$1; shift
rays=${RAYS:-${TMPDIR:-/tmp}/kiln-bench/rays-1000000-s1.bin}
out=$(mktemp)
for i in $(seq $runs); do
  for spec in "$@"; do
    IFS=: read name k b <<< "$spec"
    for q in closest any; do
      flag=""; [ $q = any ] && flag=--any-hit
      m=$($k trace $b --rays $rays --threads 1 $flag 2>/dev/null | python3 -c 'import json,sys; print(json.loads(sys.stdin.read())["mrays_per_s"])')
      echo "$name $q $m" >> $out
    done
  done
done
python3 - $out <<'PY'
import sys, statistics
from collections import defaultdict
d = defaultdict(list)
for l in open(sys.argv[1]):
    n, q, m = l.split(); d[(n, q)].append(float(m))
names = list(dict.fromkeys(k[0] for k in d))
for n in names:
    c, a = d[(n, "closest")], d[(n, "any")]
    print(f"{n:20s} closest {statistics.median(c):.2f} (max {max(c):.2f})  any {statistics.median(a):.2f} (max {max(a):.2f})  n={len(c)}")
PY
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
