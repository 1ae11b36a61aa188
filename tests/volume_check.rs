//! The volume check: with the fluid off, the particle volume assigned to cells totals 100 %
//! of the particles' volume, to 1e-12 relative.
//!
//! - Through the public API: random poly-disperse particles are put in random cells of a
//!   mesh with random cell volumes; `Scene::exchange` gives the voidage
//!   `eps = 1 - Vs / Vcell` per cell, and `sum((1 - eps) Vcell)` must equal
//!   `sum(pi d^3 / 6)`. Fluid off (no coupling: no clip, `min_voidage` 0) and, as a
//!   cross-check, coupled with a clip below every cell's voidage.
//! - Through the solver: `cases/ergunBed/volumeCheck` runs demPimpleFoam on the short bed
//!   (from a fresh copy in target/case-runs, as tests/cases.rs does) and checks
//!   `sum((1 - voidage) V)` over the written cells against `N pi d^3 / 6`.

use dem::contact::{Interaction, Material};
use dem::coupling::CellFields;
use dem::drag::{DragModel, Fluid};
use dem::settings::{Config, Coupling, Formulation, ParticleInit};
use dem::{Scene, Vec3};
use proptest::prelude::*;
use rand::{Rng as _, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const RELATIVE: f64 = 1e-12;

/// The bed's generator: ChaCha8, seeded, so a seed gives the same bed everywhere.
struct Rng(ChaCha8Rng);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        self.0.gen()
    }

    /// Uniform in [lo, hi) on a log scale.
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    fn below(&mut self, n: usize) -> usize {
        self.0.gen_range(0..n)
    }
}

fn config(coupling: Option<Coupling>) -> Config {
    let glass = Material {
        density: 2000.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };
    let dry = Interaction {
        restitution: 0.3,
        friction: 0.5,
        cohesion_energy_density: 0.0,
        rolling_friction: 0.0,
    };
    Config {
        material_names: vec!["glass".into()],
        materials: vec![glass],
        wall_material: glass,
        pair: dry,
        wall: dry,
        gravity: Vec3::new(0.0, 0.0, -9.81),
        coupling,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        neighbour_skin: 0.5,
        stepping: Default::default(),
        plane: None,
    }
}

/// A random mesh and particles: `n_cells` cell volumes spread over three decades, `n`
/// particles (at most) of diameters 0.05-3 mm (log-uniform), each put in a random cell that
/// still has room for it (at most 95 % solid; a particle with no room found in 20 tries is
/// dropped, and some cells stay empty). Positions do not matter to the voidage: the cell of
/// each particle is given.
struct Bed {
    particles: Vec<ParticleInit>,
    cells: Vec<i32>,
    volumes: Vec<f64>,
    /// Sum of pi d^3 / 6, m^3.
    solid: f64,
}

fn random_bed(seed: u64, n: usize, n_cells: usize) -> Bed {
    let mut rng = Rng::new(seed);
    let d_max: f64 = 3e-3;
    let v_max = PI / 6.0 * d_max.powi(3);
    // From a few of the largest particles up to a few thousand of them per cell.
    let volumes: Vec<f64> = (0..n_cells)
        .map(|_| rng.log_uniform(3.0 * v_max, 3000.0 * v_max))
        .collect();
    let mut filled = vec![0.0; n_cells];
    let mut particles = Vec::with_capacity(n);
    let mut cells = Vec::with_capacity(n);
    let mut solid = 0.0;
    for _ in 0..20 * n {
        if particles.len() == n {
            break;
        }
        let d = rng.log_uniform(5e-5, d_max);
        let v = PI / 6.0 * d * d * d;
        let Some(cell) = (0..20)
            .map(|_| rng.below(n_cells))
            .find(|&c| filled[c] + v <= 0.95 * volumes[c])
        else {
            continue;
        };
        filled[cell] += v;
        solid += v;
        particles.push(ParticleInit {
            position: Vec3::new(rng.unit(), rng.unit(), rng.unit()),
            velocity: Vec3::zeros(),
            angular_velocity: Vec3::zeros(),
            diameter: d,
            material: 0,
        });
        cells.push(cell as i32);
    }
    Bed {
        particles,
        cells,
        volumes,
        solid,
    }
}

/// Relative error of sum((1 - eps) Vcell) against the particles' volume (scaled down by its
/// round-off floor over RELATIVE when that floor is the larger: a few tiny particles in
/// large cells); also checks the fields the scene returns and that nothing was clipped.
fn volume_error(bed: &Bed, coupling: Option<Coupling>) -> f64 {
    let mut scene = Scene::from_config(config(coupling), &bed.particles);
    scene.cells_mut().copy_from_slice(&bed.cells);
    let n_cells = bed.volumes.len();
    let mut voidage = vec![f64::NAN; n_cells];
    let mut k = vec![f64::NAN; n_cells];
    let mut k_up = vec![Vec3::repeat(f64::NAN); n_cells];
    let clipped = scene
        .exchange(CellFields {
            volumes: &bed.volumes,
            voidage: &mut voidage,
            exchange_coefficient: &mut k,
            exchange_momentum: &mut k_up,
            spread: None,
        })
        .unwrap();
    assert_eq!(
        clipped, 0,
        "no cell is over 95 % solid: nothing may be clipped"
    );
    assert!(voidage.iter().all(|e| (0.0..=1.0).contains(e)));
    // Not advanced: no fluid values, so no exchange.
    assert!(k.iter().all(|x| *x == 0.0) && k_up.iter().all(|x| *x == Vec3::zeros()));
    let in_cells: f64 = voidage
        .iter()
        .zip(&bed.volumes)
        .map(|(e, v)| (1.0 - e) * v)
        .sum();
    let error = (in_cells - bed.solid).abs() / bed.solid;
    // Each cell's (1 - eps) V carries the round-off of eps itself, up to eps_machine V: a
    // tiny particle in a huge cell cannot do better than eps_machine sum(V) / solid.
    let floor = 4.0 * f64::EPSILON * bed.volumes.iter().sum::<f64>() / bed.solid;
    // Scaled so that the limit is RELATIVE, or that floor when it is the larger.
    error * RELATIVE / floor.max(RELATIVE)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn fluid_off_the_cells_hold_all_the_particle_volume(
        seed in any::<u64>(), n in 1usize..4000, n_cells in 1usize..600,
    ) {
        let bed = random_bed(seed, n, n_cells);
        let error = volume_error(&bed, None);
        prop_assert!(error <= RELATIVE, "relative error {:e}", error);
    }

    #[test]
    fn coupled_with_a_clip_below_every_cell_the_volume_is_kept_too(
        seed in any::<u64>(), n in 1usize..4000, n_cells in 1usize..600,
    ) {
        let bed = random_bed(seed, n, n_cells);
        let coupling = Coupling {
            drag: DragModel::ErgunWenYu,
            formulation: Formulation::A,
            fluid: Fluid { density: 10.0, viscosity: 1.5e-3 },
            pressure_gradient_force: true,
            fluid_torque: true,
            // The cells are at most 95 % solid: eps >= 0.05 > the clip.
            min_voidage: 0.01,
            undisturbed_velocity: false,
            depth: 0.0,
        };
        let error = volume_error(&bed, Some(coupling));
        prop_assert!(error <= RELATIVE, "relative error {:e}", error);
    }
}

/// One fixed, large case, with its figures printed (`cargo test --test volume_check -- --nocapture`).
#[test]
fn a_large_poly_disperse_bed_keeps_its_volume() {
    let bed = random_bed(20261213, 20_000, 2000);
    let error = volume_error(&bed, None);
    println!(
        "volume check (Rust API): {} particles in {} cells, solid {:.6e} m^3, relative error {:.3e}",
        bed.particles.len(),
        bed.volumes.len(),
        bed.solid,
        error
    );
    assert!(error <= RELATIVE, "relative error {error:e}");
}

// Through the solver: tests/cases.rs runs cases/ergunBed/volumeCheck.
