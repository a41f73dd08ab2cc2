#!/usr/bin/env bash
# Code-size and build budgets of the generated dynamics (issue 11, item 5).
#
# For each model (spatial chains of N links with every parameter a field, from
# tests/chain_source.rs, and the 13-DoF arm on the full WIP base, models/src/wip_arm.rs) this
# prints: the engine's expansion time (release engine, median of 7) and the generated source size;
# then, for a crate that declares only that model, depends on wip-runtime and calls every
# generated function once at f64 (as a binary or a test using the model does; declared alone,
# generic functions are never compiled to machine code): the time and peak memory of
# `cargo build` of that crate alone (its dependencies built beforehand, so the figure
# is the model's own cost: macro expansion plus compiling the generated code), in the default
# dev profile (the engine unoptimised, as a user's debug build runs it) and in release, and the
# rebuild after changing one number in an attribute (`gravity = [0, 0, -g]` becomes
# `[0, 0, -(1 * g)]`).
#
# Usage: scripts/budgets.sh [N ...]        (default: 2 4 6 8 10 12 16 20 30 and the WIP arm)
# Environment: BUDGET_DIR (default /tmp/wip-budgets), PROFILES (default "dev release").
# Needs GNU time (/usr/bin/time). Takes a long time; nothing here runs in CI.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${BUDGET_DIR:-/tmp/wip-budgets}
profiles=${PROFILES:-dev release}
sizes=("$@")
[[ ${#sizes[@]} -gt 0 ]] || sizes=(2 4 6 8 10 12 16 20 30 wip-arm)
mkdir -p "$dir"
export CARGO_TARGET_DIR="$dir/target"

cargo build -q --release --manifest-path "$root/Cargo.toml" -p wip-derive-core --example expand_time
expand="$CARGO_TARGET_DIR/release/examples/expand_time"

# One crate per model, in one workspace so that the dependencies are built once per profile.
members=()
for s in "${sizes[@]}"; do
  crate="$dir/m_$s"
  mkdir -p "$crate/src"
  if [[ $s == wip-arm ]]; then
    cp -r "$root/models/descriptions" "$crate/"   # what its `include = "…"` reads
    { echo "use wip_runtime::Model;"; sed -n '/^#\[derive(Model/,$p' "$root/models/src/wip_arm.rs"; } >"$crate/src/lib.rs"
    name=WipArm n=13 reduced="use wip_runtime::Constrained;
    let nu = wip_runtime::nalgebra::SVector::<f64, 10>::repeat(x);
    s += m.reduced_mass_matrix(&q).sum() + m.reduced_coriolis_matrix(&q, &nu).sum()
        + m.reduced_nonlinear_effects(&q, &nu).sum() + m.reduced_gravity(&q).sum()
        + m.null_space_basis_rate(&q, &q).sum();"
  else
    "$expand" --chain "$s" --print >"$crate/src/lib.rs"
    name=Chain$s n=$s reduced=
  fi
  # Every generated function at f64, as a binary or test that uses the model compiles them (a
  # crate that only declares a model compiles none of them to machine code: they are generic).
  cat >>"$crate/src/lib.rs" <<EOF

/// Every generated function at f64.
#[allow(unused_mut)]
pub fn exercise(x: f64) -> f64 {
    use wip_runtime::{Model, Regressor};
    let m = $name::default();
    let q = wip_runtime::nalgebra::SVector::<f64, $n>::repeat(x);
    let c = m.christoffel(&q);
    let mut s = m.mass_matrix(&q).sum() + m.coriolis_matrix(&q, &q).sum()
        + m.nonlinear_effects(&q, &q).sum() + m.coriolis_vector(&q, &q).sum() + m.gravity(&q).sum()
        + c[0][0][0] + m.forward_dynamics(&q, &q, &q).sum() + m.potential_energy(&q)
        + m.regressor(&q, &q, &q).sum() + m.slotine_li_regressor(&q, &q, &q, &q).sum()
        + m.base_regressor(&q, &q, &q).sum();
    $reduced
    s
}
EOF
  cat >"$crate/Cargo.toml" <<EOF
[package]
name = "m_${s//-/_}"
version = "0.0.0"
edition = "2021"
publish = false

[dependencies]
wip-runtime = { path = "$root/wip-runtime" }
EOF
  members+=("\"m_$s\"")
done
cat >"$dir/Cargo.toml" <<EOF
[workspace]
resolver = "2"
members = [$(IFS=,; echo "${members[*]}")]
EOF
cp "$root/rust-toolchain.toml" "$dir/"

printf '%-8s %12s %12s' model expand_ms source_kB
for p in $profiles; do printf ' %14s %12s %14s' "${p}_build_s" "${p}_peak_MB" "${p}_rebuild_s"; done
echo
for s in "${sizes[@]}"; do
  crate="$dir/m_$s"
  pkg="m_${s//-/_}"
  line=$(CARGO_MANIFEST_DIR="$crate" "$expand" "$crate/src/lib.rs" | grep -v stages | head -1)
  ms=$(sed -E 's/.*median ([0-9.]+) ms.*/\1/' <<<"$line")
  bytes=$(sed -E 's/.* ([0-9]+) bytes of tokens.*/\1/' <<<"$line")
  printf '%-8s %12s %12s' "$s" "$ms" "$((bytes / 1000))"
  for p in $profiles; do
    flag=(); [[ $p == release ]] && flag=(--release)
    (cd "$dir" && cargo build -q "${flag[@]}" -p wip-runtime)
    (cd "$dir" && cargo clean -q "${flag[@]}" -p "$pkg")
    t0=$(date +%s.%N)
    /usr/bin/time -f %M -o "$dir/rss" bash -c "cd '$dir' && cargo build -q ${flag[*]} -p $pkg"
    t1=$(date +%s.%N)
    rss=$(tail -1 "$dir/rss")
    sed -i 's/gravity = \[0, 0, -g\]/gravity = [0, 0, -(1 * g)]/' "$crate/src/lib.rs"
    t2=$(date +%s.%N)
    (cd "$dir" && cargo build -q "${flag[@]}" -p "$pkg")
    t3=$(date +%s.%N)
    sed -i 's/gravity = \[0, 0, -(1 \* g)\]/gravity = [0, 0, -g]/' "$crate/src/lib.rs"
    printf ' %14.1f %12d %14.1f' "$(bc <<<"$t1 - $t0")" "$((rss / 1024))" "$(bc <<<"$t3 - $t2")"
  done
  echo
done
