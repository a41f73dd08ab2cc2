//! The generated code must not depend on what the user's module has in scope: it uses absolute
//! paths only. This file shadows prelude names and common identifiers before deriving.
#![allow(dead_code, non_camel_case_types)]

struct Option;
struct Result;
struct Box;
struct Vec;
struct String;
struct T;
struct f64_alias;
mod nalgebra {}
mod wip {}
fn sin_cos() {}
fn zero() {}

#[derive(wip_runtime::Model)]
#[model(coordinates(q), gravity = [0, 0, -g])]
#[body(name = bob, frame = [rot_y(q)], mass = m, com = [0, 0, -l])]
struct Shadowed {
    m: f64,
    l: f64,
    g: f64,
}

#[test]
fn derives_with_prelude_names_shadowed() {
    let p = Shadowed { m: 2.0, l: 0.5, g: 9.81 };
    let q = wip_runtime::nalgebra::Vector1::new(0.3f64);
    let m = wip_runtime::Model::mass_matrix(&p, &q);
    assert!((m[(0, 0)] - 2.0 * 0.25).abs() < 1e-14);
}
