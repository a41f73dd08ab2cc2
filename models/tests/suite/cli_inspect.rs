//! The unit tests of `wip_models::cli::inspect` (models/src/cli/inspect.rs): a URDF robot's type
//! name and the `#[model(...)]` attribute built from the `--base`, `--coordinates` and
//! `--gravity` options.

use wip_models::cli::error::CliError;
use wip_models::cli::inspect::{type_name, urdf_input, UrdfOptions};

#[test]
fn robot_names_become_type_names() {
    for (robot, ident) in [
        ("ur5_robot", "Ur5Robot"),
        ("panda", "Panda"),
        ("solo-12 leg", "Solo12Leg"),
        ("2dof", "Robot2dof"),
        ("", "Robot"),
        ("Self", "RobotSelf"),
        ("ロボット", "Robot"),
    ] {
        assert_eq!(type_name(robot), ident, "{robot}");
    }
}

#[test]
fn options_are_parsed_as_inside_the_attribute() {
    let options = UrdfOptions {
        base: Some("trans_x(x), rot_z(-psi)".into()),
        coordinates: Some("x, psi".into()),
        gravity: Some("0, 0, -9.81".into()),
    };
    let input = urdf_input("/r.urdf", &type_name("r"), &options).unwrap();
    let attr = quote::ToTokens::to_token_stream(&input.attrs[0]).to_string();
    assert_eq!(
        attr,
        "# [model (urdf = \"/r.urdf\" , coordinates (x , psi) , base = [trans_x (x) , \
         rot_z (- psi)] , gravity = [0 , 0 , - 9.81])]"
    );
    let bad = UrdfOptions { base: Some("trans_x(x".into()), ..UrdfOptions::default() };
    let Err(error) = urdf_input("/r.urdf", &type_name("r"), &bad) else {
        panic!("an unclosed --base was accepted")
    };
    assert!(matches!(&error, CliError::Input(m) if m.starts_with("--base `trans_x(x`: ")));
}
