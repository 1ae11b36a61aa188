//! The seed's validation (section 3.1) at the DEM level: a 6 mm Teflon bead (2150 kg/m^3)
//! released from rest at the centre of a 120 mm air-filled cube onto a soda-glass floor,
//! restitution 0.8, no friction. Rebound heights and impact times against the ballistic
//! reference with e = 0.8, and with air drag integrated accurately (RK4, Schiller-Naumann).

use dem::bridge::{ffi, new_scene};
use dem::drag::schiller_naumann_cd;
use dem::{FluidSample, Vec3};

const D: f64 = 6e-3;
const RHO_P: f64 = 2150.0;
const RHO_F: f64 = 1.2;
const MU: f64 = 1.8e-5;
const G: f64 = 9.81;
const E: f64 = 0.8;
const H0: f64 = 0.06;

fn settings(drag: bool) -> ffi::Settings {
    ffi::Settings {
        materials: vec![
            ffi::MaterialSettings {
                name: "teflon".into(),
                density: RHO_P,
                youngs_modulus: 0.5e9,
                poisson_ratio: 0.46,
            },
            ffi::MaterialSettings {
                name: "sodaGlass".into(),
                density: 2500.0,
                youngs_modulus: 70e9,
                poisson_ratio: 0.22,
            },
        ],
        wall_material: "sodaGlass".into(),
        pair_interaction: ffi::InteractionSettings {
            restitution: E,
            friction: 0.0,
            cohesion_energy_density: 0.0,
            rolling_friction: 0.0,
        },
        wall_interaction: ffi::InteractionSettings {
            restitution: E,
            friction: 0.0,
            cohesion_energy_density: 0.0,
            rolling_friction: 0.0,
        },
        gravity: [0.0, -G, 0.0],
        fluid_coupling: drag,
        drag_model: if drag { "SchillerNaumann" } else { "none" }.into(),
        formulation: "A".into(),
        pressure_gradient_force: false,
        fluid_torque: false,
        fluid_density: RHO_F,
        fluid_viscosity: MU,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        min_voidage: 0.3,
        undisturbed_velocity: "none".into(),
        neighbour_skin: 0.5,
        multi_rate: true,
        restitution_tolerance: 0.0,
        empty_direction: [0.0; 3],
        mid_plane: 0.0,
        mesh_depth: 0.0,
    }
}

/// Height of the centre above the floor and vertical velocity, sampled every `dt`.
fn simulate(drag: bool, t_end: f64, dt: f64) -> Vec<(f64, f64, f64)> {
    let bead = ffi::ParticleSettings {
        position: [0.06, H0, 0.06],
        velocity: [0.0; 3],
        angular_velocity: [0.0; 3],
        diameter: D,
        material: "teflon".into(),
    };
    let mut scene = new_scene(&settings(drag), &vec![bead]).unwrap();
    // The floor y = 0 as two triangles.
    let points = [
        0.0, 0.0, 0.0, 0.12, 0.0, 0.0, 0.12, 0.0, 0.12, 0.0, 0.0, 0.12,
    ];
    scene.set_walls(&points, &[0, 1, 2, 0, 2, 3]).unwrap();
    // Air at rest: the fluid velocity and voidage at the bead (uncoupled: nothing).
    let (u, eps) = ([Vec3::zeros()], [1.0]);
    let fluid = if drag {
        FluidSample {
            velocity: &u,
            voidage: &eps,
            ..FluidSample::default()
        }
    } else {
        FluidSample::default()
    };
    let mut samples = vec![(0.0, H0, 0.0)];
    let steps = (t_end / dt).round() as usize;
    for k in 1..=steps {
        scene.advance(dt, &fluid).unwrap();
        samples.push((k as f64 * dt, scene.positions()[1], scene.velocities()[1]));
    }
    samples
}

/// Reference: a point mass with the bead's radius, gravity and optional Schiller-Naumann
/// drag (RK4, 1 us), bouncing with v -> -e v when the centre reaches y = r.
fn reference(drag: bool, bounces: usize) -> (Vec<f64>, Vec<f64>) {
    let r = 0.5 * D;
    let accel = |v: f64| {
        let mut a = -G;
        if drag {
            let re = RHO_F * v.abs() * D / MU;
            if re > 0.0 {
                a -= 0.75 * schiller_naumann_cd(re) * RHO_F * v.abs() * v / (RHO_P * D);
            }
        }
        a
    };
    let (mut y, mut v, mut t, h) = (H0, 0.0f64, 0.0, 1e-6);
    let (mut impacts, mut apexes) = (Vec::new(), Vec::new());
    while impacts.len() < bounces {
        let (y0, v0) = (y, v);
        let k1 = (v, accel(v));
        let k2 = (v + 0.5 * h * k1.1, accel(v + 0.5 * h * k1.1));
        let k3 = (v + 0.5 * h * k2.1, accel(v + 0.5 * h * k2.1));
        let k4 = (v + h * k3.1, accel(v + h * k3.1));
        y += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        t += h;
        if v0 > 0.0 && v <= 0.0 {
            apexes.push(y0.max(y));
        }
        if y <= r && v < 0.0 {
            // Impact between the two samples: interpolate its time, reflect.
            let s = (y0 - r) / (y0 - y);
            impacts.push(t - h + s * h);
            y = r;
            v = -E * (v0 + s * (v - v0));
        }
    }
    (impacts, apexes)
}

/// Impact times (velocity turning from down to up at the floor) and rebound apexes.
fn events(samples: &[(f64, f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let (mut impacts, mut apexes) = (Vec::new(), Vec::new());
    for w in samples.windows(2) {
        let ((t0, y0, v0), (t1, y1, v1)) = (w[0], w[1]);
        if v0 < 0.0 && v1 >= 0.0 && y1 < 0.6 * D {
            // Contact lasts ~20 us, far below the sample step: take its middle.
            impacts.push(0.5 * (t0 + t1));
        }
        if v0 > 0.0 && v1 <= 0.0 {
            apexes.push(y0.max(y1));
        }
    }
    (impacts, apexes)
}

fn check(drag: bool) {
    let (ref_impacts, ref_apexes) = reference(drag, 5);
    let samples = simulate(drag, ref_impacts[4] + 0.01, 1e-4);
    let (impacts, apexes) = events(&samples);
    assert!(
        impacts.len() >= 5 && apexes.len() >= 4,
        "impacts {impacts:?} apexes {apexes:?}"
    );
    let r = 0.5 * D;
    println!("drag {drag}: bounce, impact time (s) sim/ref, rebound height (m) sim/ref");
    // Gravity acts during the ~0.1 ms contact: the rebound loses g t_c against the
    // instantaneous-impact reference, about -0.25% in height at every resolution.
    for k in 0..4 {
        let height_error = (apexes[k] - ref_apexes[k]) / (ref_apexes[k] - r);
        let time_error = impacts[k + 1] - ref_impacts[k + 1];
        println!(
            "  {}: {:.5} / {:.5} ({:+.1e} s), {:.5} / {:.5} ({:+.2}%)",
            k + 1,
            impacts[k + 1],
            ref_impacts[k + 1],
            time_error,
            apexes[k],
            ref_apexes[k],
            100.0 * height_error
        );
        // Each flight's duration (impact to impact) within 1%; the sampling adds 1e-4 s.
        let flight = impacts[k + 1] - impacts[k];
        let ref_flight = ref_impacts[k + 1] - ref_impacts[k];
        let flight_error = flight / ref_flight - 1.0;
        assert!(
            flight_error.abs() < 0.01,
            "flight {} off by {}%",
            k + 1,
            100.0 * flight_error
        );
        // Heights compound every bounce's error: each bounce's own restitution within 1%,
        // the heights within 2%.
        let previous = if k == 0 { H0 } else { apexes[k - 1] };
        let restitution = ((apexes[k] - r) / (previous - r)).sqrt();
        let ref_previous = if k == 0 { H0 } else { ref_apexes[k - 1] };
        let ref_restitution = ((ref_apexes[k] - r) / (ref_previous - r)).sqrt();
        let restitution_error = restitution / ref_restitution - 1.0;
        println!(
            "     restitution of this bounce {restitution:.5} / {ref_restitution:.5} ({:+.2}%)",
            100.0 * restitution_error
        );
        assert!(
            restitution_error.abs() < 0.01,
            "bounce {} restitution off by {}%",
            k + 1,
            100.0 * restitution_error
        );
        assert!(
            height_error.abs() < 0.02,
            "rebound {} height off by {}%",
            k + 1,
            100.0 * height_error
        );
    }
}

#[test]
fn rebounds_match_ballistic_reference_with_restitution() {
    check(false);
}

#[test]
fn rebounds_in_air_match_reference_with_drag() {
    check(true);
}

#[test]
fn air_drag_lowers_rebounds_by_a_fraction_of_a_percent() {
    let (_, dry) = reference(false, 3);
    let (_, wet) = reference(true, 3);
    let r = 0.5 * D;
    let effect = 1.0 - (wet[0] - r) / (dry[0] - r);
    assert!(effect > 1e-4 && effect < 1e-2, "drag effect {effect}");
}
