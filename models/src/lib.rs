//! Ready-to-use models for **wip**, each derived from its links by `#[derive(Model)]`.
//!
//! Conventions shared by every model: right-handed frames, z up, gravity `[0, 0, −g]` unless the
//! model says otherwise; angles in radians, lengths in metres, masses in kilograms. A link's
//! frame is its parent's frame followed by its elementary transforms in the order written.
#![warn(missing_docs)]

pub mod ascento;
pub mod asymmetric_wip;
pub mod cart_pole;
pub mod cli;
pub mod double_pendulum_wip;
pub mod full_wip;
pub mod full_wip_chapter;
pub mod identify;
pub mod incline_wip;
pub mod mobile_manipulator;
pub mod mobile_platform;
pub mod pendulum;
pub mod planar_wip;
pub mod planar_wip_chapter;
pub mod puma560;
pub mod spatial_chain;
pub mod telescoping_wip;
pub mod three_link_arm;
pub mod two_link_arm;
pub mod upkie;
pub mod urdf_wip;
pub mod verify;
pub mod wip_arm;

pub use ascento::Ascento;
pub use asymmetric_wip::AsymmetricWip;
pub use cart_pole::CartPole;
pub use double_pendulum_wip::DoublePendulumWip;
pub use full_wip::FullWip;
pub use full_wip_chapter::FullWipChapter;
pub use incline_wip::InclineWip;
pub use mobile_manipulator::MobileManipulator;
pub use mobile_platform::MobilePlatform;
pub use pendulum::Pendulum;
pub use planar_wip::PlanarWip;
pub use planar_wip_chapter::PlanarWipChapter;
pub use puma560::Puma560;
pub use spatial_chain::SpatialChain6;
pub use telescoping_wip::TelescopingWip;
pub use three_link_arm::ThreeLinkArm;
pub use two_link_arm::TwoLinkArm;
pub use upkie::Upkie;
pub use urdf_wip::UrdfWip;
pub use wip_arm::WipArm;
