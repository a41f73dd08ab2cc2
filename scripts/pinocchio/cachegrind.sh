#!/usr/bin/env bash
# Exact counters for our generated functions and Pinocchio's, where the timers of run.sh are
# noisy: per call, the instructions executed, the instruction-cache misses (I1, as cachegrind
# simulates this host's) and the data-cache misses, by cachegrind (`apt-get install valgrind`) of
# `repeat <model> <quantity> 0` and `… <calls>` of each side's program, by difference. A dev
# script, outside the product, never run by CI or `cargo test`.
#
#   scripts/pinocchio/cachegrind.sh [calls] [model ...]
#
# Built for `-C target-cpu=haswell` (AVX2 and FMA): valgrind 3.19 has no AVX-512, so a
# `target-cpu=native` binary of an AVX-512 host does not run under it. The counts are of the
# machine code, not of time: a change that moves them moves the work, whatever this host's
# noise does to the timers. Pinocchio is built the same way (`-march=haswell`, otherwise run.sh's
# flags). Prints per call, for each side, instructions, I1 misses and D1 misses.
set -euo pipefail
calls=${1:-1000}
shift || true
models=("$@")
[[ ${#models[@]} -gt 0 ]] || models=(Puma560 SpatialChain6 Chain10 Chain20 Chain30)
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 1; }
(cd "$root" && RUSTFLAGS="-C target-cpu=haswell" CARGO_TARGET_DIR="$target/pinocchio/cargo-haswell" \
  cargo build -q --release -p wip-tests --features large-models --example pinocchio_compare)
wip=$target/pinocchio/cargo-haswell/release/examples/pinocchio_compare
prefix=${PINOCCHIO_PREFIX:-$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix}
[ -f "$prefix/include/pinocchio/config.hpp" ] || { echo "no Pinocchio headers under $prefix (pip install pin)" >&2; exit 1; }
pin=$target/pinocchio/pin_compare-haswell
if [ ! -x "$pin" ] || [ "$here/pin_compare.cpp" -nt "$pin" ]; then
  echo "building $pin (header-only Pinocchio; a few minutes)" >&2
  ${CXX:-g++} -std=c++17 -O3 -march=haswell -DNDEBUG \
    -isystem "$prefix/include" -isystem "${EIGEN_INCLUDE:-/usr/include/eigen3}" \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    "$here/pin_compare.cpp" -o "$pin"
fi
data=$target/pinocchio/data-haswell
"$wip" dump "$data"

# The summary line's number for `label` ("I   refs", "I1  misses", "D1  misses").
count() { grep -F "$2" "$1" | head -1 | sed 's/.*: *//; s/ .*//; s/,//g'; }
out=$(mktemp -d)
printf 'per call (%s calls)\t\twip\t\t\tPinocchio\n' "$calls"
printf 'model\tquantity\tinstructions\tI1 misses\tD1 misses\tinstructions\tI1 misses\tD1 misses\n'
for m in "${models[@]}"; do
  for q in M nle C G cv fd; do
    for n in 0 "$calls"; do
      valgrind --tool=cachegrind --cache-sim=yes --cachegrind-out-file=/dev/null \
        "$wip" repeat "$m" "$q" "$n" >/dev/null 2>"$out/wip$n"
      valgrind --tool=cachegrind --cache-sim=yes --cachegrind-out-file=/dev/null \
        "$pin" repeat "$data" "$m" "$q" "$n" >/dev/null 2>"$out/pin$n"
    done
    per() { echo "scale=1; ($(count "$out/$1$calls" "$2") - $(count "$out/${1}0" "$2")) / $calls" | bc; }
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$m" "$q" \
      "$(per wip 'I   refs')" "$(per wip 'I1  misses')" "$(per wip 'D1  misses')" \
      "$(per pin 'I   refs')" "$(per pin 'I1  misses')" "$(per pin 'D1  misses')"
  done
done
rm -rf "$out"
