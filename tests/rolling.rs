//! End to end through the public Scene API, a solid sphere on a flat frictional floor (no
//! fluid):
//! - launched sliding without spin, it ends up rolling without slip at 5/7 of its launch
//!   speed (Coulomb friction acts until the slip is gone; angular momentum about the contact
//!   point is conserved);
//! - launched rolling, with rolling resistance, it stops at the closed form's distance.

use dem::contact::{hertz, Interaction, Material, PairLaw};
use dem::settings::{Config, ParticleInit};
use dem::{FluidSample, Scene, Vec3};
use std::f64::consts::PI;

const D: f64 = 2e-3;
const G: f64 = 9.81;
const MU: f64 = 0.3;
const V0: f64 = 0.2;

const BALL: Material = Material {
    density: 2500.0,
    youngs_modulus: 5e7,
    poisson_ratio: 0.3,
};

fn config() -> Config {
    config_with(0.0)
}

/// The floor's rolling friction coefficient `mu_r` (0: none).
fn config_with(mu_r: f64) -> Config {
    let contact = Interaction {
        restitution: 0.5,
        friction: MU,
        cohesion_energy_density: 0.0,
        rolling_friction: 0.0,
    };
    let wall = Interaction {
        rolling_friction: mu_r,
        ..contact
    };
    Config {
        material_names: vec!["ball".into()],
        materials: vec![BALL],
        wall_material: BALL,
        pair: contact,
        wall,
        gravity: Vec3::new(0.0, 0.0, -G),
        coupling: None,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        neighbour_skin: 0.5,
        stepping: Default::default(),
        plane: None,
    }
}

/// Overlap under the sphere's own weight on one contact, m.
fn resting_overlap() -> f64 {
    let law = PairLaw::new(&BALL, &BALL, &config().wall);
    let mass = BALL.density * PI / 6.0 * D * D * D;
    let k = hertz::stiffness(law.normal.e_star, 0.5 * D);
    (mass * G / k).powf(2.0 / 3.0)
}

/// The floor z = 0, two triangles over [-0.02, 0.02]^2 m, split along the diagonal y = x.
fn floor_scene(ball: &ParticleInit) -> Scene {
    floor_scene_with(config(), ball)
}

fn floor_scene_with(config: Config, ball: &ParticleInit) -> Scene {
    let mut scene = Scene::from_config(config, std::slice::from_ref(ball));
    let l = 0.02;
    let points = [-l, -l, 0.0, l, -l, 0.0, l, l, 0.0, -l, l, 0.0];
    scene.set_walls(&points, &[0, 1, 2, 0, 2, 3]).unwrap();
    scene
}

#[test]
fn sliding_sphere_ends_rolling_at_five_sevenths() {
    let r = 0.5 * D;
    let delta = resting_overlap();
    // Starts on the floor at its Hertz overlap under its weight, sliding along +x without
    // spin; it crosses the triangles' diagonal at x = -2 mm while still sliding (3.3 mm).
    let ball = ParticleInit {
        position: Vec3::new(-5e-3, -2e-3, r - delta),
        velocity: Vec3::new(V0, 0.0, 0.0),
        angular_velocity: Vec3::zeros(),
        diameter: D,
        material: 0,
    };
    let mut scene = floor_scene(&ball);
    // Sliding lasts (2/7) v0 / (mu g) = 19.4 ms; run 30 ms.
    let t_slide = 2.0 / 7.0 * V0 / (MU * G);
    let dt = 1e-3;
    let mut slid_until = None;
    let (mut crossed, mut worst_height, mut worst_sliding): (bool, f64, f64) = (false, 0.0, 0.0);
    for step in 1..=30 {
        let report = scene.advance(dt, &FluidSample::default()).unwrap();
        assert_eq!(report.wall_contacts, 1, "one floor contact");
        let t = step as f64 * dt;
        let (x, v, w) = (
            scene.positions(),
            scene.velocities(),
            scene.angular_velocities(),
        );
        crossed |= x[1] > x[0];
        // One contact carrying the weight: the centre stays at r - delta.
        worst_height = worst_height.max((x[2] / (r - delta) - 1.0).abs());
        if t < t_slide - dt {
            // Coulomb sliding: v = v0 - mu g t (friction neither doubled nor lost at the seam).
            worst_sliding = worst_sliding.max(((V0 - v[0]) / (MU * G * t) - 1.0).abs());
        }
        let slip = v[0] - w[1] * x[2];
        if slid_until.is_none() && slip.abs() < 1e-3 * V0 {
            slid_until = Some(t);
        }
    }
    let (x, v, w) = (
        scene.positions(),
        scene.velocities(),
        scene.angular_velocities(),
    );
    let arm = x[2];
    // 5/7 for a point contact at distance r; the scene's lever arm is r - delta, which gives
    // v0 / (1 + 2/5 (r/arm)^2) (angular momentum about the contact point).
    let five_sevenths = 5.0 / 7.0 * V0;
    let with_arm = V0 / (1.0 + 0.4 * (r / (r - delta)).powi(2));
    let error = v[0] / five_sevenths - 1.0;
    println!(
        "v_final {:.6} m/s; 5/7 v0 {five_sevenths:.6} (error {error:.2e}); with lever arm r - delta {with_arm:.6} (error {:.2e}); omega arm - v {:.2e} m/s",
        v[0],
        v[0] / with_arm - 1.0,
        w[1] * arm - v[0],
    );
    println!(
        "sliding ended at {slid_until:?} s (expected {t_slide:.4} s); worst height error {worst_height:.2e}; worst deceleration error {worst_sliding:.2e}"
    );
    assert!(crossed, "the path did not cross the diagonal");
    assert!(error.abs() < 1e-2, "v_final {} vs {five_sevenths}", v[0]);
    assert!((v[0] / with_arm - 1.0).abs() < 1e-4);
    // Rolling without slip, about +y; no sideways motion or spin.
    assert!(
        (w[1] * arm / v[0] - 1.0).abs() < 1e-4,
        "omega {w:?}, v {v:?}"
    );
    assert!(v[1].abs() < 1e-12 && w[0].abs() < 1e-9 && w[2].abs() < 1e-9);
    assert!(worst_height < 1e-3, "height error {worst_height}");
    assert!(worst_sliding < 1e-3, "deceleration error {worst_sliding}");
    // Coulomb sliding at mu g ends at (2/7) v0 / (mu g), to within a fluid step.
    let t = slid_until.expect("never reached rolling");
    assert!(t >= t_slide && t <= t_slide + dt, "{t} vs {t_slide}");
}

/// Rolling resistance, LIGGGHTS' `rolling_friction cdt`: a torque `M = mu_r |F_n| R*` against
/// the rolling, here `R* = r` (a wall) and `|F_n| = m g`.
///
/// The closed form. Rolling without slip along +x at `v` with `omega` about +y,
/// `v = omega a` for the lever arm `a` from the centre to the contact point (the scene's
/// `r - delta`; `a = r` in the textbook). Let `F` be the floor's friction on the sphere
/// along x. Translation: `m dv/dt = F`. Rotation about the centre: `I domega/dt = -F a - M`
/// (the friction at the contact point, below the centre, turns against the rolling, as
/// does `M`). With `dv/dt = a domega/dt`: `(I / a + m a) dv/dt = -M`, so
/// `dv/dt = -M a / (I + m a^2)`. For a solid sphere `I = 2/5 m r^2` and `a = r`:
/// `dv/dt = -mu_r m g r^2 / (7/5 m r^2) = -5/7 mu_r g`, and the sphere stops after
/// `s = v0^2 / (2 |dv/dt|) = 7 v0^2 / (10 mu_r g)` in `t = 7 v0 / (5 mu_r g)`. (The brief's
/// `a = mu_r g R / (R (1 + I/(m R^2)))` is the same: `mu_r g / (7/5)`.) The friction
/// needed, `|F| = 2/7 mu_r m g`, is far below Coulomb's `mu m g`: no slip.
///
/// With the scene's arm `a = r - delta` the deceleration is `mu_r g r a / (2/5 r^2 + a^2)`,
/// `delta / r = 2e-4` from it; the figure asserted is against the textbook's `a = r`.
#[test]
fn rolling_resistance_stops_a_rolling_sphere_at_the_closed_form_distance() {
    const MU_R: f64 = 0.05;
    const V: f64 = 0.05;
    let r = 0.5 * D;
    let delta = resting_overlap();
    let arm = r - delta;
    let ball = ParticleInit {
        position: Vec3::new(-5e-3, -2e-3, arm),
        velocity: Vec3::new(V, 0.0, 0.0),
        angular_velocity: Vec3::new(0.0, V / arm, 0.0),
        diameter: D,
        material: 0,
    };
    let mut scene = floor_scene_with(config_with(MU_R), &ball);
    assert!(scene.laws().rolling && !scene.laws().cohesion);
    let deceleration = 5.0 / 7.0 * MU_R * G;
    let (s_closed, t_stop) = (V * V / (2.0 * deceleration), V / deceleration);
    let with_arm = MU_R * G * r * arm / (0.4 * r * r + arm * arm);
    let dt = 1e-3;
    let steps = (1.5 * t_stop / dt).ceil() as usize;
    let (mut stopped_at, mut worst_deceleration, mut worst_slip) = (None, 0.0f64, 0.0f64);
    for step in 1..=steps {
        let report = scene.advance(dt, &FluidSample::default()).unwrap();
        assert_eq!(report.wall_contacts, 1, "one floor contact");
        let t = step as f64 * dt;
        let (v, w) = (scene.velocities(), scene.angular_velocities());
        if t < t_stop - 2.0 * dt {
            // Uniform deceleration while it rolls, without slip.
            worst_deceleration =
                worst_deceleration.max(((V - v[0]) / (deceleration * t) - 1.0).abs());
            worst_slip = worst_slip.max((v[0] - w[1] * arm).abs() / v[0]);
        }
        if stopped_at.is_none() && v[0] <= 0.0 {
            stopped_at = Some(t);
        }
    }
    let (x, v, w) = (
        scene.positions(),
        scene.velocities(),
        scene.angular_velocities(),
    );
    let s = x[0] - ball.position.x;
    let error = s / s_closed - 1.0;
    let s_arm = V * V / (2.0 * with_arm);
    println!(
        "rolling resistance mu_r = {MU_R}: stopped after s = {s:.6e} m; 7 v0^2 / (10 mu_r g) = {s_closed:.6e} m (error {error:.2e}); with the arm r - delta {s_arm:.6e} m (error {:.2e}); stopped at {stopped_at:?} s (closed form {t_stop:.4} s); worst deceleration error {worst_deceleration:.2e}, worst slip {worst_slip:.2e}; at the end v = {:.1e} m/s, omega = {:.1e} rad/s",
        s / s_arm - 1.0,
        v[0],
        w[1],
    );
    // Measured: -5.6e-5 against the textbook, 3.0e-5 against the arm r - delta; the
    // deceleration within 1.9e-4 (the spring's build-up at the start), slip 6.7e-6.
    assert!(error.abs() < 1.5e-4, "s = {s}, closed form {s_closed}");
    assert!((s / s_arm - 1.0).abs() < 8e-5);
    assert!(worst_deceleration < 5e-4 && worst_slip < 2e-5);
    let t = stopped_at.expect("never stopped");
    assert!((t - t_stop).abs() <= 2.0 * dt, "{t} vs {t_stop}");
    // At rest it stays (the torque only chatters at round-off about omega = 0).
    assert!(
        v[0].abs() < 1e-4 * V && (w[1] * arm).abs() < 1e-4 * V,
        "{v:?} {w:?}"
    );
    assert!(v[1].abs() < 1e-12 && w[0].abs() < 1e-9 && w[2].abs() < 1e-9);
}
