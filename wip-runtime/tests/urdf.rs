//! The run-time URDF loader (`wip_runtime::urdf`) against independent references:
//!
//! - Pinocchio 4.1 on the vendored robots (`tests/data/urdf/`, vectors written by
//!   `scripts/pinocchio/urdf_vectors.py` in our coordinate order): M, C q̇ + G, G and
//!   τ = M q̈ + C q̇ + G at 3 states each, relative difference ≤ 1e-12 of the reference's max-abs;
//! - closed forms of small hand-written URDFs (pendulum, free body, planar joint), to 1e-13
//!   relative;
//! - the same robot written two ways (fixed joint merged by hand, off-axis revolute axis rotated
//!   into z by the origin, mimic joint substituted by hand), to 1e-12 relative;
//! - structure: M symmetric (1e-15 relative) and positive definite (Cholesky), inverse dynamics
//!   = M q̈ + nle (1e-12 relative), and C q̇ against finite differences of M (1e-7 relative,
//!   central differences with step 1e-6: truncation ~1e-12, rounding ~1e-10);
//! - every error case returns `Err` naming the line of the offending element.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Cholesky, DMatrix, DVector, Matrix3, Rotation3, Vector3};
use wip_runtime::urdf::{JointLimits, UrdfError, UrdfRobot};
use wip_runtime::ElementaryKind::{Rotation, Translation};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/urdf/");

/// `max |got − want| / max |want|` (`max |want|` taken as 1 when it is 0).
fn relative(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    assert_eq!(got.shape(), want.shape());
    let scale = if want.amax() == 0.0 { 1.0 } else { want.amax() };
    (got - want).amax() / scale
}

fn relative_v(got: &DVector<f64>, want: &DVector<f64>) -> f64 {
    relative(
        &DMatrix::from_column_slice(got.len(), 1, got.as_slice()),
        &DMatrix::from_column_slice(want.len(), 1, want.as_slice()),
    )
}

// ---------------------------------------------------------------------------------------------
// Pinocchio reference vectors.

struct State {
    q: DVector<f64>,
    qd: DVector<f64>,
    qdd: DVector<f64>,
    mass_matrix: DMatrix<f64>,
    nonlinear_effects: DVector<f64>,
    gravity: DVector<f64>,
    tau: DVector<f64>,
}

struct Reference {
    coordinates: Vec<String>,
    states: Vec<State>,
}

/// Reads `<robot>.pinocchio.txt` (format in its header).
fn read_reference(name: &str) -> Reference {
    let path = format!("{DATA}{name}.pinocchio.txt");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut coordinates = Vec::new();
    let mut rows: Vec<(String, usize, Vec<f64>)> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap();
        if key == "coordinates" {
            coordinates = words.map(str::to_string).collect();
            continue;
        }
        let state: usize = words.next().unwrap().parse().unwrap();
        let mut values: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
        if key == "M" {
            values.remove(0); // the row index; rows come in order
        }
        rows.push((key.to_string(), state, values));
    }
    let n = coordinates.len();
    let states = (0..=rows.iter().map(|r| r.1).max().unwrap())
        .map(|s| {
            let get = |key: &str| {
                let row = rows.iter().find(|r| r.0 == key && r.1 == s).unwrap();
                DVector::from_vec(row.2.clone())
            };
            let m: Vec<&Vec<f64>> =
                rows.iter().filter(|r| r.0 == "M" && r.1 == s).map(|r| &r.2).collect();
            assert_eq!(m.len(), n);
            State {
                q: get("q"),
                qd: get("qd"),
                qdd: get("qdd"),
                mass_matrix: DMatrix::from_fn(n, n, |i, j| m[i][j]),
                nonlinear_effects: get("nle"),
                gravity: get("gravity"),
                tau: get("tau"),
            }
        })
        .collect();
    Reference { coordinates, states }
}

/// The loader against Pinocchio on every state of `name`; returns the largest relative
/// differences (M, nle, G, τ).
fn check_against_pinocchio(name: &str, robot: &UrdfRobot) -> [f64; 4] {
    const TOLERANCE: f64 = 1e-12;
    let reference = read_reference(name);
    assert_eq!(robot.coordinates(), reference.coordinates.as_slice(), "{name}: coordinate order");
    let mut worst = [0.0_f64; 4];
    for (s, state) in reference.states.iter().enumerate() {
        let m = robot.mass_matrix(&state.q).unwrap();
        let nle = robot.nonlinear_effects(&state.q, &state.qd).unwrap();
        let g = robot.gravity(&state.q).unwrap();
        let tau = robot.inverse_dynamics(&state.q, &state.qd, &state.qdd).unwrap();
        let d = [
            relative(&m, &state.mass_matrix),
            relative_v(&nle, &state.nonlinear_effects),
            relative_v(&g, &state.gravity),
            relative_v(&tau, &state.tau),
        ];
        for (k, what) in ["M", "C qd + G", "G", "tau"].iter().enumerate() {
            assert!(
                d[k] <= TOLERANCE,
                "{name} state {s}: {what} differs from Pinocchio by {:e}",
                d[k]
            );
            worst[k] = worst[k].max(d[k]);
        }
        check_structure(name, robot, &state.q, &state.qd, &state.qdd);
    }
    eprintln!(
        "{name}: largest relative difference to Pinocchio: M {:.1e}, C qd + G {:.1e}, G {:.1e}, tau {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    worst
}

/// M symmetric positive definite; τ = M q̈ + nle; nle = C q̇ + G split consistently.
fn check_structure(
    name: &str,
    robot: &UrdfRobot,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    qdd: &DVector<f64>,
) {
    let m = robot.mass_matrix(q).unwrap();
    assert!(relative(&m.transpose(), &m) <= 1e-15, "{name}: M not symmetric");
    assert!(Cholesky::new(m.clone()).is_some(), "{name}: M not positive definite");
    let nle = robot.nonlinear_effects(q, qd).unwrap();
    let tau = robot.inverse_dynamics(q, qd, qdd).unwrap();
    assert!(relative_v(&(&m * qdd + &nle), &tau) <= 1e-12, "{name}: tau != M qdd + nle");
    let split = robot.coriolis_vector(q, qd).unwrap() + robot.gravity(q).unwrap();
    assert!(relative_v(&split, &nle) <= 1e-12, "{name}: C qd + G != nle");
}

fn vendored(name: &str) -> UrdfRobot {
    UrdfRobot::from_file(format!("{DATA}{name}.urdf")).unwrap()
}

#[test]
fn ur5_matches_pinocchio() {
    let robot = vendored("ur5_robot");
    assert_eq!(robot.dof(), 6);
    check_against_pinocchio("ur5_robot", &robot);
}

#[test]
fn panda_with_mimic_finger_matches_pinocchio() {
    // panda_finger_joint2 mimics panda_finger_joint1 (multiplier 1): 7 arm joints + 1 finger.
    let robot = vendored("panda");
    assert_eq!(robot.dof(), 8);
    check_against_pinocchio("panda", &robot);
}

#[test]
fn kinova_with_continuous_joints_matches_pinocchio() {
    let robot = vendored("kinova");
    let limits = robot.limits();
    assert_eq!(limits[0].lower, f64::NEG_INFINITY, "continuous joint 1 is unbounded");
    assert_eq!(limits[1].lower, 0.820304748437);
    check_against_pinocchio("kinova", &robot);
}

#[test]
fn solo_on_a_floating_base_matches_pinocchio() {
    // Pinocchio's root joint is the composite PX·PY·PZ·RZ·RY·RX: the same elementary joints.
    let robot = vendored("solo")
        .with_base(&[
            (Translation, 0, "base_x"),
            (Translation, 1, "base_y"),
            (Translation, 2, "base_z"),
            (Rotation, 2, "base_rz"),
            (Rotation, 1, "base_ry"),
            (Rotation, 0, "base_rx"),
        ])
        .unwrap();
    assert_eq!(robot.dof(), 14);
    check_against_pinocchio("solo", &robot);
}

// ---------------------------------------------------------------------------------------------
// Hand-written robots against closed forms.

fn robot(text: &str) -> UrdfRobot {
    UrdfRobot::from_str(text).unwrap_or_else(|e| panic!("{e}"))
}

fn v(values: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(values)
}

/// A deterministic state in [-1, 1)ⁿ, from the workspace's seeded generator.
fn state(n: usize, seed: u64) -> DVector<f64> {
    let mut rng = wip_rng::Rng::new(seed);
    DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0))
}

#[test]
fn pendulum_matches_closed_forms() {
    // Point-ish bob: m = 2 kg, COM at l = 0.7 m below the pivot on the link's −z, I_xx(COM) =
    // 0.01; swinging about x: M = I_xx + m l², G = m g l sin θ.
    let pendulum = robot(
        r#"<robot name="pendulum">
             <link name="base"/>
             <link name="bob">
               <inertial>
                 <origin xyz="0 0 -0.7"/>
                 <mass value="2"/>
                 <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/>
               </inertial>
             </link>
             <joint name="theta" type="revolute">
               <parent link="base"/> <child link="bob"/> <axis xyz="1 0 0"/>
               <limit lower="-1" upper="2" effort="5"/>
             </joint>
           </robot>"#,
    );
    let (m, l, g) = (2.0, 0.7, 9.81);
    for theta in [-2.0, -0.3, 0.0, 0.4, 1.9] {
        let q = v(&[theta]);
        let mass = pendulum.mass_matrix(&q).unwrap()[(0, 0)];
        assert!((mass - (0.01 + m * l * l)).abs() <= 1e-13 * mass);
        let gravity = pendulum.gravity(&q).unwrap()[0];
        assert!((gravity - m * g * l * f64::sin(theta)).abs() <= 1e-13 * m * g * l);
        // One coordinate: C(q, q̇) q̇ = ½ ∂M/∂q q̇² = 0 since M is constant.
        assert!(pendulum.coriolis_vector(&q, &v(&[1.3])).unwrap()[0].abs() <= 1e-13);
        let bob = pendulum.link_transform(&q, "bob").unwrap();
        assert!((bob[(1, 2)] + f64::sin(theta)).abs() <= 1e-15, "z axis turns towards −y");
    }
    // Gravity is settable: G scales with it.
    let moon = pendulum.clone().with_gravity(Vector3::new(0.0, 0.0, -1.62)).unwrap();
    let (q, theta) = (v(&[0.4]), 0.4_f64);
    let gravity = moon.gravity(&q).unwrap()[0];
    assert!((gravity - m * 1.62 * l * theta.sin()).abs() <= 1e-13 * m * 1.62 * l);
    assert_eq!(pendulum.name(), "pendulum");
    assert_eq!(
        pendulum.limits(),
        [JointLimits { lower: -1.0, upper: 2.0, effort: 5.0, velocity: f64::INFINITY }]
    );
}

/// The inertia of two bodies combined, about their joint COM in the frame of the first:
/// `(m, c, I_c)` each, the second at `(r, p)` in the first's frame.
fn combine(
    a: (f64, Vector3<f64>, Matrix3<f64>),
    b: (f64, Vector3<f64>, Matrix3<f64>),
    r: Matrix3<f64>,
    p: Vector3<f64>,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let cb = p + r * b.1;
    let mass = a.0 + b.0;
    let c = (a.1 * a.0 + cb * b.0) / mass;
    let shift =
        |m: f64, d: Vector3<f64>| (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
    let inertia = a.2 + shift(a.0, a.1 - c) + r * b.2 * r.transpose() + shift(b.0, cb - c);
    (mass, c, inertia)
}

fn inertial_xml(m: f64, c: Vector3<f64>, rpy: [f64; 3], i: Matrix3<f64>) -> String {
    format!(
        r#"<inertial><origin xyz="{:?} {:?} {:?}" rpy="{:?} {:?} {:?}"/><mass value="{m:?}"/>
           <inertia ixx="{:?}" ixy="{:?}" ixz="{:?}" iyy="{:?}" iyz="{:?}" izz="{:?}"/></inertial>"#,
        c.x,
        c.y,
        c.z,
        rpy[0],
        rpy[1],
        rpy[2],
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

/// Two revolute joints with `link1`, then `middle` (either a fixed joint to `link2`'s inertia or
/// nothing), then `link3`.
fn merge_robot(link1: &str, link2: &str) -> String {
    format!(
        r#"<robot name="merge">
             <link name="base"/>
             <link name="link1">{link1}</link>
             <link name="link2">{link2}</link>
             <link name="link3">
               <inertial><origin xyz="0.1 0 0.2"/><mass value="0.8"/>
                 <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.01"/></inertial>
             </link>
             <joint name="q1" type="revolute">
               <parent link="base"/><child link="link1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
             </joint>
             <joint name="weld" type="fixed">
               <parent link="link1"/><child link="link2"/>
               <origin xyz="0.4 -0.1 0.2" rpy="0.3 -0.5 1.1"/>
             </joint>
             <joint name="q2" type="revolute">
               <parent link="link2"/><child link="link3"/><origin xyz="0 0.2 0" rpy="0 0.4 0"/>
               <axis xyz="0 1 0"/>
             </joint>
           </robot>"#
    )
}

#[test]
fn fixed_child_is_merged_exactly() {
    let a = (
        1.5,
        Vector3::new(0.1, 0.05, -0.02),
        Matrix3::new(0.03, 0.001, 0.0, 0.001, 0.02, 0.002, 0.0, 0.002, 0.04),
    );
    let b_rpy = [0.2, 0.1, -0.3];
    let b_rot = Rotation3::from_euler_angles(b_rpy[0], b_rpy[1], b_rpy[2]).into_inner();
    let b_urdf = Matrix3::new(0.05, 0.0, 0.003, 0.0, 0.04, 0.0, 0.003, 0.0, 0.06);
    let b = (2.5, Vector3::new(-0.05, 0.1, 0.15), b_urdf);
    let welded = robot(&merge_robot(
        &inertial_xml(a.0, a.1, [0.0; 3], a.2),
        &inertial_xml(b.0, b.1, b_rpy, b_urdf),
    ));
    // By hand: link2's inertia moved into link1's frame through the weld origin, added to link1's.
    let weld_rot = Rotation3::from_euler_angles(0.3, -0.5, 1.1).into_inner();
    let (m, c, i) = combine(
        a,
        (b.0, b.1, b_rot * b.2 * b_rot.transpose()),
        weld_rot,
        Vector3::new(0.4, -0.1, 0.2),
    );
    let merged = robot(&merge_robot(&inertial_xml(m, c, [0.0; 3], i), ""));
    for seed in 0..3 {
        let (q, qd) = (state(2, seed), state(2, seed + 10));
        let rel = relative(&welded.mass_matrix(&q).unwrap(), &merged.mass_matrix(&q).unwrap());
        assert!(rel <= 1e-12, "M differs by {rel:e}");
        let rel = relative_v(
            &welded.nonlinear_effects(&q, &qd).unwrap(),
            &merged.nonlinear_effects(&q, &qd).unwrap(),
        );
        assert!(rel <= 1e-12, "C qd + G differs by {rel:e}");
        check_structure("merge", &welded, &q, &qd, &state(2, seed + 20));
    }
    assert_eq!(welded.links(), ["base", "link1", "link2", "link3"]);
    assert_eq!(welded.coordinates(), ["q1", "q2"]);
}

#[test]
fn off_axis_revolute_equals_axis_rotated_into_z() {
    // Axis (0, 0.6, 0.8) = Rx(α) e_z with α = −asin 0.6. The second robot turns its joint frame
    // by Rx(α) in the origin and uses the z axis; everything after the joint is then written in
    // a frame turned by Rx(α), so its inertial and the next origin are turned back by Rx(−α).
    let alpha = -f64::asin(0.6);
    let back = Rotation3::from_euler_angles(-alpha, 0.0, 0.0);
    let c = back * Vector3::new(0.1, 0.2, 0.3);
    let o = back * Vector3::new(0.3, 0.0, 0.1);
    let text = |origin_rpy: f64,
                axis: &str,
                com: Vector3<f64>,
                com_rpy: f64,
                next: Vector3<f64>,
                next_rpy: f64| {
        format!(
            r#"<robot name="tilt">
                 <link name="base"/>
                 <link name="arm">
                   <inertial><origin xyz="{:?} {:?} {:?}" rpy="{com_rpy:?} 0 0"/><mass value="1.2"/>
                     <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.04" iyz="0" izz="0.02"/></inertial>
                 </link>
                 <link name="hand">
                   <inertial><origin xyz="0 0 0.1"/><mass value="0.5"/>
                     <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
                 </link>
                 <joint name="tilt" type="revolute">
                   <parent link="base"/><child link="arm"/>
                   <origin xyz="0.1 0 0.2" rpy="{origin_rpy:?} 0 0"/><axis xyz="{axis}"/>
                 </joint>
                 <joint name="wrist" type="revolute">
                   <parent link="arm"/><child link="hand"/>
                   <origin xyz="{:?} {:?} {:?}" rpy="{next_rpy:?} 0 0"/><axis xyz="1 0 0"/>
                 </joint>
               </robot>"#,
            com.x, com.y, com.z, next.x, next.y, next.z
        )
    };
    let off_axis = robot(&text(
        0.0,
        "0 0.6 0.8",
        Vector3::new(0.1, 0.2, 0.3),
        0.0,
        Vector3::new(0.3, 0.0, 0.1),
        0.0,
    ));
    let turned = robot(&text(alpha, "0 0 1", c, -alpha, o, -alpha));
    for seed in 0..3 {
        let (q, qd) = (state(2, seed), state(2, seed + 10));
        let rel = relative(&off_axis.mass_matrix(&q).unwrap(), &turned.mass_matrix(&q).unwrap());
        assert!(rel <= 1e-12, "M differs by {rel:e}");
        let rel = relative_v(
            &off_axis.nonlinear_effects(&q, &qd).unwrap(),
            &turned.nonlinear_effects(&q, &qd).unwrap(),
        );
        assert!(rel <= 1e-12, "C qd + G differs by {rel:e}");
        // The hand's frame is the same frame in both.
        let hand = |r: &UrdfRobot| r.link_transform(&q, "hand").unwrap();
        let rel = (hand(&off_axis) - hand(&turned)).amax();
        assert!(rel <= 1e-14, "hand pose differs by {rel:e}");
        check_structure("tilt", &off_axis, &q, &qd, &state(2, seed + 20));
    }
}

#[test]
fn floating_joint_matches_free_body_closed_forms() {
    // A free body, COM at its origin, behind a joint frame turned by R0 and moved by p0. Closed
    // forms (nalgebra rotations, independent of the loader): the body sits at p0 + R0 (x, y, z)
    // with axes R0 Rz Ry Rx; M = diag(m 1₃, J'ᵀ R' I R'ᵀ J') with R' = Rz Ry Rx and
    // J' = [e_z, Rz e_y, Rz Ry e_x] (ω = J' (ṙz, ṙy, ṙx) in joint-frame axes); G = (m g R0ᵀ e_z, 0).
    let body = robot(
        r#"<robot name="free">
             <link name="world"/>
             <link name="body">
               <inertial><mass value="3"/>
                 <inertia ixx="0.3" ixy="0.01" ixz="-0.02" iyy="0.2" iyz="0.03" izz="0.25"/></inertial>
             </link>
             <joint name="free-flyer" type="floating">
               <parent link="world"/><child link="body"/><origin xyz="1 2 3" rpy="0.2 -0.4 0.9"/>
             </joint>
           </robot>"#,
    );
    assert_eq!(
        body.coordinates(),
        [
            "free_flyer_x",
            "free_flyer_y",
            "free_flyer_z",
            "free_flyer_rz",
            "free_flyer_ry",
            "free_flyer_rx"
        ]
    );
    let inertia = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25);
    let r0 = Rotation3::from_euler_angles(0.2, -0.4, 0.9);
    let p0 = Vector3::new(1.0, 2.0, 3.0);
    for seed in 0..3 {
        let q = state(6, seed);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), q[3]);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), q[4]);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), q[5]);
        let r = rz * ry * rx;
        let j = Matrix3::from_columns(&[Vector3::z(), rz * Vector3::y(), rz * ry * Vector3::x()]);
        let mut want = DMatrix::zeros(6, 6);
        want.view_mut((0, 0), (3, 3)).copy_from(&(Matrix3::identity() * 3.0));
        want.view_mut((3, 3), (3, 3))
            .copy_from(&(j.transpose() * r.matrix() * inertia * r.matrix().transpose() * j));
        let rel = relative(&body.mass_matrix(&q).unwrap(), &want);
        assert!(rel <= 1e-13, "M differs by {rel:e}");
        let mut g = DVector::zeros(6);
        g.rows_mut(0, 3).copy_from(&(r0.inverse() * Vector3::z() * 3.0 * 9.81));
        let rel = relative_v(&body.gravity(&q).unwrap(), &g);
        assert!(rel <= 1e-13, "G differs by {rel:e}");
        let pose = body.link_transform(&q, "body").unwrap();
        let position = p0 + r0 * Vector3::new(q[0], q[1], q[2]);
        let axes = r0 * r;
        assert!((pose.fixed_view::<3, 1>(0, 3) - position).amax() <= 1e-14);
        assert!((pose.fixed_view::<3, 3>(0, 0) - axes.matrix()).amax() <= 1e-14);
        check_coriolis_by_differences(&body, &q, &state(6, seed + 10));
    }
}

/// `C(q, q̇) q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q`, the Lagrangian identity, with central differences.
fn check_coriolis_by_differences(robot: &UrdfRobot, q: &DVector<f64>, qd: &DVector<f64>) {
    let h = 1e-6;
    let n = q.len();
    let m_at = |q: &DVector<f64>| robot.mass_matrix(q).unwrap();
    let mdot = (m_at(&(q + qd * h)) - m_at(&(q - qd * h))) / (2.0 * h);
    let mut want = &mdot * qd;
    for k in 0..n {
        let mut e = DVector::zeros(n);
        e[k] = h;
        let dm = (m_at(&(q + &e)) - m_at(&(q - &e))) / (2.0 * h);
        want[k] -= 0.5 * qd.dot(&(dm * qd));
    }
    let got = robot.coriolis_vector(q, qd).unwrap();
    let rel = relative_v(&got, &want);
    assert!(rel <= 1e-7, "C qd differs from finite differences of M by {rel:e}");
}

#[test]
fn planar_joint_moves_in_the_plane_normal_to_its_axis() {
    // Axis (1, 0, 0): θ = π/2, φ = 0, R_a = Ry(π/2) maps e_x to −e_z, e_y to e_y; the body sits
    // at (0, y, −x) and turns about x by rz.
    let sled = robot(
        r#"<robot name="sled">
             <link name="ground"/>
             <link name="sled"><inertial><origin xyz="0.1 0 0"/><mass value="2"/>
               <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
             <joint name="slide" type="planar">
               <parent link="ground"/><child link="sled"/><axis xyz="1 0 0"/>
             </joint>
           </robot>"#,
    );
    assert_eq!(sled.coordinates(), ["slide_x", "slide_y", "slide_rz"]);
    let q = v(&[0.3, -0.7, 0.5]);
    let pose = sled.link_transform(&q, "sled").unwrap();
    let want = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.5);
    assert!((pose.fixed_view::<3, 1>(0, 3) - Vector3::new(0.0, -0.7, -0.3)).amax() <= 1e-15);
    assert!((pose.fixed_view::<3, 3>(0, 0) - want.matrix()).amax() <= 1e-15);
    // Gravity pulls along −z = +x coordinate: G_x = −m g; the COM on the x axis does not move in
    // height as rz turns, so G_rz = 0; M_xx = M_yy = m, M_rz = I_xx + m · 0 (COM on the axis).
    let g = sled.gravity(&q).unwrap();
    assert!((g - v(&[-2.0 * 9.81, 0.0, 0.0])).amax() <= 1e-13);
    let m = sled.mass_matrix(&q).unwrap();
    assert!((m[(0, 0)] - 2.0).abs() <= 1e-15 && (m[(1, 1)] - 2.0).abs() <= 1e-15);
    assert!((m[(2, 2)] - 0.1).abs() <= 1e-15);
    check_coriolis_by_differences(&sled, &q, &v(&[0.4, 1.1, -0.9]));
}

#[test]
fn mimic_joint_equals_hand_substitution() {
    // `elbow` follows `wrist`, written after it in the file: q_elbow = −1.5 q_wrist + 0.3.
    let chain = |mimic: &str| {
        format!(
            r#"<robot name="mimic">
                 <link name="base"/>
                 <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="1"/>
                   <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
                 <link name="l2"><inertial><origin xyz="0.1 0 0.1"/><mass value="0.7"/>
                   <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
                 <link name="l3"><inertial><origin xyz="0 0.1 0"/><mass value="0.4"/>
                   <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.003"/></inertial></link>
                 <joint name="shoulder" type="revolute">
                   <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
                 <joint name="elbow" type="revolute">
                   <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>{mimic}</joint>
                 <joint name="wrist" type="prismatic">
                   <parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/></joint>
               </robot>"#
        )
    };
    let mimic = robot(&chain(r#"<mimic joint="wrist" multiplier="-1.5" offset="0.3"/>"#));
    let full = robot(&chain(""));
    assert_eq!(mimic.coordinates(), ["shoulder", "wrist"]);
    assert_eq!(full.coordinates(), ["shoulder", "elbow", "wrist"]);
    // q_full = G q + (0, 0.3, 0): M = Gᵀ M_full G, τ = Gᵀ τ_full(q_full, G q̇, G q̈).
    let g = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, -1.5, 0.0, 1.0]);
    for seed in 0..3 {
        let (q, qd, qdd) = (state(2, seed), state(2, seed + 10), state(2, seed + 20));
        let q_full = &g * &q + v(&[0.0, 0.3, 0.0]);
        let want = g.transpose() * full.mass_matrix(&q_full).unwrap() * &g;
        let rel = relative(&mimic.mass_matrix(&q).unwrap(), &want);
        assert!(rel <= 1e-12, "M differs by {rel:e}");
        let want =
            g.transpose() * full.inverse_dynamics(&q_full, &(&g * &qd), &(&g * &qdd)).unwrap();
        let rel = relative_v(&mimic.inverse_dynamics(&q, &qd, &qdd).unwrap(), &want);
        assert!(rel <= 1e-12, "tau differs by {rel:e}");
        let rel = (mimic.link_transform(&q, "l3").unwrap()
            - full.link_transform(&q_full, "l3").unwrap())
        .amax();
        assert!(rel <= 1e-15, "l3 pose differs by {rel:e}");
        check_structure("mimic", &mimic, &q, &qd, &qdd);
    }
}

#[test]
fn snapping_makes_rounded_quarter_turns_exact() {
    // `1.57079632679` is π/2 − 5e-12; snapped, the two robots are the same to rounding.
    let text = |rpy: &str, axis: &str| {
        format!(
            r#"<robot name="snap"><link name="a"/>
                 <link name="b"><inertial><origin xyz="0.2 0.1 0"/><mass value="1"/>
                   <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
                 <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
                   <origin rpy="{rpy}"/><axis xyz="{axis}"/></joint></robot>"#
        )
    };
    let rounded = robot(&text("1.57079632679 0 -3.14159265359", "1e-12 0 2"));
    let exact = robot(&text(&format!("{:?} 0 {:?}", FRAC_PI_2, -2.0 * FRAC_PI_2), "0 0 1"));
    let q = v(&[0.4]);
    let a = rounded.link_transform(&q, "b").unwrap();
    let b = exact.link_transform(&q, "b").unwrap();
    assert_eq!(a, b, "snapped inputs are bit-identical to exact ones");
    // Not snapped beyond 1e-6: 1.5707 stays.
    let far = robot(&text("1.5707 0 0", "0 0 1")).link_transform(&q, "b").unwrap();
    assert!((far - b).amax() > 1e-5);
}

#[test]
fn coordinate_names_are_rust_identifiers() {
    let text = r#"<robot name="names"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
        <joint name="1st joint" type="continuous"><parent link="a"/><child link="b"/></joint>
        <joint name="type" type="prismatic"><parent link="b"/><child link="c"/>
          <limit lower="-0.1" upper="0.2"/></joint>
        <joint name="arm/elbow-2" type="revolute"><parent link="a"/><child link="d"/></joint>
      </robot>"#;
    let r = robot(text);
    // Depth first: `1st joint`'s subtree (b, then `type` to c) before `arm/elbow-2`.
    assert_eq!(r.coordinates(), ["j_1st_joint", "type_", "arm_elbow_2"]);
    assert_eq!(r.links(), ["a", "b", "c", "d"]);
    assert_eq!(
        r.limits()[1],
        JointLimits { lower: -0.1, upper: 0.2, effort: f64::INFINITY, velocity: f64::INFINITY }
    );
    assert_eq!(r.limits()[2], JointLimits::UNLIMITED, "no <limit>");
}

#[test]
fn wrong_inputs_are_errors() {
    let r = vendored("ur5_robot");
    let q = DVector::zeros(6);
    assert!(matches!(
        r.mass_matrix(&DVector::zeros(5)),
        Err(UrdfError::Input(wip_runtime::Error::DimensionMismatch { expected: 6, found: 5, .. }))
    ));
    let mut nan = q.clone();
    nan[3] = f64::NAN;
    assert!(matches!(
        r.gravity(&nan),
        Err(UrdfError::Input(wip_runtime::Error::NonFinite { index: 3, .. }))
    ));
    assert!(r.nonlinear_effects(&q, &nan).is_err());
    assert!(r.inverse_dynamics(&q, &q, &DVector::zeros(7)).is_err());
    assert!(r.coriolis_vector(&nan, &q).is_err());
    assert!(matches!(r.link_transform(&q, "no_such_link"), Err(UrdfError::UnknownLink { .. })));
    assert!(r.link_transform(&nan, "wrist_3_link").is_err());
    let base = |name| vendored("ur5_robot").with_base(&[(Translation, 0, name)]);
    assert!(matches!(base("shoulder_pan_joint"), Err(UrdfError::Base { .. })), "name taken");
    assert!(matches!(base("fn"), Err(UrdfError::Base { .. })), "keyword");
    assert!(matches!(
        vendored("ur5_robot").with_base(&[(Rotation, 3, "a")]),
        Err(UrdfError::Base { .. })
    ));
    assert!(vendored("ur5_robot").with_gravity(Vector3::new(0.0, f64::INFINITY, 0.0)).is_err());
    let missing = UrdfRobot::from_file(format!("{DATA}missing.urdf"));
    assert!(matches!(missing, Err(UrdfError::Io { .. })));
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the line of the offending element.

/// `text` must fail at `line` with a message containing `needle`.
fn assert_error(text: &str, line: u32, needle: &str) {
    let error = match UrdfRobot::from_str(text) {
        Ok(_) => panic!("accepted, expected an error containing `{needle}`"),
        Err(error) => error,
    };
    let message = error.to_string();
    assert!(
        matches!(error, UrdfError::Document { line: l, .. } if l == line),
        "wrong line: {message}"
    );
    assert!(message.contains(&format!(":{line}:")), "no line in: {message}");
    assert!(message.contains(needle), "`{needle}` not in: {message}");
}

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b"/>"#;

fn with_joint(joint: &str) -> String {
    format!("{TWO_LINKS}\n{joint}\n</robot>")
}

#[test]
fn malformed_documents_are_errors() {
    assert_error("<robot name=\"r\">\n  <link name=\"a\">\n</robot>", 3, "malformed XML");
    assert_error("<?xml version=\"1.0\"?>\n<robt name=\"r\"/>", 2, "`<robot name=");
    assert_error(
        &with_joint(r#"<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>"#),
        4,
        "unknown joint type `hinge`",
    );
    assert_error(
        &with_joint(
            "<joint name=\"j\" type=\"fixed\">\n<parent link=\"a\"/><child link=\"c\"/></joint>",
        ),
        5,
        "no link named `c`",
    );
    assert_error(
        &with_joint(r#"<joint name="j" type="fixed"><parent link="a"/></joint>"#),
        4,
        "missing `<child",
    );
}

#[test]
fn broken_trees_are_errors() {
    // Two parents for b.
    assert_error(
        &format!("{TWO_LINKS}\n  <link name=\"c\"/>\n<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n</robot>"),
        6,
        "already has parent joint `j1`",
    );
    // a ↔ b: no root.
    assert_error(
        &with_joint("<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>"),
        1,
        "no root link",
    );
    // No joints: a and b are both roots; reported at the second.
    assert_error(&format!("{TWO_LINKS}\n</robot>"), 3, "several root links (a, b)");
    // Root a, but b ↔ c loop apart from it.
    assert_error(
        &format!("{TWO_LINKS}\n  <link name=\"c\"/>\n<joint name=\"j1\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n<joint name=\"j2\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>\n</robot>"),
        6,
        "loop",
    );
    // Two joints named alike after sanitizing.
    assert_error(
        &format!("{TWO_LINKS}\n  <link name=\"c\"/>\n<joint name=\"a-b\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"a_b\" type=\"revolute\"><parent link=\"a\"/><child link=\"c\"/></joint>\n</robot>"),
        6,
        "coordinate name `a_b` is already taken",
    );
}

#[test]
fn bad_numbers_are_errors() {
    let joint = |attributes: &str| {
        with_joint(&format!("<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n  {attributes}</joint>"))
    };
    assert_error(&joint(r#"<axis xyz="0 0 0"/>"#), 5, "zero length");
    assert_error(&joint(r#"<origin xyz="0 zero 0"/>"#), 5, "is not a number");
    assert_error(&joint(r#"<origin xyz="0 0"/>"#), 5, "three numbers");
    assert_error(&joint(r#"<origin rpy="0 inf 0"/>"#), 5, "not finite");
    assert_error(&joint(r#"<limit lower="NaN"/>"#), 5, "not finite");
}

#[test]
fn non_physical_inertias_are_errors() {
    let link = |mass: &str, inertia: &str| {
        format!("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"><inertial>\n<mass value=\"{mass}\"/>\n<inertia {inertia}/></inertial></link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>")
    };
    let diagonal = |x: f64, y: f64, z: f64| {
        format!("ixx=\"{x}\" ixy=\"0\" ixz=\"0\" iyy=\"{y}\" iyz=\"0\" izz=\"{z}\"")
    };
    assert_error(&link("-1", &diagonal(1.0, 1.0, 1.0)), 4, "negative");
    assert_error(&link("1", &diagonal(-0.1, 1.0, 1.0)), 5, "not positive semi-definite");
    assert_error(&link("1", &diagonal(1.0, 1.0, 3.0)), 5, "triangle inequality");
    assert_error(&link("1", "ixx=\"1\" iyy=\"1\" izz=\"1\""), 5, "missing attribute `ixy`");
    // The boundary passes: a thin rod (0, 1, 1) and a point mass (0, 0, 0).
    assert!(UrdfRobot::from_str(&link("1", &diagonal(0.0, 1.0, 1.0))).is_ok());
    assert!(UrdfRobot::from_str(&link("1", &diagonal(0.0, 0.0, 0.0))).is_ok());
}

#[test]
fn bad_mimics_are_errors() {
    let robot = |mimic: &str, type2: &str| {
        format!("<robot name=\"r\">\n<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n<joint name=\"j1\" type=\"{type2}\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>\n{mimic}</joint></robot>")
    };
    assert_error(&robot(r#"<mimic joint="j9"/>"#, "revolute"), 5, "no joint named `j9`");
    assert_error(&robot(r#"<mimic joint="j1"/>"#, "fixed"), 5, "no single coordinate");
    assert_error(&robot(r#"<mimic joint="j2"/>"#, "revolute"), 5, "is itself a mimic");
    assert_error(&robot(r#"<mimic joint="j1" multiplier="x"/>"#, "revolute"), 5, "not a number");
}
