//! A run-time URDF loader and the numerical dynamics of the robot it describes: the reference
//! that `#[derive(Model)]`'s compile-time URDF input is checked against, written independently of
//! it (general rotation matrices and axes here; elementary x/y/z factors there).
//!
//! ```
//! use wip_runtime::nalgebra::DVector;
//! use wip_runtime::urdf::UrdfRobot;
//!
//! let pendulum = UrdfRobot::from_str(
//!     r#"<robot name="pendulum">
//!          <link name="base"/>
//!          <link name="bob">
//!            <inertial>
//!              <origin xyz="0 0 -0.5"/>
//!              <mass value="2"/>
//!              <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
//!            </inertial>
//!          </link>
//!          <joint name="swing" type="continuous">
//!            <parent link="base"/> <child link="bob"/> <axis xyz="1 0 0"/>
//!          </joint>
//!        </robot>"#,
//! )?;
//! assert_eq!(pendulum.coordinates(), ["swing"]);
//! // A point mass m = 2 kg at l = 0.5 m: M = m l², G = m g l sin θ.
//! let theta = DVector::from_vec(vec![0.3]);
//! assert!((pendulum.mass_matrix(&theta)?[(0, 0)] - 0.5).abs() < 1e-15);
//! assert!((pendulum.gravity(&theta)?[0] - 2.0 * 9.81 * 0.5 * 0.3_f64.sin()).abs() < 1e-14);
//! # Ok::<(), wip_runtime::urdf::UrdfError>(())
//! ```
//!
//! # Semantics
//!
//! These rules are the contract with the derive; each is implemented here exactly as written.
//!
//! a. **Tree.** Only `<link>` and `<joint>` elements directly under `<robot>` count. The root is
//!    the unique link that is no joint's child. Traversal is depth-first pre-order from the root;
//!    a link's child joints are taken in the order their `<joint>` elements appear in the file.
//!    [`UrdfRobot::links`] lists the links in this order.
//! b. **Joint transform**, parent link frame → child link frame: `T(q) = Trans(origin xyz) ·
//!    Rz(yaw) · Ry(pitch) · Rx(roll) · Motion(q)` with `<origin rpy="roll pitch yaw">`. A missing
//!    `<origin>` (or attribute) is the identity (zero); a missing `<axis>` is `(1, 0, 0)`.
//! c. **Joint types.**
//!    - `revolute`, `continuous`: rotation about the axis by `q` (rad, right-handed);
//!    - `prismatic`: translation along the axis by `q` (m);
//!    - `fixed`: no coordinate; the child is welded to the parent, its inertia merged into the
//!      parent's exactly (mass sum, centre of mass, parallel axes), recursively, and its child
//!      joints attached to the parent with the composed origin. This does not change the
//!      traversal order: coordinates come in the order of the original tree's traversal;
//!    - `floating`: 6 coordinates `<j>_x, <j>_y, <j>_z` (translations along the joint frame's
//!      axes) then `<j>_rz, <j>_ry, <j>_rx`, `Motion = Trans(x, y, z) · Rz(rz) · Ry(ry) · Rx(rx)`;
//!    - `planar`: 3 coordinates `<j>_x, <j>_y, <j>_rz`; with the unit normal `a` = axis,
//!      `R_a = Rz(φ) · Ry(θ)`, `θ = acos(a_z)`, `φ = atan2(a_y, a_x)` (`φ = 0` when
//!      `a_x = a_y = 0`), `Motion = R_a · Trans(x, y, 0) · Rz(rz) · R_aᵀ`.
//!
//!    `<axis>` is ignored (not even read) on fixed and floating joints, as urdfdom does: real
//!    files write `<axis xyz="0 0 0"/>` there.
//! d. **Coordinate names.** The joint's name (with the suffix, for floating and planar joints)
//!    with every character outside `[A-Za-z0-9_]` replaced by `_`, prefixed `j_` if it then
//!    starts with a digit; a Rust keyword (strict, reserved, and `async await dyn try gen`) gets
//!    a trailing `_`. Two coordinates with the same name are an error. Coordinates are ordered as
//!    the traversal meets the joints.
//! e. **`<mimic joint multiplier offset>`**: `q_joint = multiplier · q_mimicked + offset`
//!    (defaults 1 and 0); the joint has no coordinate of its own. Both joints must be revolute,
//!    continuous or prismatic, and the mimicked one not itself a mimic. The algorithms run on the
//!    full joint set and map with `G = ∂q_full/∂q`: `M = Gᵀ H G`, `τ = Gᵀ τ_full` (the map is
//!    affine, so no `Ġ` term).
//! f. **`<inertial>`**: `<mass value>`, `<origin xyz rpy>` = the centre-of-mass frame in the link
//!    frame, `<inertia ixx … izz>` = the inertia about the centre of mass in that frame, so in
//!    link axes `I = R I_urdf Rᵀ`. No `<inertial>` is a massless link; an `<inertial>` must hold
//!    `<mass>` and `<inertia>` with all six entries.
//! g. **Snapping** (so that `1.57079632679` means π/2): every rpy angle (joint and inertial
//!    origins) within 1e-6 rad of a multiple `k` of π/2 is replaced by `k · (π/2)` (f64
//!    `FRAC_PI_2`); every axis is normalized, then each component with `|c| < 1e-9` is set to 0
//!    and the axis renormalized.
//! h. **Gravity** is `[0, 0, −9.81]` m/s² in the world frame unless set with
//!    [`UrdfRobot::with_gravity`]. The root link is fixed to the world (world frame = root frame,
//!    the root's inertia plays no part) unless a base is given with [`UrdfRobot::with_base`]:
//!    elementary joints between the world and the root, each a coordinate placed before the URDF
//!    joints' coordinates, carrying the root's (merged) inertia on the last.
//! i. **Limits** ([`UrdfRobot::limits`], one per coordinate): revolute and prismatic joints take
//!    `<limit lower upper effort velocity>`, `lower`/`upper` defaulting to 0 as in the URDF
//!    specification; continuous joints have `lower = −∞`, `upper = +∞`; a missing `effort` or
//!    `velocity` is `+∞`. A joint without `<limit>`, floating and planar coordinates and base
//!    coordinates are unlimited (±∞, +∞, +∞).
//!
//! Elements and attributes not listed (`<visual>`, `<collision>`, `<dynamics>`, `<transmission>`,
//! `<gazebo>`, ...) are ignored.
//!
//! # Numerics
//!
//! RNEA and CRBA (Featherstone, "Rigid Body Dynamics Algorithms", 2008, Tables 5.1 and 6.2) on
//! the tree of 1-DoF joints about general unit axes that the rules above give (a floating joint
//! is six of them, a planar joint three), on `f64`. SI units; generalized forces in N·m or N
//! according to the coordinate.

mod assemble;
mod dynamics;
mod error;
mod parse;
mod pose;

use std::path::Path;

use nalgebra::{DMatrix, DVector, Matrix4, Vector3};

pub use error::UrdfError;

use crate::ElementaryKind;

/// The limits of one coordinate (rules in the [module docs](self), item i).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m), `−∞` if none.
    pub lower: f64,
    /// Upper position limit (rad or m), `+∞` if none.
    pub upper: f64,
    /// Largest generalized force (N·m or N), `+∞` if none.
    pub effort: f64,
    /// Largest speed (rad/s or m/s), `+∞` if none.
    pub velocity: f64,
}

impl JointLimits {
    /// No limit at all.
    pub const UNLIMITED: Self = Self {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        effort: f64::INFINITY,
        velocity: f64::INFINITY,
    };
}

/// A robot read from URDF, with its numerical dynamics `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` in the
/// coordinates of the [module docs](self).
#[derive(Clone, Debug)]
pub struct UrdfRobot {
    description: parse::Description,
    assembly: assemble::Assembly,
    gravity: Vector3<f64>,
}

impl UrdfRobot {
    /// Reads a URDF document.
    ///
    /// # Errors
    /// [`UrdfError::Document`], naming the line, column and element, if the text is not
    /// well-formed XML, has no `<robot>` root, has an unknown joint type, a joint naming a missing
    /// link, a link with two parents, a loop, no root or several roots, an axis of zero length,
    /// a number that is not a finite decimal, a negative mass, an inertia that is not positive
    /// semi-definite or violates the triangle inequality, a mimic of a missing, fixed or mimic
    /// joint, or two joints giving the same coordinate name.
    // An inherent method so that it is callable without importing `FromStr` (also implemented).
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str) -> Result<Self, UrdfError> {
        let description = parse::parse(text)?;
        let assembly = assemble::assemble(&description, &[])?;
        Ok(Self { description, assembly, gravity: Vector3::new(0.0, 0.0, -9.81) })
    }

    /// Reads a URDF file; errors name the file.
    ///
    /// # Errors
    /// [`UrdfError::Io`] if the file cannot be read, else as [`Self::from_str`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, UrdfError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|error| UrdfError::Io { path: shown.clone(), message: error.to_string() })?;
        Self::from_str(&text).map_err(|mut error| {
            if let UrdfError::Document { path, .. } = &mut error {
                *path = Some(shown);
            }
            error
        })
    }

    /// Puts elementary joints between the world and the root link, in the order given: each
    /// `(kind, axis, name)` is a rotation about, or translation along, axis `axis` (0 = x, 1 = y,
    /// 2 = z) of the frame the previous ones leave, with coordinate `name`, placed before the
    /// URDF joints' coordinates. `[(Translation, 0, "x"), (Translation, 1, "y"), (Rotation, 2,
    /// "psi")]` is a planar mobile base. An empty slice fixes the root to the world again.
    ///
    /// # Errors
    /// [`UrdfError::Base`] if an axis index is not 0, 1 or 2, a name is not an identifier the
    /// coordinate rules could give (letters, digits, `_`; no leading digit; no Rust keyword), or
    /// a name is already a coordinate.
    pub fn with_base(mut self, base: &[(ElementaryKind, usize, &str)]) -> Result<Self, UrdfError> {
        let base: Vec<_> = base.iter().map(|&(k, a, n)| (k, a, n.to_string())).collect();
        self.assembly = assemble::assemble(&self.description, &base)?;
        Ok(self)
    }

    /// Sets the gravitational acceleration `g` (m/s², world frame; default `[0, 0, −9.81]`).
    ///
    /// # Errors
    /// [`UrdfError::Input`] if a component is not finite.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self, UrdfError> {
        if let Some(index) = gravity.iter().position(|g| !g.is_finite()) {
            return Err(crate::Error::NonFinite { input: "gravity", index }.into());
        }
        self.gravity = gravity;
        Ok(self)
    }

    /// The gravitational acceleration `g` (m/s², world frame).
    pub fn gravity_acceleration(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The `<robot name="…">`.
    pub fn name(&self) -> &str {
        &self.description.name
    }

    /// The coordinate names, in order (base first, then the traversal's).
    pub fn coordinates(&self) -> &[String] {
        &self.assembly.coordinates
    }

    /// The number of coordinates `N`.
    pub fn dof(&self) -> usize {
        self.assembly.coordinates.len()
    }

    /// The link names, in traversal order (root first).
    pub fn links(&self) -> &[String] {
        &self.assembly.links
    }

    /// The limits of each coordinate, in [`Self::coordinates`] order.
    pub fn limits(&self) -> &[JointLimits] {
        &self.assembly.limits
    }

    /// Checks that `v` has `N` finite entries.
    fn check(&self, input: &'static str, v: &DVector<f64>) -> Result<(), UrdfError> {
        let n = self.dof();
        if v.len() != n {
            return Err(crate::Error::DimensionMismatch {
                what: input,
                expected: n,
                found: v.len(),
            }
            .into());
        }
        if let Some(index) = v.iter().position(|x| !x.is_finite()) {
            return Err(crate::Error::NonFinite { input, index }.into());
        }
        Ok(())
    }

    /// The mass matrix `M(q)` (`N × N`, both triangles, kg·m², kg·m or kg by coordinate), by the
    /// composite-rigid-body algorithm (Featherstone Table 6.2); with mimic joints `Gᵀ H G`.
    ///
    /// # Errors
    /// [`UrdfError::Input`] if `q` (rad or m, length `N`) has the wrong length or is not finite.
    pub fn mass_matrix(&self, q: &DVector<f64>) -> Result<DMatrix<f64>, UrdfError> {
        self.check("q", q)?;
        Ok(self.assembly.crba(q))
    }

    /// `C(q, q̇) q̇ + G(q)` (`N`, N·m or N), by RNEA with `q̈ = 0` (Featherstone Table 5.1).
    ///
    /// # Errors
    /// [`UrdfError::Input`] if `q` or `q̇` has the wrong length or is not finite.
    pub fn nonlinear_effects(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<DVector<f64>, UrdfError> {
        self.check("q", q)?;
        self.check("qd", qd)?;
        Ok(self.assembly.rnea(q, qd, &DVector::zeros(self.dof()), &self.gravity))
    }

    /// `C(q, q̇) q̇` (`N`, N·m or N), by RNEA with `q̈ = 0` and no gravity.
    ///
    /// # Errors
    /// [`UrdfError::Input`] if `q` or `q̇` has the wrong length or is not finite.
    pub fn coriolis_vector(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> Result<DVector<f64>, UrdfError> {
        self.check("q", q)?;
        self.check("qd", qd)?;
        Ok(self.assembly.rnea(q, qd, &DVector::zeros(self.dof()), &Vector3::zeros()))
    }

    /// The gravity vector `G(q)` (`N`, N·m or N), by RNEA with `q̇ = q̈ = 0`.
    ///
    /// # Errors
    /// [`UrdfError::Input`] if `q` has the wrong length or is not finite.
    pub fn gravity(&self, q: &DVector<f64>) -> Result<DVector<f64>, UrdfError> {
        self.check("q", q)?;
        let zero = DVector::zeros(self.dof());
        Ok(self.assembly.rnea(q, &zero, &zero, &self.gravity))
    }

    /// `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` (`N`, N·m or N), by RNEA (Featherstone Table 5.1).
    ///
    /// # Errors
    /// [`UrdfError::Input`] if `q`, `q̇` or `q̈` has the wrong length or is not finite.
    pub fn inverse_dynamics(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
    ) -> Result<DVector<f64>, UrdfError> {
        self.check("q", q)?;
        self.check("qd", qd)?;
        self.check("qdd", qdd)?;
        Ok(self.assembly.rnea(q, qd, qdd, &self.gravity))
    }

    /// The pose `⁰T_link` of link `link` in the world frame (4×4 homogeneous, m): its axes and
    /// origin in world coordinates.
    ///
    /// # Errors
    /// [`UrdfError::UnknownLink`] if no link has that name; [`UrdfError::Input`] if `q` has the
    /// wrong length or is not finite.
    pub fn link_transform(&self, q: &DVector<f64>, link: &str) -> Result<Matrix4<f64>, UrdfError> {
        self.check("q", q)?;
        let index = self
            .assembly
            .links
            .iter()
            .position(|l| l == link)
            .ok_or_else(|| UrdfError::UnknownLink { name: link.to_string() })?;
        let (body, frame) = self.assembly.link_frames[index];
        let body_pose = match body {
            Some(b) => self.assembly.body_poses(q)[b],
            None => pose::Pose::identity(),
        };
        Ok(body_pose.then(&frame).to_matrix())
    }
}

impl core::str::FromStr for UrdfRobot {
    type Err = UrdfError;

    fn from_str(text: &str) -> Result<Self, UrdfError> {
        UrdfRobot::from_str(text)
    }
}
