//! The adhesive wall (the seed's perfectly inelastic particle-wall contact; hertz.rs,
//! restitution 0 at walls): Hertz with a dashpot that damps the tangent stiffness critically,
//! plus the seed's wall cohesion chi A (chi = 5e4 J/m^3). Through the public Scene API, with
//! the seed's particles (5-20 um, 500-2500 kg/m^3) at its impact speeds (0.01-0.5 m/s) and
//! stiffnesses (E 5e6-5e7):
//! - a particle hitting the floor adheres: its rebound is under 1 % of its impact speed;
//! - pushed along the floor it slides (Coulomb, mu F_n), and stays on it;
//! - a smaller particle flying along the floor hits it below its centre and knocks it off
//!   its place.

use dem::contact::{Interaction, Material};
use dem::settings::{Config, ParticleInit};
use dem::{FluidSample, Scene, Vec3};

const CHI: f64 = 5e4;
const MU: f64 = 0.3;

fn config(density: f64, youngs_modulus: f64, gravity: Vec3) -> Config {
    config_at(density, youngs_modulus, gravity, 30.0)
}

/// With `steps` sub-steps a contact (collisionResolutionSteps).
fn config_at(density: f64, youngs_modulus: f64, gravity: Vec3, steps: f64) -> Config {
    let m = Material {
        density,
        youngs_modulus,
        poisson_ratio: 0.3,
    };
    let pair = Interaction {
        restitution: 0.5,
        friction: 0.5,
        cohesion_energy_density: CHI,
        rolling_friction: 0.0,
    };
    Config {
        material_names: vec!["foulant".into()],
        materials: vec![m],
        wall_material: m,
        pair,
        wall: Interaction {
            restitution: 0.0,
            friction: MU,
            ..pair
        },
        gravity,
        coupling: None,
        collision_resolution_steps: steps,
        min_impact_velocity: 0.01,
        neighbour_skin: 0.5,
        stepping: Default::default(),
        plane: None,
    }
}

fn particle(position: Vec3, velocity: Vec3, diameter: f64) -> ParticleInit {
    ParticleInit {
        position,
        velocity,
        angular_velocity: Vec3::zeros(),
        diameter,
        material: 0,
    }
}

/// The floor y = 0, 1 mm square.
fn with_floor(config: Config, particles: &[ParticleInit]) -> Scene {
    let mut scene = Scene::from_config(config, particles);
    let l = 1e-3;
    let points = [-l, 0.0, -l, l, 0.0, -l, l, 0.0, l, -l, 0.0, l];
    scene.set_walls(&points, &[0, 2, 1, 0, 3, 2]).unwrap();
    scene
}

/// The Hertz contact time of a particle on the wall at `speed`, s (as Scene::substep).
fn contact_time(scene: &Scene) -> f64 {
    scene.substep() * scene.config().collision_resolution_steps
}

#[test]
fn a_particle_hitting_the_adhesive_wall_stays_on_it() {
    let mut worst: f64 = 0.0;
    println!("steps  d [um]  rho   E [Pa]  v_in [m/s]  rebound/v_in  rest overlap/d");
    for (steps, d) in [20.0, 30.0, 60.0]
        .into_iter()
        .flat_map(|n| [(n, 5e-6), (n, 20e-6)])
    {
        for density in [500.0, 2500.0] {
            for e in [5e6, 5e7] {
                for v_in in [0.01, 0.1, 0.5] {
                    let r = 0.5 * d;
                    let ball = particle(
                        Vec3::new(0.0, r + 1e-3 * d, 0.0),
                        Vec3::new(0.0, -v_in, 0.0),
                        d,
                    );
                    let g = Vec3::new(0.0, -9.81, 0.0);
                    let mut scene = with_floor(config_at(density, e, g, steps), &[ball]);
                    let t_c = contact_time(&scene);
                    // 40 contact times in steps of one: the largest upward speed after the
                    // impact is the rebound.
                    let mut rebound: f64 = 0.0;
                    let mut touched = false;
                    for _ in 0..40 {
                        let report = scene.advance(t_c, &FluidSample::default()).unwrap();
                        touched |= report.wall_contacts == 1;
                        if touched {
                            rebound = rebound.max(scene.velocities()[1]);
                            assert_eq!(report.wall_contacts, 1, "left the wall");
                        }
                    }
                    let ratio = rebound / v_in;
                    let overlap = r - scene.positions()[1];
                    println!(
                        "{steps:5} {:7.0} {density:5.0} {e:8.0e} {v_in:11.2} {ratio:13.2e} {:15.3e}",
                        d * 1e6,
                        overlap / d
                    );
                    assert!(touched && overlap > 0.0);
                    worst = worst.max(ratio);
                }
            }
        }
    }
    println!("worst rebound: {worst:.2e} of the impact speed");
    assert!(worst < 1e-2, "rebound {worst}");
}

#[test]
fn an_oblique_impact_slides_then_rolls_along_the_adhesive_wall() {
    // 45 degrees at 0.2 m/s, 10 um, 2500 kg/m^3, E 5e6: the normal part adheres, the
    // tangential part slides under Coulomb friction until the slip is gone, then rolls at
    // 5/7 of it (angular momentum about the contact point is kept by any contact force).
    let (d, v) = (10e-6, 0.2 / 2f64.sqrt());
    let r = 0.5 * d;
    let ball = particle(Vec3::new(0.0, r + 1e-3 * d, 0.0), Vec3::new(v, -v, 0.0), d);
    let mut scene = with_floor(config(2500.0, 5e6, Vec3::zeros()), &[ball]);
    let t_c = contact_time(&scene);
    let mut touched = false;
    for _ in 0..400 {
        let report = scene.advance(t_c, &FluidSample::default()).unwrap();
        touched |= report.wall_contacts == 1;
        if touched {
            assert_eq!(report.wall_contacts, 1, "left the wall");
        }
    }
    let (x, u, w) = (
        scene.positions(),
        scene.velocities(),
        scene.angular_velocities(),
    );
    let arm = x[1];
    let rolling = v / (1.0 + 0.4 * (r / arm).powi(2));
    println!(
        "oblique impact: along the wall {:.6} m/s (5/7 v_t with the arm {rolling:.6}), across {:.1e} m/s, slip {:.1e} m/s, slid {:.3e} m",
        u[0],
        u[1],
        u[0] + w[2] * arm,
        x[0]
    );
    assert!(touched);
    // Measured: 1.6e-3 from 5/7 (the over-damped spring still relaxing), slip 0.85 % of v.
    assert!((u[0] / rolling - 1.0).abs() < 5e-3, "{} vs {rolling}", u[0]);
    assert!(u[1].abs() < 1e-6 * v && (u[0] + w[2] * arm).abs() < 2.5e-2 * v);
}

#[test]
fn a_hit_from_another_particle_knocks_it_off() {
    // A 20 um particle adhered to the floor (dropped at 0.05 m/s, settled); a 10 um one flies
    // along the floor at 0.5 m/s, just clear of it, and hits it below its centre. No gravity:
    // adhesion alone holds it. The hit knocks it off its place: it leaves along the wall at
    // a good part of the momentum it was given. (Lifting it off a flat wall takes an
    // outward speed above sqrt(2 W / m), W the work of the pull chi A over the rest overlap:
    // about 0.06 m/s here, more than this hit's 0.02 m/s across the wall.)
    let (big, small) = (20e-6, 10e-6);
    let (rb, rs) = (0.5 * big, 0.5 * small);
    let target = particle(
        Vec3::new(0.0, rb + 1e-3 * big, 0.0),
        Vec3::new(0.0, -0.05, 0.0),
        big,
    );
    let hitter = particle(
        Vec3::new(-2e-4, 1.1 * rs, 0.0),
        Vec3::new(0.5, 0.0, 0.0),
        small,
    );
    let mut scene = with_floor(config(2500.0, 5e6, Vec3::zeros()), &[target, hitter]);
    let t_c = contact_time(&scene);
    let dt = 10.0 * t_c;
    let mut before = None;
    for _ in 0..200 {
        let (x, v) = (scene.positions().to_vec(), scene.velocities().to_vec());
        scene.advance(dt, &FluidSample::default()).unwrap();
        if before.is_none() && scene.velocities()[0] > 1e-3 {
            before = Some((x, v));
        }
    }
    let (x0, v0) = before.expect("never hit");
    // Before the hit: at rest on the wall, inside it by its adhesion overlap.
    assert!(
        x0[1] < rb && x0[0] == 0.0 && v0[0] == 0.0 && v0[1].abs() < 1e-4,
        "{x0:?} {v0:?}"
    );
    let (x, v) = (scene.positions(), scene.velocities());
    // The hitter's momentum along the wall, shared by both: the target's part of it.
    let shared = 0.5 * (small / big).powi(3) / (1.0 + (small / big).powi(3));
    println!(
        "knock-off: target moved {:.3e} m along the wall (diameter {big:.0e}), at {:.4} m/s ({:.2} of the shared momentum's {:.4} m/s), height {:.4e} m (radius {rb:.0e})",
        x[0],
        v[0],
        v[0] / shared,
        shared,
        x[1]
    );
    assert!(x[0] > big && v[0] > 0.7 * shared, "{x:?} {v:?}");
}
