//! Injection, aggregates, wall deposits and the particle bookkeeping wired into the scene
//! and the bridge (issue 11 items 8, 10, 11), through the public API: what demCoupling
//! calls each step (inject, record_left / record_lost, check_bookkeeping, aggregates,
//! wall_touching) on a 2D scene like foamFouling's (the 0.5 mm cell, 0.05 mm deep).

use dem::aggregates::ALONE;
use dem::bridge::ffi::InjectorSettings;
use dem::bridge::{config, injection};
mod common;

use common::{foulant_2d, DEPTH, MM};
use dem::injection::{released_by, DiameterDistribution, InjectionSettings};
use dem::settings::ParticleInit;
use dem::{FluidSample, Scene, Vec3};

/// A dry 2D scene (mid-plane z = DEPTH / 2) of case 3A's foulant and interactions, without
/// the air: the wiring is under test, not the drag.
fn scene_2d(initial: &[ParticleInit]) -> Scene {
    let config = foulant_2d();
    Scene::from_config(config, initial)
}

/// The top face y = 0.25 mm of the cell as flat arrays: two triangles, outward normal +y.
fn top_patch() -> (Vec<f64>, Vec<u32>, Vec<f64>) {
    let (h, z) = (0.25 * MM, DEPTH);
    let points = vec![h, h, 0.0, -h, h, 0.0, -h, h, z, h, h, z];
    (
        points,
        vec![0, 1, 2, 0, 2, 3],
        vec![0.0, 1.0, 0.0, 0.0, 1.0, 0.0],
    )
}

fn injector(rate: f64, start: f64, end: f64) -> InjectionSettings {
    InjectionSettings {
        name: "top".into(),
        patch: "top".into(),
        start,
        end,
        rate,
        velocity: Vec3::new(0.0, -0.01, 0.0),
        material: 0,
        diameter: DiameterDistribution::Normal {
            mean: 10e-6,
            standard_deviation: 5e-6,
            min: 5e-6,
            max: 20e-6,
        },
        seed: 1,
    }
}

fn ball(x: f64, y: f64, d: f64) -> ParticleInit {
    ParticleInit {
        position: Vec3::new(x, y, 0.5 * DEPTH),
        velocity: Vec3::zeros(),
        angular_velocity: Vec3::zeros(),
        diameter: d,
        material: 0,
    }
}

#[test]
fn an_empty_scene_fills_from_its_injector_on_the_mid_plane_and_keeps_the_books() {
    let mut scene = scene_2d(&[]);
    let (points, triangles, normals) = top_patch();
    scene
        .add_injector(injector(1000.0, 0.1, 0.13), &points, &triangles, &normals)
        .unwrap();
    // dt 1e-4 summed as OpenFOAM's Time does, 0.095 to 0.135 s
    let (mut t, dt) = (0.095f64, 1e-4);
    let mut added = 0;
    for _ in 0..400 {
        let t_from = t;
        t += dt;
        scene.advance(dt, &FluidSample::default()).unwrap();
        added += scene.inject(t_from, t).unwrap();
        scene.check_bookkeeping().unwrap();
    }
    let want = released_by(1000.0, 0.1, 0.13, t) as usize;
    assert_eq!((added, want), (30, 30));
    assert_eq!(scene.size(), 30);
    assert_eq!(scene.bookkeeping().injected, 30);
    // On the mid-plane, moving in it, inside the cell, new particles without a cell
    let p = scene.particles();
    for i in 0..p.len() {
        assert_eq!(p.x[i].z, 0.5 * DEPTH, "particle {i} off the mid-plane");
        assert_eq!(p.v[i].z, 0.0, "particle {i} moves across the plane");
        assert!(p.x[i].y < 0.25 * MM && p.x[i].x.abs() < 0.25 * MM);
    }
    assert!(scene.cells().iter().all(|&c| c == -1));

    // Two leave by the bottom (the solver's locate marks them, leave() counts them)
    scene.cells_mut().fill(3);
    scene.cells_mut()[..2].fill(-1);
    scene.record_left("bottom", 2);
    assert_eq!(scene.remove_lost(), 2);
    scene.check_bookkeeping().unwrap();
    // A miscount is caught, naming every term
    scene.record_lost(1);
    let err = scene.check_bookkeeping().unwrap_err();
    assert!(
        err.contains("injected 30") && err.contains("bottom 2") && err.contains("lost 1"),
        "{err}"
    );
}

#[test]
fn touching_particles_form_aggregates_and_wall_touches_are_flagged() {
    // A chain of three 10 um particles overlapping by 0.1 um, one apart, one on the floor.
    let d = 10e-6;
    let step = d - 0.1e-6;
    let mut scene = scene_2d(&[
        ball(0.0, 1e-4, d),
        ball(step, 1e-4, d),
        ball(2.0 * step, 1e-4, d),
        ball(5.0 * d, 1e-4, d),
        ball(-5.0 * d, 0.5 * d - 0.1e-6, d),
    ]);
    let mut pairs = scene.touching_pairs();
    pairs.sort();
    assert_eq!(pairs, vec![(0, 1), (1, 2)]);
    let a = scene.aggregates();
    assert_eq!(a.label, vec![0, 0, 0, ALONE, ALONE]);
    assert_eq!((a.count, a.particles, a.largest), (1, 3, 3));

    // The floor y = 0 under particle 4: flagged after a step, the others not
    let l = 1e-3;
    let floor = [-l, 0.0, -l, l, 0.0, -l, l, 0.0, l, -l, 0.0, l];
    scene.set_walls(&floor, &[0, 1, 2, 0, 2, 3]).unwrap();
    scene.advance(1e-6, &FluidSample::default()).unwrap();
    assert_eq!(
        scene.wall_touching(),
        vec![false, false, false, false, true]
    );
}

/// The injection entry as demCoupling hands it over; NaN: the keyword was not given.
fn entry() -> InjectorSettings {
    InjectorSettings {
        name: "top".into(),
        patch: "top".into(),
        start: 0.1,
        end: 1.0,
        rate: 250.0,
        velocity: [0.0; 3],
        material: "glass".into(),
        seed: 1,
        size_type: "normal".into(),
        diameter: f64::NAN,
        min: 5e-6,
        max: 20e-6,
        mean: 10e-6,
        standard_deviation: 5e-6,
    }
}

fn error_of(change: impl FnOnce(&mut InjectorSettings)) -> String {
    let c = config(&example_settings()).unwrap();
    let mut s = entry();
    change(&mut s);
    injection(&c, &s).unwrap_err()
}

fn example_settings() -> dem::bridge::ffi::Settings {
    use dem::bridge::ffi::{InteractionSettings, MaterialSettings, Settings};
    let i = InteractionSettings {
        restitution: 0.5,
        friction: 0.3,
        cohesion_energy_density: 0.0,
        rolling_friction: 0.0,
    };
    Settings {
        materials: vec![MaterialSettings {
            name: "glass".into(),
            density: 2500.0,
            youngs_modulus: 5e6,
            poisson_ratio: 0.45,
        }],
        wall_material: "glass".into(),
        pair_interaction: i,
        wall_interaction: i,
        gravity: [0.0, -9.81, 0.0],
        fluid_coupling: false,
        drag_model: "none".into(),
        formulation: "A".into(),
        undisturbed_velocity: "none".into(),
        pressure_gradient_force: false,
        fluid_torque: false,
        fluid_density: 1.0,
        fluid_viscosity: 1.0,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        min_voidage: 0.3,
        neighbour_skin: 0.5,
        multi_rate: true,
        restitution_tolerance: 0.0,
        empty_direction: [0.0; 3],
        mid_plane: 0.0,
        mesh_depth: 0.0,
    }
}

#[test]
fn each_bad_injection_entry_names_its_keyword() {
    let c = config(&example_settings()).unwrap();
    let s = injection(&c, &entry()).unwrap();
    assert_eq!(
        s.diameter,
        DiameterDistribution::Normal {
            mean: 10e-6,
            standard_deviation: 5e-6,
            min: 5e-6,
            max: 20e-6
        }
    );
    let starts = |e: String, key: &str| assert!(e.starts_with(key), "{e}");
    starts(
        error_of(|s| s.material = "sand".into()),
        "injection/top/material = sand: unknown material",
    );
    starts(
        error_of(|s| s.size_type = "gamma".into()),
        "injection/top/sizeDistribution/type = gamma",
    );
    starts(
        error_of(|s| s.mean = f64::NAN),
        "injection/top/sizeDistribution/mean: missing",
    );
    starts(
        error_of(|s| s.size_type = "fixed".into()),
        "injection/top/sizeDistribution/diameter: missing",
    );
    starts(error_of(|s| s.rate = -1.0), "injection/top/rate");
    starts(error_of(|s| s.end = 0.05), "injection/top/end");
    starts(
        error_of(|s| s.velocity[1] = f64::NAN),
        "injection/top/velocity",
    );
    starts(
        error_of(|s| s.min = 30e-6),
        "injection/top/sizeDistribution/",
    );
}
