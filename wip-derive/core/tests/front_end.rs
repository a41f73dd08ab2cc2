//! In-process tests of stages 0–2 and 7: inputs built with `parse_quote!`, exact error counts and
//! messages (the spans are checked by the trybuild cases in `tests/ui`).

use proc_macro2::TokenStream;
use quote::quote;
use syn::{parse_quote, DeriveInput};
use wip_derive_core::check::from_derive_input;
use wip_derive_core::model::{ElementaryKind, Expr, Inertia, Model, ScalarType};
use wip_derive_core::sym::rational::Rational;

/// The messages for `input`, in order; empty when it is accepted.
fn errors(input: &DeriveInput) -> Vec<String> {
    match from_derive_input(input) {
        Ok(_) => Vec::new(),
        Err(errors) => errors.iter().map(ToString::to_string).collect(),
    }
}

fn model(input: &DeriveInput) -> Model {
    match from_derive_input(input) {
        Ok(model) => model,
        Err(errors) => panic!(
            "unexpected errors: {:#?}",
            errors.iter().map(ToString::to_string).collect::<Vec<_>>()
        ),
    }
}

/// The planar WIP's struct with the given attributes.
fn wip(attrs: TokenStream) -> DeriveInput {
    parse_quote! {
        #attrs
        pub struct PlanarWip {
            pub m_p: f64, pub m_w: f64, pub i_w: f64, pub r: f64, pub m: f64,
            pub l: f64, pub i_xx: f64, pub i_m: f64, pub i_zz: f64, pub g: f64,
        }
    }
}

fn model_attr() -> TokenStream {
    quote!(#[model(coordinates(x, alpha), gravity = [0, 0, -g])])
}

fn platform() -> TokenStream {
    quote!(#[body(name = platform, frame = [trans_x(x)], mass = m_p)])
}

/// The planar WIP with one `#[body]` replaced by `pendulum`.
fn wip_with_pendulum(pendulum: TokenStream) -> DeriveInput {
    let (m, p) = (model_attr(), platform());
    wip(quote!(#m #p #pendulum))
}

/// The planar WIP with `frame` and the rest of the pendulum's keys replaced.
fn pendulum(keys: TokenStream) -> DeriveInput {
    wip_with_pendulum(quote!(#[body(name = pendulum, parent = platform, #keys)]))
}

fn n(v: i128) -> Expr {
    Expr::Number(Rational::int(v))
}

fn b(e: Expr) -> Box<Expr> {
    Box::new(e)
}

#[test]
fn valid_model_is_checked_and_ordered_parents_first() {
    // Written child first: the pendulum hangs from the platform, declared last.
    let input = wip(quote! {
        #[model(coordinates(x, alpha), gravity = [0, 0, -g])]
        #[body(name = pendulum, parent = platform, frame = [rot_y(alpha)], mass = m, com = [0, 0, l],
               inertia = diag(i_xx, i_m, i_zz))]
        #[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
        #[body(name = platform, frame = [trans_x(x)], mass = m_p)]
    });
    let model = model(&input);
    assert_eq!(model.ident, "PlanarWip");
    assert_eq!(model.parameters.len(), 10);
    assert!(model.parameters.iter().all(|p| p.ty == ScalarType::F64));
    assert_eq!(model.parameters[3].ident, "r");
    let coordinates: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    assert_eq!(coordinates, ["x", "alpha"]);
    assert_eq!(model.gravity, [n(0), n(0), Expr::Neg(b(Expr::Parameter(9)))]);

    let names: Vec<String> = model.links.iter().map(|l| l.name.to_string()).collect();
    assert_eq!(names, ["wheels", "platform", "pendulum"]);
    let parents: Vec<Option<usize>> = model.links.iter().map(|l| l.parent).collect();
    assert_eq!(parents, [None, None, Some(1)]);

    let wheels = &model.links[0];
    assert_eq!(wheels.frame.len(), 2);
    assert_eq!((wheels.frame[0].kind, wheels.frame[0].axis), (ElementaryKind::Translation, 0));
    assert_eq!(wheels.frame[0].argument, Expr::Coordinate(0));
    assert_eq!((wheels.frame[1].kind, wheels.frame[1].axis), (ElementaryKind::Rotation, 1));
    assert_eq!(wheels.frame[1].argument, Expr::Div(b(Expr::Coordinate(0)), b(Expr::Parameter(3))));
    let Inertia::Rigid { mass, com, tensor } = &wheels.inertia else { panic!("wheels: not rigid") };
    assert_eq!(*mass, Expr::Mul(b(n(2)), b(Expr::Parameter(1))));
    assert_eq!(*com, [n(0), n(0), n(0)]);
    let two_i_w = Expr::Mul(b(n(2)), b(Expr::Parameter(2)));
    assert_eq!(*tensor, [[n(0), n(0), n(0)], [n(0), two_i_w, n(0)], [n(0), n(0), n(0)]]);

    // Defaults: no `com` and no `inertia` mean zeros.
    let Inertia::Rigid { mass, com, tensor } = &model.links[1].inertia else {
        panic!("platform: not rigid")
    };
    assert_eq!(*mass, Expr::Parameter(0));
    assert_eq!(*com, [n(0), n(0), n(0)]);
    assert!(tensor.iter().flatten().all(|e| *e == n(0)));

    let pendulum = &model.links[2];
    assert_eq!(pendulum.frame[0].argument, Expr::Coordinate(1));
    let Inertia::Rigid { com, tensor, .. } = &pendulum.inertia else {
        panic!("pendulum: not rigid")
    };
    assert_eq!(*com, [n(0), n(0), Expr::Parameter(5)]);
    assert_eq!(tensor[0][0], Expr::Parameter(6));
    assert_eq!(tensor[1][1], Expr::Parameter(7));
    assert_eq!(tensor[2][2], Expr::Parameter(8));
    assert_eq!(tensor[0][1], n(0));
}

#[test]
fn expressions_are_lowered_exactly() {
    let input: DeriveInput = parse_quote! {
        #[model(coordinates(q), gravity = [0, 0, -9.81])]
        #[body(name = a, frame = [rot_z(q / 2 + pi / 4), trans_x(-(l * q).powi(2) + 1e-3)], mass = m / l.powi(-2),
               com = [0.5, 0, 0], inertia = [[1, -0.25, 0], [-0.25, 2, 0], [0, 0, 3]])]
        struct Arm { m: f32, l: f32 }
    };
    let model = model(&input);
    assert_eq!(model.parameters[0].ty, ScalarType::F32);
    let g = Rational::new(-981, 100).unwrap();
    assert_eq!(model.gravity[2].as_constant(), Some(g));
    assert_eq!(model.gravity[2], Expr::Neg(b(Expr::Number(Rational::new(981, 100).unwrap()))));
    let q = || b(Expr::Coordinate(0));
    let rot = Expr::Add(b(Expr::Div(q(), b(n(2)))), b(Expr::Div(b(Expr::Pi), b(n(4)))));
    assert_eq!(model.links[0].frame[0].argument, rot);
    let trans = Expr::Add(
        b(Expr::Neg(b(Expr::Pow(b(Expr::Mul(b(Expr::Parameter(1)), q())), 2)))),
        b(Expr::Number(Rational::new(1, 1000).unwrap())),
    );
    assert_eq!(model.links[0].frame[1].argument, trans);
    let Inertia::Rigid { mass, com, tensor } = &model.links[0].inertia else { panic!("not rigid") };
    assert_eq!(*mass, Expr::Div(b(Expr::Parameter(0)), b(Expr::Pow(b(Expr::Parameter(1)), -2))));
    assert_eq!(com[0], Expr::Number(Rational::new(1, 2).unwrap()));
    assert_eq!(tensor[0][1], Expr::Neg(b(Expr::Number(Rational::new(1, 4).unwrap()))));
    assert_eq!(tensor[1][0], tensor[0][1]);
}

#[test]
fn pseudo_inertia_is_kept_as_written() {
    let input = pendulum(quote!(
        frame = [rot_y(alpha)],
        pseudo_inertia = [[i_xx, 0, 0, 0], [0, i_zz, 0, 0], [0, 0, 1, 0.5], [0, 0, 0.5, 1]]
    ));
    let model = model(&input);
    let Inertia::Pseudo(j) = &model.links[1].inertia else { panic!("not pseudo") };
    assert_eq!(j[0][0], Expr::Parameter(6));
    assert_eq!(j[2][3], Expr::Number(Rational::new(1, 2).unwrap()));
}

#[test]
fn several_independent_mistakes_are_reported_together() {
    let input: DeriveInput = parse_quote! {
        #[model(coordinates(x, alpha, y), gravity = [0, 0, -g])]
        #[body(name = platform, frame = [trans_x(x)], mass = m_q)]
        #[body(name = wheels, frame = [trans_x(x), rot_y(x / (r + l))], mass = 2 * m_w, colour = red)]
        #[body(name = pendulum, parent = platfrom, frame = [rot_y(alpha)], com = [0, 0, l ^ 2])]
        #[body(name = tip, parent = pendulum, frame = [trans_z(l)], mass = -1, inertia = diag(1, 1, 3))]
        pub struct PlanarWip { pub m_p: f64, pub m_w: f64, pub r: f64, pub l: f64, pub g: i32 }
    };
    assert_eq!(
        errors(&input),
        [
            "the type of parameter `g` must be `f64` or `f32`: every field is a physical parameter, a single number",
            "unknown key `colour` in `#[body(...)]`: expected `name`, `parent`, `frame`, `mass`, `com`, `inertia` \
             or `pseudo_inertia`",
            "`^` is not a power in Rust: write `l.powi(2)`",
            "link `pendulum` is missing its mass: add `mass = ...` (`mass = 0` for a massless frame)",
            "unknown parent link `platfrom`, did you mean `platform`?",
            "unknown parameter `m_q`, did you mean `m_p` or `m_w`? Otherwise add a field `m_q: f64` to the struct \
             (this value is a constant, so it cannot be a coordinate)",
            "cannot divide by `(r + l)`, a sum: a divisor must be a product of numbers, parameters and `pi`; add \
             a parameter field for `r + l` and use it instead",
            "link `tip` has negative mass `-1`: a mass must be ≥ 0 (`mass = 0` for a massless frame)",
            "inertia `diag(1, 1, 3)` of link `tip` violates the triangle inequality: I_zz ≤ I_xx + I_yy must hold \
             (here 3 > 1 + 1)",
            "coordinate `y` does not move any link, so the mass matrix would be singular: use it in a `frame = \
             [...]` or remove it",
        ]
    );
}

/// Inputs with one mistake each and the one message they give.
#[test]
fn each_mistake_gives_one_message() {
    let cases: Vec<(DeriveInput, &str)> = vec![
        // Expressions.
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m_q)),
            "unknown parameter `m_q`, did you mean `m_p` or `m_w`? Otherwise add a field `m_q: f64` to the struct \
             (this value is a constant, so it cannot be a coordinate)",
        ),
        (
            pendulum(quote!(frame = [rot_y(theta)], mass = m)),
            "unknown parameter or coordinate `theta`: declare it (add `theta` to `coordinates(...)` if it is a \
             generalized coordinate, or a field `theta: f64` if it is a parameter) or use one of `m_p`, `m_w`, `i_w`, `r`, `m`, `l`, `i_xx`, `i_m`, `i_zz`, `g`, \
             `x`, `alpha` or `pi`",
        ),
        (pendulum(quote!(frame = [rot_y(alpha)], mass = m * l ^ 2)), "`^` is not a power in Rust: write `m * l.powi(2)`"),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = (m + m_p) ^ 2)),
            "`^` is not a power in Rust: write `(m + m_p).powi(2)`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m ^ 0.5)),
            "`^` is not a power in Rust, and only integer powers are supported: write `m.powi(n)` with an integer \
             literal `n`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m % 2)),
            "`%` (remainder) is not supported: expressions may use numbers, parameters, coordinates, `pi`, `+`, \
             `-`, `*`, `/`, parentheses and `.powi(n)`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha), trans_x(l * sin(alpha))], mass = m)),
            "trigonometric functions come from the frame: use `rot_x(...)`, `rot_y(...)` or `rot_z(...)` in \
             `frame = [...]` instead of `sin(alpha)`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha), trans_x(alpha.cos())], mass = m)),
            "trigonometric functions come from the frame: use `rot_x(...)`, `rot_y(...)` or `rot_z(...)` in \
             `frame = [...]` instead of `alpha.cos()`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m.sqrt())),
            "method `sqrt` is not supported, only `.powi(n)` is: add a parameter field for `m.sqrt()` and use it \
             instead",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = sqrt(m))),
            "function calls are not supported: add a parameter field for `sqrt(m)` and use it instead",
        ),
        (pendulum(quote!(frame = [rot_y(alpha)], mass = m.powf(2.0))), "write `m.powi(2)`: powers are written with `powi`"),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m.powi(k))),
            "the exponent of `powi` must be an integer literal, like `m.powi(2)`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m as f64)),
            "casts are not supported: write `m` alone, numbers and parameters already have the scalar type",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = self.m)),
            "write `m` instead of `self.m`: parameters are named without `self.`",
        ),
        (pendulum(quote!(frame = [rot_y(alpha * std::f64::consts::PI)], mass = m)), "write `pi` instead of `std::f64::consts::PI`"),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = "m")),
            "expected a number or a name, found the string \"m\": write `m` without quotes",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = 1e400)),
            "number `1e400` has too many digits to be represented exactly: round it",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = diag(rot_y(alpha), 0, 0))),
            "`rot_y(alpha)` is a transform: write it in `frame = [...]`, not inside an expression",
        ),
        // Divisors.
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m / (r + l))),
            "cannot divide by `(r + l)`, a sum: a divisor must be a product of numbers, parameters and `pi`; add a \
             parameter field for `r + l` and use it instead",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m / (2 * (r - l)))),
            "cannot divide by `(2 * (r - l))`, which contains the sum `r - l`: a divisor must be a product of \
             numbers, parameters and `pi`; add a parameter field for `r - l` and use it instead",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha), trans_z(l / x)], mass = m)),
            "cannot divide by `x`, which depends on the coordinate `x`: a divisor must be a product of numbers, \
             parameters and `pi`",
        ),
        (pendulum(quote!(frame = [rot_y(alpha)], mass = m / (0 * r))), "cannot divide by `(0 * r)`, which is zero"),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = (r + l).powi(-2))),
            "cannot raise `(r + l)` to the negative power -2, a sum: the base of a negative power must be a product \
             of numbers, parameters and `pi`; add a parameter field for `r + l` and use it instead",
        ),
        // Rotations and constants.
        (
            pendulum(quote!(frame = [rot_y(x / r + alpha * alpha)], mass = m)),
            "the angle of `rot_y` must be affine in the coordinates, like `x / r + alpha`, but `alpha * alpha` has \
             degree 2 in them: a rotation angle may only add coordinates multiplied by constants",
        ),
        (
            pendulum(quote!(frame = [rot_x(2 * alpha.powi(2))], mass = m)),
            "the angle of `rot_x` must be affine in the coordinates, like `x / r + alpha`, but `alpha.powi(2)` has \
             degree 2 in them: a rotation angle may only add coordinates multiplied by constants",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, com = [0, 0, l * alpha])),
            "the centre of mass of link `pendulum` must not depend on the coordinate `alpha`: mass, centre of mass \
             and inertia are constants of the link frame",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m * x)),
            "the mass of link `pendulum` must not depend on the coordinate `x`: mass, centre of mass and inertia \
             are constants of the link frame",
        ),
        // Links.
        (
            wip_with_pendulum(quote!(#[body(name = platform, frame = [rot_y(alpha)], mass = m)])),
            "link `platform` is declared twice: give each `#[body(...)]` a different `name`",
        ),
        (
            wip_with_pendulum(quote!(#[body(name = pendulum, parent = base, frame = [rot_y(alpha)], mass = m)])),
            "unknown parent link `base`: the links are `pendulum` and `platform`; remove `parent` to attach the \
             link to the base frame",
        ),
        (
            wip_with_pendulum(quote!(#[body(name = pendulum, parent = pendulum, frame = [rot_y(alpha)], mass = m)])),
            "link `pendulum` is its own parent: remove `parent = pendulum` or name another link",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], com = [0, 0, l])),
            "link `pendulum` is missing its mass: add `mass = ...` (`mass = 0` for a massless frame)",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, pseudo_inertia = [[0; 4]; 4])),
            "`pseudo_inertia` already gives the mass, centre of mass and inertia of link `pendulum`: remove `mass` \
             or remove `pseudo_inertia`",
        ),
        (
            wip_with_pendulum(quote!(#[body(parent = platform, frame = [rot_y(alpha)], mass = m)])),
            "`#[body(...)]` needs `name = ...`: name the link, like `name = pendulum`",
        ),
        (
            wip_with_pendulum(quote!(#[body(name = "pendulum", parent = platform, frame = [rot_y(alpha)], mass = m)])),
            "write `name = pendulum`, a link name without quotes",
        ),
        (
            pendulum(quote!(mass = m, com = [0, 0, l])),
            "link `pendulum` needs `frame = [...]`: list the transforms from its parent's frame, like `frame = \
             [rot_y(alpha)]` (`frame = []` for a link fixed to its parent)",
        ),
        (pendulum(quote!(frame = [rot_w(alpha)], mass = m)), "unknown transform `rot_w`, did you mean `rot_x`, `rot_y` or `rot_z`?"),
        (
            pendulum(quote!(frame = [spin(alpha)], mass = m)),
            "unknown transform `spin`: expected `rot_x`, `rot_y`, `rot_z`, `trans_x`, `trans_y` or `trans_z`",
        ),
        (pendulum(quote!(frame = [rot_y(alpha, x)], mass = m)), "`rot_y` takes one argument, the angle, like `rot_y(q)`"),
        (
            pendulum(quote!(frame = rot_y(alpha), mass = m)),
            "expected a list of transforms in brackets, like `frame = [trans_x(x), rot_y(alpha)]`",
        ),
        (pendulum(quote!(frame = [rot_y(alpha)], mas = m)), "unknown key `mas` in `#[body(...)]`, did you mean `mass`?"),
        (pendulum(quote!(frame = [rot_y(alpha)], mass = m, mass = m)), "`mass` is given twice in `#[body(...)]`: remove one"),
        (pendulum(quote!(frame = [rot_y(alpha)], mass(m))), "expected `mass = m`"),
        (pendulum(quote!(frame = [rot_y(alpha)], mass = m, com = [0, l])), "`com` needs 3 entries, like `com = [0, 0, l]`, found 2"),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = diag(1, 2))),
            "`diag` needs the 3 principal moments, like `diag(i_xx, i_yy, i_zz)`, found 2",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = i_m)),
            "expected `inertia = diag(i_xx, i_yy, i_zz)` or `inertia = [[i_xx, i_xy, i_xz], [i_xy, i_yy, i_yz], \
             [i_xz, i_yz, i_zz]]`",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = [[1, 0, 0], [0, 1], [0, 0, 1]])),
            "row 2 of `inertia` needs 3 entries, found 2",
        ),
        // Inertia values.
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = -2 * 3)),
            "link `pendulum` has negative mass `-2 * 3`: a mass must be ≥ 0 (`mass = 0` for a massless frame)",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = [[i_xx, i_m, 0], [-i_m, i_xx, 0], [0, 0, i_zz]])),
            "inertia tensor of link `pendulum` is not symmetric: I_xy (row 1, column 2) is `i_m` but I_yx (row 2, \
             column 1) is `-i_m`; write the same expression in both",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = diag(5, 1, 3))),
            "inertia `diag(5, 1, 3)` of link `pendulum` violates the triangle inequality: I_xx ≤ I_yy + I_zz must \
             hold (here 5 > 1 + 3)",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = diag(i_xx, -1, 0))),
            "moment of inertia I_yy of link `pendulum` is negative (`-1`): moments of inertia must be ≥ 0",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], mass = m, inertia = [[1, 1, 0], [1, 1, 0], [0, 0, 1]])),
            "inertia tensor of link `pendulum` is not physically possible: its products of inertia are too large \
             for its moments (`tr(I)/2·E − I` must be positive semidefinite, but its principal minor of rows 1 and \
             2 is -3/4)",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], pseudo_inertia = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, l], [0, 0, 0, m]])),
            "pseudo-inertia of link `pendulum` is not symmetric: row 3, column 4 is `l` but row 4, column 3 is \
             `0`; write the same expression in both",
        ),
        (
            pendulum(quote!(frame = [rot_y(alpha)], pseudo_inertia = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, -1]])),
            "pseudo-inertia of link `pendulum` is not positive semidefinite, so no rigid body has it: its \
             principal minor of rows 4 is -1, and every principal minor must be ≥ 0",
        ),
        // `#[model]` and the struct.
        (
            wip(quote!(#[model(coordinates(x, alpha, x), gravity = [0, 0, -g])] #[body(name = a, frame = [trans_x(x), rot_y(alpha)], mass = m)])),
            "coordinate `x` is listed twice in `coordinates(...)`: remove one",
        ),
        (
            wip(quote!(#[model(coordinates(x, l), gravity = [0, 0, -g])] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "coordinate `l` has the same name as the parameter field `l`: rename one of them",
        ),
        (
            wip(quote!(#[model(coordinates(x, pi), gravity = [0, 0, -g])] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "a coordinate cannot be named `pi`, which always means π in expressions: rename it",
        ),
        (
            wip(quote!(#[model(coordinates(), gravity = [0, 0, -g])] #[body(name = a, frame = [], mass = m)])),
            "`coordinates()` is empty: list at least one generalized coordinate, like `coordinates(x)`",
        ),
        (
            wip(quote!(#[model(coordinates = [x], gravity = [0, 0, -g])] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "expected `coordinates(x)`, the names in parentheses",
        ),
        (
            wip(quote!(#[model(coordinates(x), gravity = [0, 0, -g * x])] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "gravity must not depend on the coordinate `x`: it is a constant vector in the base frame",
        ),
        (
            wip(quote!(#[model(coordinates(x))] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "`#[model(...)]` needs `gravity = [...]`: write `gravity = [0, 0, -g]` with a parameter `g`, or \
             `gravity = [0, 0, 0]` for none",
        ),
        (
            wip(quote!(#[model(gravity = [0, 0, -g])] #[body(name = a, frame = [], mass = m)])),
            "`#[model(...)]` needs `coordinates(...)`: list the generalized coordinates, like `coordinates(x, alpha)`",
        ),
        (
            wip(quote!(#[model(coordinates(x), gravty = [0, 0, -g])] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "unknown key `gravty` in `#[model(...)]`, did you mean `gravity`?",
        ),
        (
            wip(quote!(#[model(coordinates(x))] #[model(gravity = [0, 0, -g], coordinates(x))] #[body(name = a, frame = [trans_x(x)], mass = m)])),
            "`coordinates` is given twice in `#[model(...)]`: remove one",
        ),
        (
            wip(quote!(#[body(name = a, frame = [trans_x(l)], mass = m)])),
            "`PlanarWip` is missing `#[model(coordinates(...), gravity = [...])]`: it lists the generalized \
             coordinates and the gravity vector",
        ),
        (
            wip(quote!(#[model(coordinates(x), gravity = [0, 0, -g])])),
            "`PlanarWip` has no `#[body(...)]`: add one per rigid link, like `#[body(name = cart, frame = \
             [trans_x(x)], mass = m)]`",
        ),
        (
            parse_quote! {
                #[model(coordinates(x), gravity = [0, 0, 0])] #[body(name = a, frame = [trans_x(x)], mass = m)]
                struct S { m: Vec<f64> }
            },
            "the type of parameter `m` must be `f64` or `f32`: every field is a physical parameter, a single number",
        ),
        (
            parse_quote! {
                #[model(coordinates(x), gravity = [0, 0, 0])] #[body(name = a, frame = [trans_x(x)], mass = pi)]
                struct S { pi: f64 }
            },
            "a parameter cannot be named `pi`, which always means π in expressions: rename the field",
        ),
        (
            parse_quote! {
                #[model(coordinates(x), gravity = [0, 0, 0])] #[body(name = a, frame = [trans_x(x)], mass = m)]
                struct S<const N: usize> { m: f64 }
            },
            "`#[derive(Model)]` does not support generic parameters or lifetimes: remove them, parameters are `f64` \
             or `f32` fields and the generated functions are generic over the scalar",
        ),
        (
            parse_quote! {
                #[model(coordinates(x), gravity = [0, 0, 0])] #[body(name = a, frame = [trans_x(x)], mass = m)]
                struct S { m: f64, #[body(name = b)] n: f64 }
            },
            "`#[body(...)]` goes on the struct, not on a field",
        ),
        (parse_quote! { enum E { A } }, "`#[derive(Model)]` works on a struct whose fields are the physical parameters, not on an enum"),
        (
            parse_quote! { union U { a: f64 } },
            "`#[derive(Model)]` works on a struct whose fields are the physical parameters, not on a union",
        ),
        (
            parse_quote! { struct T(f64); },
            "`#[derive(Model)]` needs named fields, one per physical parameter: write `struct T { m: f64, .. }`",
        ),
    ];
    let mut failures = Vec::new();
    for (i, (input, want)) in cases.iter().enumerate() {
        let got = errors(input);
        if got != [*want] {
            failures.push(format!("case {i}: want [{want:?}]\n          got {got:#?}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_bad_value_gives_no_follow_up_errors() {
    // An unsupported mass is not also "missing" or "depending on a coordinate"; a coordinate used
    // only in a malformed frame is not also "unused"; unknown names inside it are still reported.
    let input = pendulum(quote!(frame = [rot_y(alpha), trans_x(sin(alpha * m_q))], mass = cos(x)));
    assert_eq!(
        errors(&input),
        [
            "trigonometric functions come from the frame: use `rot_x(...)`, `rot_y(...)` or `rot_z(...)` in \
             `frame = [...]` instead of `sin(alpha * m_q)`",
            "trigonometric functions come from the frame: use `rot_x(...)`, `rot_y(...)` or `rot_z(...)` in \
             `frame = [...]` instead of `cos(x)`",
            "unknown parameter or coordinate `m_q`, did you mean `m_p` or `m_w`? Otherwise declare it: add `m_q` \
             to `coordinates(...)` if it is a generalized coordinate, or a field `m_q: f64` if it is a parameter",
        ]
    );
    // A misspelt key suggested as `mass` does not also report the mass missing.
    assert_eq!(errors(&pendulum(quote!(frame = [rot_y(alpha)], mas = m))).len(), 1);
    // A `#[model]` that is not a list is one error, not also missing keys or unknown coordinates.
    let input = wip(quote! {
        #[model]
        #[body(name = a, frame = [trans_x(x)], mass = m)]
    });
    assert_eq!(
        errors(&input),
        ["expected `#[model(coordinates(x, alpha), gravity = [0, 0, -g])]`"]
    );
    // A three-link cycle is one error, at the first link written.
    let input = wip(quote! {
        #[model(coordinates(x), gravity = [0, 0, -g])]
        #[body(name = a, parent = c, frame = [trans_x(x)], mass = m)]
        #[body(name = b, parent = a, frame = [], mass = m)]
        #[body(name = c, parent = b, frame = [], mass = m)]
        #[body(name = d, parent = c, frame = [], mass = m)]
    });
    assert_eq!(
        errors(&input),
        ["links `a` → `c` → `b` → `a` form a cycle of parents (each arrow points to the parent): one of them must \
          hang from the base frame, so remove one `parent = ...`"]
    );
}

#[test]
fn physically_possible_literal_inertias_are_accepted() {
    let accepted = [
        quote!(mass = 1, inertia = diag(1, 1, 2)),
        quote!(mass = 0, inertia = diag(0, 0, 0)),
        quote!(mass = 1, inertia = [[2, -0.5, 0], [-0.5, 2, 0], [0, 0, 3]]),
        quote!(mass = m, inertia = [[i_xx, 0, -i_m], [0, 7, 0], [-i_m, 0, i_zz]]),
        quote!(pseudo_inertia = [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0.5, 0, 0, 1]]),
        quote!(pseudo_inertia = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]),
    ];
    for keys in accepted {
        let input = pendulum(quote!(frame = [rot_y(alpha)], #keys));
        assert_eq!(errors(&input), Vec::<String>::new(), "{keys}");
    }
}

#[test]
fn fallback_emits_one_compile_error_per_error() {
    let input = pendulum(quote!(frame = [roty(alpha)], mass = m_q));
    let Err(errors) = from_derive_input(&input) else { panic!("accepted") };
    assert_eq!(errors.len(), 2);
    let tokens = wip_derive_core::fallback::expand(errors).to_string();
    assert_eq!(tokens.matches("compile_error").count(), 2, "{tokens}");
}

#[test]
#[should_panic(expected = "Ctxt dropped without calling check()")]
fn unchecked_ctxt_panics() {
    let cx = wip_derive_core::ctxt::Ctxt::new();
    cx.error_at(proc_macro2::Span::call_site(), "lost");
}

/// On error, the derive emits stub impls next to the `compile_error!`s, with the sizes as
/// written, so the model's uses add no errors of their own (`tests/ui/cases/model/error_then_used.rs`
/// shows the effect).
#[test]
fn fallback_stubs_have_the_sizes_written() {
    let input = pendulum(quote!(frame = [roty(alpha)], mass = m_q));
    let Err((errors, shape)) = wip_derive_core::check::check_derive_input(&input) else {
        panic!("accepted")
    };
    assert_eq!(errors.len(), 2);
    assert_eq!(shape.coordinates, Some(2));
    assert_eq!((shape.inputs, shape.constrained, shape.velocities), (0, false, None));
    assert_eq!(shape.parameters.len(), 10);
    let tokens = wip_derive_core::expand(&input).to_string();
    assert_eq!(tokens.matches("compile_error").count(), 2, "{tokens}");
    for item in ["Model < 2 > for PlanarWip", "Parameters for PlanarWip", "Regressor < 2 ,"] {
        assert!(tokens.contains(item), "{item} in {tokens}");
    }
    assert!(!tokens.contains("Constrained"), "{tokens}");
    // Without a readable `coordinates(...)`, n is left to each use.
    let input = wip(quote! {
        #[model(coordinats(x, alpha), gravity = [0, 0, -g])]
        #[body(name = a, frame = [trans_x(x)], mass = m)]
    });
    let tokens = wip_derive_core::expand(&input).to_string();
    assert!(tokens.contains("impl < const __WIP_N : usize > :: wip_runtime :: Model < __WIP_N >"));
}

#[test]
fn a_motor_reacts_on_another_body() {
    let input = wip(quote! {
        #[model(coordinates(x, alpha), gravity = [0, 0, -g])]
        #[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = m_w)]
        #[body(name = pendulum, frame = [trans_x(x), rot_y(alpha)], mass = m, com = [0, 0, l])]
        #[input(name = tau, torque = [0, 1, 0], body = wheels, reaction = wheels)]
    });
    assert_eq!(
        errors(&input),
        ["the reaction of input `tau` is on `wheels`, the body it drives, so the torque cancels itself: name \
          the body the motor is mounted on (`reaction = chassis`), or remove `reaction` for a torque from \
          outside the robot"]
    );
}

#[test]
fn literals_that_are_not_numbers_say_what_to_write() {
    for (value, message) in [
        (quote!("0.5"), "expected a number or a name, found the string \"0.5\": write `0.5` without quotes"),
        (quote!("a b"), "expected a number or a name, found the string \"a b\": write the value without quotes, like `0.5` or `m`"),
        (quote!(true), "expected a number or a name, found `true`: write a number, like `1` or `0`"),
        (quote!('m'), "expected a number or a name, found `'m'`: write a number, like `0.5`, or a name, like `m`"),
    ] {
        let input = pendulum(quote!(frame = [rot_y(alpha)], mass = #value));
        assert_eq!(errors(&input), [message]);
    }
}

/// A mistake found only by the symbolic stage (here an input that does no work) gets the stubs
/// too, with the checked model's sizes.
#[test]
fn fallback_stubs_follow_a_derivation_error() {
    let input = wip(quote! {
        #[model(coordinates(x, alpha), gravity = [0, 0, -g])]
        #[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = m_w)]
        #[body(name = pendulum, frame = [trans_x(x), rot_y(alpha)], mass = m, com = [0, 0, l])]
        #[input(name = tau, torque = [0, 0, 1], body = wheels, reaction = pendulum)]
    });
    let tokens = wip_derive_core::expand(&input).to_string();
    assert_eq!(tokens.matches("compile_error").count(), 1, "{tokens}");
    assert!(tokens.contains("input `tau` does no work"), "{tokens}");
    for item in ["Model < 2 > for PlanarWip", "Actuated < 2 , 1 > for PlanarWip"] {
        assert!(tokens.contains(item), "{item} in {tokens}");
    }
}
