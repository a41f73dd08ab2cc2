#!/usr/bin/env bash
# Our generated dynamics against Pinocchio on the same systems (issue 11, item 6): a dev script,
# outside the product, never run by CI or `cargo test`. See scripts/pinocchio/README.md.
#
#   scripts/pinocchio/run.sh [rounds] [batches]
#
# Builds tests/examples/pinocchio_compare.rs and pin_compare.cpp, dumps our models, states and
# results, stops unless Pinocchio agrees to TOLERANCE, then runs the two timers in turn for
# `rounds` rounds (the order alternating), and prints the table.
set -euo pipefail

rounds=${1:-5}
batches=${2:-25}
tolerance=${TOLERANCE:-1e-12}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
out=$target/pinocchio
mkdir -p "$out"

# Pinocchio 4.1 from `pip install pin`: headers (and boost) under the wheel's cmeel prefix.
prefix=${PINOCCHIO_PREFIX:-$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix}
[ -f "$prefix/include/pinocchio/config.hpp" ] || { echo "no Pinocchio headers under $prefix (pip install pin)" >&2; exit 1; }
eigen=${EIGEN_INCLUDE:-/usr/include/eigen3}

march=${PIN_MARCH:-native}
pin=$out/pin_compare-$march
if [ ! -x "$pin" ] || [ "$here/pin_compare.cpp" -nt "$pin" ]; then
  echo "building $pin (header-only Pinocchio; a few minutes)" >&2
  ${CXX:-g++} -std=c++17 -O3 -march="$march" -DNDEBUG \
    -isystem "$prefix/include" -isystem "$eigen" \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    "$here/pin_compare.cpp" -o "$pin"
fi

# Both sides for the machine they run on: Pinocchio with -march=native, ours with
# -C target-cpu=native in a target directory of its own, so the flags do not invalidate the
# workspace's build. WIP_CPU=default builds ours as users get it (rustc's default x86-64 target,
# the workspace's target directory).
cpu=${WIP_CPU:-native}
if [ "$cpu" = default ]; then
  (cd "$root" && cargo build --release -p wip-tests --features large-models --example pinocchio_compare)
  wip=$target/release/examples/pinocchio_compare
else
  (cd "$root" && RUSTFLAGS="-C target-cpu=$cpu" CARGO_TARGET_DIR="$out/cargo-$cpu" \
    cargo build --release -p wip-tests --features large-models --example pinocchio_compare)
  wip=$out/cargo-$cpu/release/examples/pinocchio_compare
fi
models="Puma560 SpatialChain6 Chain10 Chain20 Chain30"

"$wip" dump "$out/data"
"$pin" check "$out/data" $models > "$out/check.tsv"
"$wip" counts > "$out/counts.tsv"
python3 "$here/table.py" check "$out/check.tsv" "$tolerance"

: > "$out/time.tsv"
for round in $(seq 1 "$rounds"); do
  echo "round $round of $rounds" >&2
  if [ $((round % 2)) -eq 1 ]; then
    "$wip" time "$batches" | sed "s/^/$round\t/" >> "$out/time.tsv"
    "$pin" time "$out/data" "$batches" $models | sed "s/^/$round\t/" >> "$out/time.tsv"
  else
    "$pin" time "$out/data" "$batches" $models | sed "s/^/$round\t/" >> "$out/time.tsv"
    "$wip" time "$batches" | sed "s/^/$round\t/" >> "$out/time.tsv"
  fi
done

echo "wip: rustc, target-cpu $cpu; Pinocchio: ${CXX:-g++} -O3 -march=$march; $(nproc) cores; $(date -u +%F)"
python3 "$here/table.py" table "$out/check.tsv" "$out/time.tsv" "$out/counts.tsv" "$rounds" "$batches"
