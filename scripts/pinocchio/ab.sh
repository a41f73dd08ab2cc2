#!/usr/bin/env bash
# Interleaved A/B of two builds of the comparison program (tests/examples/pinocchio_compare.rs):
# `rounds` rounds, each running both binaries' `time <batches>` in turn, the order alternating,
# then per model and quantity the median over rounds of each round's ratio B / A. A dev script,
# outside the product, never run by CI or `cargo test`. See scripts/pinocchio/README.md.
#
#   scripts/pinocchio/ab.sh <binary A> <binary B> [rounds] [batches] [out.tsv]
set -euo pipefail
[[ $# -ge 2 ]] || { echo "usage: $0 <binary A> <binary B> [rounds] [batches] [out.tsv]" >&2; exit 2; }
a=$1
b=$2
rounds=${3:-16}
batches=${4:-20}
out=${5:-$(mktemp)}
[[ "$(basename "$a")" != "$(basename "$b")" ]] || { echo "name the two binaries differently" >&2; exit 2; }
for x in "$a" "$b"; do [[ -x "$x" ]] || { echo "not an executable: $x" >&2; exit 2; }; done
here=$(cd "$(dirname "$0")" && pwd)
: > "$out"
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then order=("$a" "$b"); else order=("$b" "$a"); fi
  for x in "${order[@]}"; do
    "$x" time "$batches" | sed "s|^|$r\t$(basename "$x")\t|" >> "$out"
  done
done
python3 "$here/ab_table.py" "$out" "$(basename "$a")" "$(basename "$b")"
