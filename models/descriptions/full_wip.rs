// The full wheeled inverted pendulum (chapter Sect. 3.3.6) as a description that variants include
// with `#[model(include = "descriptions/full_wip.rs")]` and then change: attributes only, exactly
// as they would stand on a struct (see `wip-derive/core/src/attr/include.rs` for the rules).
//
// Coordinates q = (x, y, θ, α, θ_r, θ_l), ν = (v, ω, α̇). Axes: x forward, y left, z up; `d` is
// the full track (wheels at ±d/2, right wheel at −d/2); the motors sit in the pendulum body, so
// each wheel torque's reaction acts on it. Parameters the including struct must have as fields:
// m_p, i_pz, m_w, i_w, i_wd, r, d, m, l, i_xx, i_m, i_zz, i_xz, g (those it does not replace).

#[model(
    coordinates(x, y, theta, alpha, theta_r, theta_l),
    gravity = [0, 0, -g],
    velocities(v = r / 2 * (dot(theta_r) + dot(theta_l)), omega = r / d * (dot(theta_r) - dot(theta_l)), alpha_dot = dot(alpha))
)]
#[body(name = chassis, frame = [trans_x(x), trans_y(y), trans_z(r), rot_z(theta)], mass = m_p, inertia = diag(i_pz, i_pz, i_pz))]
#[body(name = pendulum, parent = chassis, frame = [rot_y(alpha)], mass = m, com = [0, 0, l], inertia = [[i_xx, 0, i_xz], [0, i_m, 0], [i_xz, 0, i_zz]])]
#[body(name = wheel_r, parent = chassis, frame = [trans_y(-d / 2), rot_y(theta_r)], mass = m_w, inertia = diag(i_wd, i_w, i_wd))]
#[body(name = wheel_l, parent = chassis, frame = [trans_y(d / 2), rot_y(theta_l)], mass = m_w, inertia = diag(i_wd, i_w, i_wd))]
#[rolling(body = wheel_r, radius = r)]
#[rolling(body = wheel_l, radius = r)]
#[input(name = tau_r, torque = [0, 1, 0], body = wheel_r, reaction = pendulum)]
#[input(name = tau_l, torque = [0, 1, 0], body = wheel_l, reaction = pendulum)]
