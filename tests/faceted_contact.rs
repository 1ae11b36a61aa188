//! Issue 11 item 6 through the public Scene API: a cohesive particle on a faceted ligament
//! (the seed's 0.175 mm cylinder as 48 flat facets, axis along z, gravity -y) keeps one
//! continuous contact with the surface across the facet edges, and where cohesion beats
//! gravity it rolls right round the ligament without dropping off at an edge.
//!
//! The wall contacts seen by the scene are queried again at every output step from a
//! `WallMesh` of the same triangles: one contact, one feature key for the whole surface, and
//! the overlap it has.

use dem::contact::{hertz, Interaction, Material, PairLaw};
use dem::settings::{Config, ParticleInit};
use dem::walls::{WallContact, WallMesh};
use dem::{FluidSample, Scene, Vec3};
use std::f64::consts::PI;

/// The seed's ligament: diameter 0.175 mm, 0.05 mm deep (z in +-0.025 mm); 48 facets
/// (32 and 64 also run).
const LIGAMENT_D: f64 = 0.175e-3;
const FACETS: u32 = 48;
const HALF_DEPTH: f64 = 0.025e-3;
/// Particle: d = 10 um, 1250 kg/m^3 (seed case 3A).
const D: f64 = 10e-6;
const CHI: f64 = 5e4;
const G: f64 = 9.81;
/// Speed along the surface at the start, m/s: small beside the ~0.05 m/s of the bottom.
const V0: f64 = 0.01;
/// Output step, s: the centre moves at most ~0.1 um a step, a fifth of its 0.65 um arc
/// around each facet edge, so every edge is seen from before, on and after it.
const DT: f64 = 2e-6;

const PARTICLE: Material = Material {
    density: 1250.0,
    youngs_modulus: 5e6,
    poisson_ratio: 0.45,
};

fn config(chi: f64) -> Config {
    let contact = Interaction {
        restitution: 0.5,
        friction: 0.3,
        cohesion_energy_density: chi,
        rolling_friction: 0.0,
    };
    Config {
        material_names: vec!["particle".into()],
        materials: vec![PARTICLE],
        wall_material: PARTICLE,
        pair: contact,
        wall: contact,
        gravity: Vec3::new(0.0, -G, 0.0),
        coupling: None,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        neighbour_skin: 0.5,
        stepping: Default::default(),
        plane: None,
    }
}

/// The ligament's side as `facets` facets: point 2k at angle 2 pi k / facets and z = -half
/// depth, 2k + 1 at +half depth; each facet split along a diagonal.
fn ligament(facets: u32) -> (Vec<f64>, Vec<u32>) {
    let rc = 0.5 * LIGAMENT_D;
    let mut points = Vec::new();
    for k in 0..facets {
        let a = 2.0 * PI * k as f64 / facets as f64;
        for z in [-HALF_DEPTH, HALF_DEPTH] {
            points.extend([rc * a.cos(), rc * a.sin(), z]);
        }
    }
    let mut triangles = Vec::new();
    for k in 0..facets {
        let (b0, t0) = (2 * k, 2 * k + 1);
        let (b1, t1) = (2 * ((k + 1) % facets), 2 * ((k + 1) % facets) + 1);
        triangles.extend([b0, b1, t1, b0, t1, t0]);
    }
    (points, triangles)
}

fn mass() -> f64 {
    PARTICLE.density * PI / 6.0 * D * D * D
}

/// Net normal force of the contact at overlap delta (Hertz minus cohesion), N.
fn normal_force(chi: f64, delta: f64) -> f64 {
    let law = PairLaw::new(&PARTICLE, &PARTICLE, &config(chi).wall);
    let r = 0.5 * D;
    let k = hertz::stiffness(law.normal.e_star, r);
    k * delta.powf(1.5) - chi * PI * (r * r - (r - delta) * (r - delta))
}

/// The overlap where the contact pushes out with `load`, N (bisection on the branch past
/// the force's minimum).
fn overlap_under(chi: f64, load: f64) -> f64 {
    let (mut lo, mut hi) = (pull_off(chi).0, 0.1 * D);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if normal_force(chi, mid) < load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The overlap of the most tensile normal force and that force (the quasi-static pull-off
/// force), N: the most the contact can hold against gravity and the centripetal need.
fn pull_off(chi: f64) -> (f64, f64) {
    let samples = 100_000;
    (1..samples)
        .map(|s| {
            let delta = 1e-2 * D * s as f64 / samples as f64;
            (delta, -normal_force(chi, delta))
        })
        .fold((0.0, 0.0), |best, x| if x.1 > best.1 { x } else { best })
}

/// What one run measured.
#[derive(Debug)]
struct Run {
    /// Angle turned about the ligament's axis (clockwise), rad.
    turned: f64,
    /// Angle turned when the contact was first lost, rad.
    separated_at: Option<f64>,
    min_overlap: f64,
    max_overlap: f64,
    /// Facet edges crossed, each seen before, on and after.
    edges_crossed: usize,
    /// Distinct feature keys met.
    keys: Vec<u64>,
    /// Steps whose scene reported a wall contact count other than 1.
    other_counts: usize,
    max_speed: f64,
    /// Largest slip speed at the contact point over the speed (rolling: ~0).
    max_slip: f64,
    steps: usize,
}

/// Starts the particle half a facet clockwise of the top (the middle of the facet just past
/// the top vertex), resting at the overlap its weight gives, rolling clockwise at V0; runs
/// until it has turned `turn` or lost the wall.
fn roll(facets: u32, chi: f64, turn: f64, max_time: f64) -> Run {
    assert_eq!(facets % 4, 0, "a vertex on top");
    let (points, triangles) = ligament(facets);
    let r = 0.5 * D;
    let m = mass();
    let facet = 2.0 * PI / facets as f64;
    let start = (facets / 4) as f64 * facet - 0.5 * facet;
    let n = Vec3::new(start.cos(), start.sin(), 0.0);
    let apothem = 0.5 * LIGAMENT_D * (0.5 * facet).cos();
    let delta = overlap_under(chi, m * G * n.y);
    let arm = r - delta;
    let v = Vec3::new(n.y, -n.x, 0.0) * V0;
    let ball = ParticleInit {
        position: n * (apothem + arm),
        velocity: v,
        angular_velocity: n.cross(&v) / arm,
        diameter: D,
        material: 0,
    };
    let mut scene = Scene::from_config(config(chi), &[ball]);
    scene.set_walls(&points, &triangles).unwrap();
    let pts: Vec<Vec3> = points
        .chunks_exact(3)
        .map(|p| Vec3::new(p[0], p[1], p[2]))
        .collect();
    let tris: Vec<[u32; 3]> = triangles
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let mesh = WallMesh::new(pts, tris, 2.0 * D).unwrap();

    let angle = |x: &[f64]| x[1].atan2(x[0]);
    let mut run = Run {
        turned: 0.0,
        separated_at: None,
        min_overlap: f64::INFINITY,
        max_overlap: 0.0,
        edges_crossed: 0,
        keys: Vec::new(),
        other_counts: 0,
        max_speed: 0.0,
        max_slip: 0.0,
        steps: 0,
    };
    let mut last_angle = start;
    // Where the contact is: 0 on a face (normal = the facet's), 1 around an edge.
    let mut phase: Vec<(u32, bool)> = Vec::new();
    let mut touches: Vec<WallContact> = Vec::new();
    while run.turned < turn && (run.steps as f64) * DT < max_time {
        let report = scene.advance(DT, &FluidSample::default()).unwrap();
        run.steps += 1;
        let (x, vel, w) = (
            scene.positions(),
            scene.velocities(),
            scene.angular_velocities(),
        );
        let a = angle(x);
        run.turned += (last_angle - a + PI).rem_euclid(2.0 * PI) - PI;
        last_angle = a;
        if report.wall_contacts != 1 {
            run.other_counts += 1;
        }
        let centre = Vec3::new(x[0], x[1], x[2]);
        mesh.contacts(centre, r, &mut touches);
        if touches.len() != 1 {
            run.separated_at.get_or_insert(run.turned);
            break;
        }
        let c = touches[0];
        run.min_overlap = run.min_overlap.min(c.overlap);
        run.max_overlap = run.max_overlap.max(c.overlap);
        if !run.keys.contains(&c.feature) {
            run.keys.push(c.feature);
        }
        let (v, w) = (
            Vec3::new(vel[0], vel[1], vel[2]),
            Vec3::new(w[0], w[1], w[2]),
        );
        run.max_speed = run.max_speed.max(v.norm());
        let slip = v - w.cross(&c.normal) * (r - c.overlap);
        run.max_slip = run.max_slip.max(slip.norm() / v.norm());
        // The facet the normal belongs to, or the edge it turns around.
        let na = c.normal.y.atan2(c.normal.x);
        let facet_index = ((na / facet - 0.5).round().rem_euclid(facets as f64)) as u32;
        let facet_normal = (facet_index as f64 + 0.5) * facet;
        let on_face = (na - facet_normal).sin().abs() < 1e-9;
        let edge = if on_face {
            facet_index
        } else {
            ((na / facet).round().rem_euclid(facets as f64)) as u32
        };
        if phase.last() != Some(&(edge, on_face)) {
            phase.push((edge, on_face));
        }
    }
    // An edge crossed: face k, edge k, face k - 1 (edge k joins facets k - 1 and k).
    run.edges_crossed = phase
        .windows(3)
        .filter(|w| {
            let ((f0, a), (e, b), (f1, c)) = (w[0], w[1], w[2]);
            a && !b && c && e == f0 && (f1 + 1) % facets == f0
        })
        .count();
    run
}

#[test]
fn cohesive_particle_rolls_round_a_faceted_ligament_on_one_contact() {
    let m = mass();
    let r = 0.5 * D;
    let delta_top = overlap_under(CHI, m * G);
    let (delta_pull, pull) = pull_off(CHI);
    let delta_free = overlap_under(CHI, 0.0);
    println!(
        "delta_eq {delta_free:.4e} m (no load), {delta_top:.4e} m (weight); chi pi R delta_eq / (m g) = {:.0}; pull-off {pull:.3e} N at {delta_pull:.3e} m = {:.0} m g",
        CHI * PI * r * delta_free / (m * G),
        pull / (m * G),
    );
    for facets in [32, FACETS, 64] {
        let run = roll(facets, CHI, 2.0 * PI, 0.05);
        let centripetal = run.max_speed * run.max_speed / (r - run.max_overlap);
        let need = m * (G + centripetal);
        let variation = (run.max_overlap - run.min_overlap) / delta_top;
        println!("{facets} facets: {run:?}");
        println!(
            "{facets} facets: largest need m (g + v^2 / (r - delta)) {need:.3e} N: pull-off margin {:.1}; overlap {:.4e}..{:.4e} m: variation {variation:.3e} of delta_eq, lowest {:.4} delta_eq; edges crossed {}; keys {}; max slip / speed {:.2e}; {} steps",
            pull / need,
            run.min_overlap,
            run.max_overlap,
            run.min_overlap / delta_top,
            run.edges_crossed,
            run.keys.len(),
            run.max_slip,
            run.steps
        );
        // Cohesion beats gravity and the centripetal need of the arcs round the edges
        // (measured margin 18 at 48 facets).
        assert!(pull > 6.0 * need, "pull-off {pull} vs need {need}");
        assert_eq!(run.separated_at, None, "{run:?}");
        assert!(run.turned >= 2.0 * PI, "{run:?}");
        // One contact at every step (the scene's count and the mesh's own query), one key.
        assert_eq!(run.other_counts, 0);
        assert_eq!(run.keys.len(), 1, "{:?}", run.keys);
        // Every facet edge crossed once, each seen before, on and after it with the same key.
        assert_eq!(run.edges_crossed, facets as usize, "{run:?}");
        // The overlap stays within 2.5 % of delta_eq (measured at 48 facets; 2.1 % below it
        // at the fastest arcs): the contact never comes near separating.
        assert!(run.min_overlap > 0.95 * delta_top, "{run:?}");
        assert!(
            variation < 0.06,
            "overlap varies by {variation} of delta_eq"
        );
        // Rolling, not sliding, over every edge (measured 5.9e-3 at 48 facets).
        assert!(run.max_slip < 0.02, "{run:?}");
    }
}

/// The control: without cohesion the same particle flies off at the first facet edge it
/// meets, as in DPMFoam: round an edge the centre turns on an arc of radius r - delta, and
/// V0^2 / (r - delta) = 20 m/s^2 is more than gravity can bend it (g = 9.81).
#[test]
fn without_cohesion_the_particle_flies_off_at_the_first_edge() {
    let run = roll(FACETS, 0.0, 2.0 * PI, 0.05);
    println!("{run:?}");
    let left = run.separated_at.expect("stayed on without cohesion");
    // Started 3.75 degrees past the top; the first edge is 7.5 degrees past it.
    let from_top = left.to_degrees() + 3.75;
    println!("left at {from_top:.2} degrees from the top (first edge at 7.5)");
    assert!((from_top - 7.5).abs() < 0.5, "{from_top}");
    assert_eq!(run.keys.len(), 1);
}
