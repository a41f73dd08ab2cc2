//! Symbolic results for the planar WIP, built as a checked model by hand (independent of the
//! front end), compared with the chapter's hand derivation (eqs. 3.78 and 3.80).

use proc_macro2::Span;
use syn::Ident;
use wip_derive_core::dynamics::derive;
use wip_derive_core::model::*;
use wip_derive_core::sym::eval::Env;
use wip_derive_core::sym::Rational;

fn id(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}
fn p(i: usize) -> Expr {
    Expr::Parameter(i)
}
fn num(n: i128) -> Expr {
    Expr::Number(Rational::int(n))
}
fn mul(a: Expr, b: Expr) -> Expr {
    Expr::Mul(Box::new(a), Box::new(b))
}
fn zero3() -> [[Expr; 3]; 3] {
    Default::default()
}
fn diag(a: Expr, b: Expr, c: Expr) -> [[Expr; 3]; 3] {
    let mut t = zero3();
    t[0][0] = a;
    t[1][1] = b;
    t[2][2] = c;
    t
}

/// m_p, m_w, i_w, r, m, l, i_xx, i_m, i_zz, g
fn planar_wip() -> Model {
    let names = ["m_p", "m_w", "i_w", "r", "m", "l", "i_xx", "i_m", "i_zz", "g"];
    let parameters = names
        .iter()
        .map(|n| Parameter { ident: id(n), ty: ScalarType::F64, folded: None })
        .collect();
    let coordinates = vec![Coordinate { ident: id("x") }, Coordinate { ident: id("alpha") }];
    let x = || Expr::Coordinate(0);
    let links = vec![
        Link {
            name: id("platform"),
            parent: None,
            frame: vec![Elementary { kind: ElementaryKind::Translation, axis: 0, argument: x() }],
            inertia: Inertia::Rigid { mass: p(0), com: Default::default(), tensor: zero3() },
            span: Span::call_site(),
        },
        Link {
            name: id("wheels"),
            parent: None,
            frame: vec![
                Elementary { kind: ElementaryKind::Translation, axis: 0, argument: x() },
                Elementary {
                    kind: ElementaryKind::Rotation,
                    axis: 1,
                    argument: Expr::Div(Box::new(x()), Box::new(p(3))),
                },
            ],
            inertia: Inertia::Rigid {
                mass: mul(num(2), p(1)),
                com: Default::default(),
                tensor: diag(num(0), mul(num(2), p(2)), num(0)),
            },
            span: Span::call_site(),
        },
        Link {
            name: id("pendulum"),
            parent: Some(0),
            frame: vec![Elementary {
                kind: ElementaryKind::Rotation,
                axis: 1,
                argument: Expr::Coordinate(1),
            }],
            inertia: Inertia::Rigid {
                mass: p(4),
                com: [num(0), num(0), p(5)],
                tensor: diag(p(6), p(7), p(8)),
            },
            span: Span::call_site(),
        },
    ];
    Model {
        ident: id("PlanarWip"),
        span: Span::call_site(),
        parameters,
        coordinates,
        links,
        gravity: [num(0), num(0), Expr::Neg(Box::new(p(9)))],
        constraints: Default::default(),
        inputs: Vec::new(),
        sources: Vec::new(),
        limits: Vec::new(),
    }
}

/// The chapter's planar model (eqs. 3.78 and 3.80, with the potential energy's sign corrected
/// as the README explains), written out by hand for q = (x, α):
/// `M = [[m_p + 2 m_w + 2 i_w / r² + m, m l cos α], [m l cos α, i_m + m l²]]`,
/// `C q̇ = [−m l sin α α̇², 0]`, `G = [0, −m g l sin α]`, `P = m g l cos α`.
fn hand(p: &[f64], q: &[f64], qd: &[f64]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) {
    let [m_p, m_w, i_w, r, m, l, _, i_m, _, g] = <[f64; 10]>::try_from(p).expect("10 parameters");
    let (s, c) = q[1].sin_cos();
    let m11 = m_p + 2.0 * m_w + 2.0 * i_w / (r * r) + m;
    (
        [[m11, m * l * c], [m * l * c, i_m + m * l * l]],
        [-m * l * s * qd[1] * qd[1], 0.0],
        [0.0, -m * g * l * s],
        m * g * l * c,
    )
}

/// Seeded parameter sets and states (`wip_rng::Rng`): every parameter in [0.05, 2] (g in [1, 20]),
/// q in [−3, 3], q̇ in [−2, 2], so a term with a wrong parameter, factor or sign shows.
fn samples(n: usize) -> Vec<([f64; 10], [f64; 2], [f64; 2])> {
    let mut rng = wip_rng::Rng::new(0x5eed);
    let mut unit = move || rng.unit();
    (0..n)
        .map(|_| {
            let mut p = [0.0; 10];
            for x in &mut p {
                *x = 0.05 + 1.95 * unit();
            }
            p[9] = 1.0 + 19.0 * unit();
            let q = [6.0 * unit() - 3.0, 6.0 * unit() - 3.0];
            let qd = [4.0 * unit() - 2.0, 4.0 * unit() - 2.0];
            (p, q, qd)
        })
        .collect()
}

// The loops spell out M[j][k] against the chapter's m_jk.
#[allow(clippy::needless_range_loop)]
#[test]
fn planar_wip_matches_chapter_eqs_3_78_and_3_80() {
    let model = planar_wip();
    let d = derive(&model).expect("derives");
    let lag = d.lagrangian.as_ref().expect("a two-coordinate model has the Lagrangian forms");
    // Every entry of M (both triangles), C q̇, G and P equals the chapter's closed form (`hand`)
    // at seeded random parameters and states, to rounding.
    for (params, q, qd) in samples(50) {
        let env = Env { params: &params, q: &q, qd: &qd };
        let (m, cqd, g, pe) = hand(&params, &q, &qd);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        let at = format!("at p = {params:?}, q = {q:?}, q̇ = {qd:?}");
        for j in 0..2 {
            for k in 0..2 {
                let got = d.sym.eval(&lag.mass_matrix[j][k], &env);
                assert!(close(got, m[j][k]), "M[{j}][{k}] = {got}, chapter {} {at}", m[j][k]);
            }
            let got = d.sym.eval(&lag.coriolis_vector[j], &env);
            assert!(close(got, cqd[j]), "(C q̇)[{j}] = {got}, chapter {} {at}", cqd[j]);
            let got = d.sym.eval(&d.gravity[j], &env);
            assert!(close(got, g[j]), "G[{j}] = {got}, chapter {} {at}", g[j]);
        }
        let got = d.sym.eval(&d.potential_energy, &env);
        assert!(close(got, pe), "P = {got}, chapter {pe} {at}");
    }
    // Fully expanded and simplified: as many terms as the chapter's entries have.
    assert_eq!(lag.mass_matrix[0][0].len(), 4, "m_p + 2 m_w + 2 i_w / r² + m");
    assert_eq!(lag.mass_matrix[0][1].len(), 1, "m l cos α");
    assert_eq!(lag.mass_matrix[1][1].len(), 2, "i_m + m l²");
}

#[test]
fn planar_wip_emits() {
    let model = planar_wip();
    let tokens = wip_derive_core::expand_model(&model);
    let file: syn::File = syn::parse2(tokens).expect("emitted code parses");
    let text = prettyplease::unparse(&file);
    for f in ["fn mass_matrix_with", "fn nonlinear_effects_with", "fn coriolis_matrix_with"] {
        assert!(text.contains(f), "the emitted impl has no `{f}`");
    }
}
