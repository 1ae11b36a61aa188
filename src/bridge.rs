//! The only door between OpenFOAM (C++) and the DEM (Rust): nothing else in the crate sees
//! an `ffi` type.
//!
//! Settings cross once as shared structs and are converted here into the crate's own typed
//! [`Config`] (names parsed into enums, every value checked, errors naming the
//! demProperties keyword). Arrays cross as slices over OpenFOAM's own field storage (a
//! `vectorField` is `3 n` contiguous doubles), gathered here into [`FluidSample`] and
//! [`CellFields`]; the scene stays an opaque `Box`. Each operation has one name on both
//! sides (`advance`, `remove_lost`, `exchange`, ...). Every call that can fail returns
//! `Result`, and every body runs inside `catch_unwind`, so neither a bad input nor a bug
//! takes the solver down without a message.

use crate::contact::{Interaction, Material};
use crate::coupling::{CellFields, FluidSample, Spread};
use crate::drag::{DragModel, Fluid};
use crate::injection::{DiameterDistribution, InjectionSettings};
use crate::particles::{vectors, vectors_mut};
use crate::report;
use crate::scene::Scene;
use crate::settings::{
    finite_vector, non_negative, positive, Checked, Config, Coupling, Formulation, ParticleInit,
    Plane, Stepping,
};
use crate::Vec3;
use std::panic::{catch_unwind, AssertUnwindSafe};

#[cxx::bridge(namespace = "dem")]
pub mod ffi {
    /// One entry of `materials` in constant/demProperties.
    #[derive(Clone, Debug)]
    pub struct MaterialSettings {
        pub name: String,
        /// kg/m^3
        pub density: f64,
        /// Pa
        pub youngs_modulus: f64,
        /// -
        pub poisson_ratio: f64,
    }

    /// `pairInteraction` or `wallInteraction`.
    #[derive(Clone, Copy, Debug)]
    pub struct InteractionSettings {
        /// Normal coefficient of restitution, in (0, 1]; at walls also 0, the adhesive wall
        /// (hertz.rs).
        pub restitution: f64,
        /// Coulomb friction coefficient, >= 0.
        pub friction: f64,
        /// Cohesion energy density chi (seed eq. 6), J/m^3, >= 0; 0 switches cohesion off.
        pub cohesion_energy_density: f64,
        /// Rolling friction coefficient mu_r, >= 0; 0 switches rolling resistance off.
        pub rolling_friction: f64,
    }

    /// One entry of `particles` in constant/demProperties.
    #[derive(Clone, Debug)]
    pub struct ParticleSettings {
        /// m
        pub position: [f64; 3],
        /// m/s
        pub velocity: [f64; 3],
        /// rad/s
        pub angular_velocity: [f64; 3],
        /// m
        pub diameter: f64,
        pub material: String,
    }

    /// Everything the DEM needs, read once from constant/demProperties (and transportProperties, g).
    #[derive(Clone, Debug)]
    pub struct Settings {
        pub materials: Vec<MaterialSettings>,
        pub wall_material: String,
        pub pair_interaction: InteractionSettings,
        pub wall_interaction: InteractionSettings,
        /// m/s^2
        pub gravity: [f64; 3],
        /// false: DEM only, no drag and no exchange fields.
        pub fluid_coupling: bool,
        /// `none`, `SchillerNaumann` or `ErgunWenYu`.
        pub drag_model: String,
        /// `A` (fluid carries eps grad p, the seed) or `B` (DPMFoam's).
        pub formulation: String,
        /// Buoyancy + pressure-gradient force -V rho_f (grad p + g) on the particles.
        pub pressure_gradient_force: bool,
        /// Stokes rotational drag T = pi mu d^3 (curl(u)/2 - omega).
        pub fluid_torque: bool,
        /// kg/m^3
        pub fluid_density: f64,
        /// Dynamic viscosity, Pa s.
        pub fluid_viscosity: f64,
        /// Sub-steps per Hertz contact duration.
        pub collision_resolution_steps: f64,
        /// Floor of the approach speed used in the Hertz contact time, m/s.
        pub min_impact_velocity: f64,
        /// Lower clip of the cell voidage.
        pub min_voidage: f64,
        /// coupling/undisturbedVelocity: EsmailyHorwitz or none.
        pub undisturbed_velocity: String,
        /// Verlet skin as a fraction of the largest diameter.
        pub neighbour_skin: f64,
        /// Fine sub-steps only for the particles in reach of a contact.
        pub multi_rate: bool,
        /// Steps a contact from this restitution error instead (0: none).
        pub restitution_tolerance: f64,
        /// A 2D mesh's empty direction (its `empty` patches' normal); zero for 3D.
        pub empty_direction: [f64; 3],
        /// The mid-plane's position along the unit `empty_direction`, m (2D only).
        pub mid_plane: f64,
        /// A 2D mesh's depth along `empty_direction`, m (2D only).
        pub mesh_depth: f64,
    }

    /// What one `advance` did, for the log and postProcessing/dem/<t>/dem.dat.
    #[derive(Clone, Copy, Debug, Default)]
    pub struct StepReport {
        pub particles: usize,
        pub substeps: usize,
        /// Particles that took the `substeps` (multi-rate: the others took one step).
        pub fine_particles: usize,
        /// Translational + rotational, J.
        pub kinetic_energy: f64,
        /// Largest overlap over its pair's smaller diameter, during the step.
        pub max_overlap_by_diameter: f64,
        pub contacts: usize,
        pub wall_contacts: usize,
    }

    /// One entry of `injection` in constant/demProperties (injection/mod.rs).
    #[derive(Clone, Debug)]
    pub struct InjectorSettings {
        /// The entry's name under `injection`.
        pub name: String,
        /// The boundary patch it injects from.
        pub patch: String,
        /// s
        pub start: f64,
        /// s (`end`, or `start + duration`; infinite when neither is given)
        pub end: f64,
        /// Particles per second.
        pub rate: f64,
        /// m/s
        pub velocity: [f64; 3],
        pub material: String,
        pub seed: u64,
        /// sizeDistribution/type: fixed, uniform, normal or logNormal.
        pub size_type: String,
        /// sizeDistribution/{diameter, min, max, mean, standardDeviation}, m; NaN when
        /// absent (the type's own keywords must be given).
        pub diameter: f64,
        pub min: f64,
        pub max: f64,
        pub mean: f64,
        pub standard_deviation: f64,
    }

    /// The aggregates now (aggregates.rs): groups of two or more particles in contact.
    #[derive(Clone, Debug, Default)]
    pub struct AggregateReport {
        pub count: usize,
        /// Particles in aggregates.
        pub particles: usize,
        pub largest: usize,
        pub mean_size: f64,
        /// Per particle: the smallest global id of its aggregate, -1 alone.
        pub label: Vec<i64>,
    }

    extern "Rust" {
        type Scene;

        /// Validates the settings (an error names the demProperties keyword) and builds the scene.
        fn new_scene(settings: &Settings, particles: &Vec<ParticleSettings>) -> Result<Box<Scene>>;
        /// Wall triangles: `points` 3 doubles a point, `triangles` 3 point indices a triangle.
        fn set_walls(scene: &mut Scene, points: &[f64], triangles: &[u32]) -> Result<()>;
        /// The active models, one line each, for the solver log.
        fn describe(self: &Scene) -> String;
        fn size(self: &Scene) -> usize;
        /// 3 n doubles each; valid until the next mutating call.
        fn positions(self: &Scene) -> &[f64];
        fn velocities(self: &Scene) -> &[f64];
        fn angular_velocities(self: &Scene) -> &[f64];
        fn diameters(self: &Scene) -> &[f64];
        fn ids(self: &Scene) -> &[u64];
        /// Where the particle of global id `id` is in the arrays above; -1 when it is gone.
        fn index_of(scene: &Scene, id: u64) -> i64;
        /// The mesh cell of each particle (-1: not located yet, or outside the mesh).
        fn cells(self: &Scene) -> &[i32];
        /// The same, for the locate step to update in place (valid until the next call).
        fn cells_mut(self: &mut Scene) -> &mut [i32];
        /// The DEM step length the next advance would use, s.
        fn substep(self: &Scene) -> f64;
        /// Advances by `dt`. Per particle (3 n doubles or n doubles): fluid velocity, half the
        /// fluid vorticity, kinematic pressure gradient, voidage; with undisturbedVelocity the
        /// kernel radius and host cell size (m). Empty slices when uncoupled or unused.
        #[allow(clippy::too_many_arguments)]
        fn advance(
            scene: &mut Scene,
            dt: f64,
            fluid_velocity: &[f64],
            fluid_half_vorticity: &[f64],
            pressure_gradient: &[f64],
            voidage: &[f64],
            kernel_radius: &[f64],
            cell_size: &[f64],
        ) -> Result<StepReport>;
        /// Removes the particles whose cell is negative (left the mesh); returns how many.
        fn remove_lost(scene: &mut Scene) -> Result<usize>;
        /// Per cell, from the particles' cells: voidage (clipped at min_voidage), exchange
        /// coefficient K / rho_f (1/s) and K Up / rho_f (m/s^2, 3 per cell). Returns the
        /// number of clipped cells.
        fn exchange(
            scene: &Scene,
            cell_volumes: &[f64],
            voidage: &mut [f64],
            exchange_coefficient: &mut [f64],
            exchange_momentum: &mut [f64],
        ) -> Result<usize>;

        /// Adds an injector: its patch as triangles (`points` 3 doubles a point, `triangles`
        /// 3 point indices each) with outward unit normals (3 doubles a triangle). Call
        /// before set_walls (its largest diameter sets the wall bins).
        fn add_injector(
            scene: &mut Scene,
            settings: &InjectorSettings,
            points: &[f64],
            triangles: &[u32],
            outward_normals: &[f64],
        ) -> Result<()>;
        /// How many injectors the scene has.
        fn injectors(scene: &Scene) -> usize;
        /// Adds the particles released in (t_from, t_to] (no cell yet); returns how many.
        fn inject(scene: &mut Scene, t_from: f64, t_to: f64) -> Result<usize>;
        /// Counts n particles as having left through `patch` (before remove_lost).
        fn record_left(scene: &mut Scene, patch: &str, n: u64);
        /// Counts n particles as lost (out of the mesh by no known patch).
        fn record_lost(scene: &mut Scene, n: u64);
        /// initial + injected == in the scene + left + lost, or an error giving each term.
        fn check_bookkeeping(scene: &Scene) -> Result<()>;
        /// Particles injected since the start.
        fn injected(scene: &Scene) -> u64;
        /// Particles that left through `patch` since the start.
        fn left_through(scene: &Scene, patch: &str) -> u64;
        /// Particles lost since the start.
        fn lost(scene: &Scene) -> u64;
        /// The aggregates now.
        fn aggregates(scene: &Scene) -> AggregateReport;
        /// Per particle, 1 when it touched a wall at the last force evaluation.
        fn wall_touching(scene: &Scene) -> Vec<u8>;
        /// Per particle, its material's index in `materials`.
        fn materials(self: &Scene) -> &[u16];
        /// Everything the scene carries from step to step, at DEM time `time` (s), as an
        /// OpenFOAM dictionary named `object` (scene/restart.rs; doubles round-trip exactly).
        fn state_text(scene: &Scene, time: f64, object: &str) -> String;
        /// Keeps a copy of the state at DEM time `time` (the last good step's).
        fn keep_state(scene: &mut Scene, time: f64);
        /// The kept state as `state_text` writes it; empty if none was kept.
        fn kept_state_text(scene: &Scene, object: &str) -> String;
        /// Resumes from a `state_text` (after add_injector); returns its DEM time, s.
        fn restore_state(scene: &mut Scene, text: &str) -> Result<f64>;
        /// Err naming the particles that overlap each other or a wall at the start by more
        /// than `tolerance` times the smaller diameter (after set_walls).
        fn check_start_overlaps(scene: &Scene, tolerance: f64) -> Result<()>;
        /// Moves the particles apart until no start overlap exceeds `tolerance` (after
        /// set_walls); returns the log line (how many moved, how far).
        fn relax_start_overlaps(scene: &mut Scene, tolerance: f64) -> Result<String>;
        /// The same with each particle spread over its kernel cells (voidageKernel):
        /// particle i puts weights[k] of itself into cells[k], k in offsets[i]..offsets[i+1].
        #[allow(clippy::too_many_arguments)]
        fn exchange_spread(
            scene: &Scene,
            cell_volumes: &[f64],
            offsets: &[u32],
            cells: &[i32],
            weights: &[f64],
            voidage: &mut [f64],
            exchange_coefficient: &mut [f64],
            exchange_momentum: &mut [f64],
        ) -> Result<usize>;
    }
}

use ffi::{AggregateReport, InjectorSettings, ParticleSettings, Settings, StepReport};

/// Runs `body`, turning a panic into an error that names it.
fn guarded<T>(what: &str, body: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(result) => result,
        Err(payload) => {
            let text = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("internal error in dem::{what}: {text}"))
        }
    }
}

/// Validates the settings and builds the scene (also the Rust API's way in from the solver's
/// settings).
// cxx hands a Rust Vec over as &Vec.
#[allow(clippy::ptr_arg)]
pub fn new_scene(
    settings: &Settings,
    particles: &Vec<ParticleSettings>,
) -> Result<Box<Scene>, String> {
    guarded("new_scene", || {
        let config = config(settings)?;
        let initial = particles_of(&config, particles)?;
        Ok(Box::new(Scene::from_config(config, &initial)))
    })
}

fn set_walls(scene: &mut Scene, points: &[f64], triangles: &[u32]) -> Result<(), String> {
    guarded("set_walls", || scene.set_walls(points, triangles))
}

fn index_of(scene: &Scene, id: u64) -> i64 {
    scene.index_of(id).map_or(-1, |i| i as i64)
}

/// `3 n` doubles as vectors, or an error naming the argument.
fn vectors_of<'a>(what: &str, values: &'a [f64]) -> Result<&'a [Vec3], String> {
    vectors(values).ok_or_else(|| format!("{what}: {} doubles, not 3 per vector", values.len()))
}

#[allow(clippy::too_many_arguments)]
fn advance(
    scene: &mut Scene,
    dt: f64,
    fluid_velocity: &[f64],
    fluid_half_vorticity: &[f64],
    pressure_gradient: &[f64],
    voidage: &[f64],
    kernel_radius: &[f64],
    cell_size: &[f64],
) -> Result<StepReport, String> {
    guarded("advance", || {
        let fluid = FluidSample {
            velocity: vectors_of("advance: fluid velocity", fluid_velocity)?,
            half_vorticity: vectors_of("advance: fluid half vorticity", fluid_half_vorticity)?,
            pressure_gradient: vectors_of("advance: pressure gradient", pressure_gradient)?,
            voidage,
            kernel_radius,
            cell_size,
        };
        scene.advance(dt, &fluid).map(step_report)
    })
}

fn step_report(r: report::StepReport) -> StepReport {
    StepReport {
        particles: r.particles,
        substeps: r.substeps,
        fine_particles: r.fine_particles,
        kinetic_energy: r.kinetic_energy,
        max_overlap_by_diameter: r.max_overlap_by_diameter,
        contacts: r.contacts,
        wall_contacts: r.wall_contacts,
    }
}

fn remove_lost(scene: &mut Scene) -> Result<usize, String> {
    guarded("remove_lost", || Ok(scene.remove_lost()))
}

fn exchange(
    scene: &Scene,
    cell_volumes: &[f64],
    voidage: &mut [f64],
    exchange_coefficient: &mut [f64],
    exchange_momentum: &mut [f64],
) -> Result<usize, String> {
    guarded("exchange", || {
        let out = cell_fields(
            cell_volumes,
            voidage,
            exchange_coefficient,
            exchange_momentum,
            None,
        )?;
        scene.exchange(out)
    })
}

/// The solver's per-cell outputs as the crate's `CellFields` (3 doubles a cell for the
/// momentum), with each particle's kernel cells when the volume is spread.
fn cell_fields<'a>(
    volumes: &'a [f64],
    voidage: &'a mut [f64],
    exchange_coefficient: &'a mut [f64],
    exchange_momentum: &'a mut [f64],
    spread: Option<Spread<'a>>,
) -> Result<CellFields<'a>, String> {
    let n = exchange_momentum.len();
    Ok(CellFields {
        volumes,
        voidage,
        exchange_coefficient,
        exchange_momentum: vectors_mut(exchange_momentum).ok_or_else(|| {
            format!("exchange: exchange momentum has {n} doubles, not 3 per cell")
        })?,
        spread,
    })
}

fn add_injector(
    scene: &mut Scene,
    settings: &InjectorSettings,
    points: &[f64],
    triangles: &[u32],
    outward_normals: &[f64],
) -> Result<(), String> {
    guarded("add_injector", || {
        let s = injection(scene.config(), settings)?;
        scene.add_injector(s, points, triangles, outward_normals)
    })
}

fn injectors(scene: &Scene) -> usize {
    scene.injectors().len()
}

fn inject(scene: &mut Scene, t_from: f64, t_to: f64) -> Result<usize, String> {
    guarded("inject", || scene.inject(t_from, t_to))
}

fn record_left(scene: &mut Scene, patch: &str, n: u64) {
    scene.record_left(patch, n)
}

fn record_lost(scene: &mut Scene, n: u64) {
    scene.record_lost(n)
}

fn check_bookkeeping(scene: &Scene) -> Result<(), String> {
    scene.check_bookkeeping()
}

fn injected(scene: &Scene) -> u64 {
    scene.bookkeeping().injected
}

fn left_through(scene: &Scene, patch: &str) -> u64 {
    scene
        .bookkeeping()
        .left
        .iter()
        .find(|(p, _)| p == patch)
        .map_or(0, |(_, n)| *n)
}

fn lost(scene: &Scene) -> u64 {
    scene.bookkeeping().lost
}

fn aggregates(scene: &Scene) -> AggregateReport {
    let a = scene.aggregates();
    AggregateReport {
        count: a.count,
        particles: a.particles,
        largest: a.largest,
        mean_size: a.mean_size,
        label: a.label,
    }
}

fn wall_touching(scene: &Scene) -> Vec<u8> {
    scene.wall_touching().into_iter().map(u8::from).collect()
}

/// One `injection` entry as the crate's settings; errors name the demProperties keyword.
pub fn injection(config: &Config, s: &InjectorSettings) -> Checked<InjectionSettings> {
    let key = |k: &str| format!("injection/{}/{k}", s.name);
    let material = config
        .material_names
        .iter()
        .position(|n| *n == s.material)
        .ok_or_else(|| {
            format!(
                "{} = {}: unknown material; valid names: ({})",
                key("material"),
                s.material,
                config.material_names.join(" ")
            )
        })?;
    // A keyword the type needs and the dictionary lacks arrives as NaN.
    let given = |k: &str, v: f64| -> Checked<f64> {
        if v.is_nan() {
            Err(format!(
                "{}: missing (sizeDistribution type {} needs it)",
                key(&format!("sizeDistribution/{k}")),
                s.size_type
            ))
        } else {
            Ok(v)
        }
    };
    let diameter = match s.size_type.as_str() {
        "fixed" => DiameterDistribution::Fixed(given("diameter", s.diameter)?),
        "uniform" => DiameterDistribution::Uniform {
            min: given("min", s.min)?,
            max: given("max", s.max)?,
        },
        "normal" => DiameterDistribution::Normal {
            mean: given("mean", s.mean)?,
            standard_deviation: given("standardDeviation", s.standard_deviation)?,
            min: given("min", s.min)?,
            max: given("max", s.max)?,
        },
        "logNormal" => DiameterDistribution::LogNormal {
            mean: given("mean", s.mean)?,
            standard_deviation: given("standardDeviation", s.standard_deviation)?,
            min: given("min", s.min)?,
            max: given("max", s.max)?,
        },
        other => {
            return Err(format!(
                "{} = {other}: unknown; valid types: (fixed uniform normal logNormal)",
                key("sizeDistribution/type")
            ))
        }
    };
    let settings = InjectionSettings {
        name: s.name.clone(),
        patch: s.patch.clone(),
        start: s.start,
        end: s.end,
        rate: s.rate,
        velocity: finite_vector(&key("velocity"), s.velocity)?,
        material: material as u16,
        diameter,
        seed: s.seed,
    };
    settings.validate(config.materials.len())?;
    Ok(settings)
}

#[allow(clippy::too_many_arguments)]
fn exchange_spread(
    scene: &Scene,
    cell_volumes: &[f64],
    offsets: &[u32],
    cells: &[i32],
    weights: &[f64],
    voidage: &mut [f64],
    exchange_coefficient: &mut [f64],
    exchange_momentum: &mut [f64],
) -> Result<usize, String> {
    guarded("exchange_spread", || {
        let spread = Spread {
            offsets,
            cells,
            weights,
        };
        let out = cell_fields(
            cell_volumes,
            voidage,
            exchange_coefficient,
            exchange_momentum,
            Some(spread),
        )?;
        scene.exchange(out)
    })
}

/// coupling/undisturbedVelocity: whether Esmaily & Horwitz's correction is on.
fn undisturbed_velocity(name: &str) -> Checked<bool> {
    match name {
        "EsmailyHorwitz" => Ok(true),
        "none" => Ok(false),
        _ => Err(format!(
            "coupling/undisturbedVelocity = {name}: unknown model; valid models: (none EsmailyHorwitz)"
        )),
    }
}

fn material(m: &ffi::MaterialSettings) -> Checked<Material> {
    let key = |k: &str| format!("materials/{}/{k}", m.name);
    let nu = m.poisson_ratio;
    if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
        return Err(format!(
            "{} = {nu}: must lie in (-1, 0.5)",
            key("poissonRatio")
        ));
    }
    Ok(Material {
        density: positive(&key("density"), m.density)?,
        youngs_modulus: positive(&key("youngsModulus"), m.youngs_modulus)?,
        poisson_ratio: nu,
    })
}

fn interaction(dict: &str, i: &ffi::InteractionSettings) -> Checked<Interaction> {
    let e = i.restitution;
    if dict == "wallInteraction" {
        if !(e.is_finite() && (0.0..=1.0).contains(&e)) {
            return Err(format!(
                "{dict}/restitution = {e}: must lie in [0, 1] (0: the adhesive wall)"
            ));
        }
    } else if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(format!("{dict}/restitution = {e}: must lie in (0, 1]"));
    }
    Ok(Interaction {
        restitution: e,
        friction: non_negative(&format!("{dict}/friction"), i.friction)?,
        cohesion_energy_density: non_negative(
            &format!("{dict}/cohesionEnergyDensity"),
            i.cohesion_energy_density,
        )?,
        rolling_friction: non_negative(&format!("{dict}/rollingFriction"), i.rolling_friction)?,
    })
}

const DRAG_MODELS: &str = "valid models: (none SchillerNaumann ErgunWenYu)";

/// `coupling/dragModel`: `None` for `none` (a DEM-only run).
fn drag_model(name: &str) -> Checked<Option<DragModel>> {
    match name {
        "none" | "" => Ok(None),
        "SchillerNaumann" => Ok(Some(DragModel::SchillerNaumann)),
        "ErgunWenYu" => Ok(Some(DragModel::ErgunWenYu)),
        other => Err(format!(
            "coupling/dragModel = {other}: unknown model; {DRAG_MODELS}"
        )),
    }
}

fn formulation(name: &str) -> Checked<Formulation> {
    match name {
        "A" => Ok(Formulation::A),
        "B" => Ok(Formulation::B),
        other => Err(format!("coupling/formulation = {other}: must be A or B")),
    }
}

/// The solver's settings as the crate's typed configuration.
pub fn config(s: &Settings) -> Checked<Config> {
    if s.materials.is_empty() {
        return Err("materials: at least one material is needed".into());
    }
    let mut names = Vec::new();
    let mut materials = Vec::new();
    for m in &s.materials {
        if names.contains(&m.name) {
            return Err(format!("materials/{}: given twice", m.name));
        }
        materials.push(material(m)?);
        names.push(m.name.clone());
    }
    let index = |keyword: &str, name: &str| -> Checked<usize> {
        names.iter().position(|n| n == name).ok_or_else(|| {
            format!(
                "{keyword} = {name}: unknown material; valid names: ({})",
                names.join(" ")
            )
        })
    };
    let wall_material = materials[index("wallMaterial", &s.wall_material)?];

    let drag = drag_model(&s.drag_model)?;
    let coupling = match (s.fluid_coupling, drag) {
        (false, None) => None,
        (false, Some(_)) => {
            return Err(format!(
                "coupling/dragModel = {}: a coupled model for a run without fluid coupling",
                s.drag_model
            ))
        }
        (true, None) => {
            return Err(format!(
                "coupling/dragModel = {}: fluid coupling needs a drag model; {DRAG_MODELS}",
                s.drag_model
            ))
        }
        (true, Some(drag)) => {
            let min_voidage = s.min_voidage;
            if !(min_voidage.is_finite() && min_voidage > 0.0 && min_voidage < 1.0) {
                return Err(format!(
                    "coupling/minVoidage = {min_voidage}: must lie in (0, 1)"
                ));
            }
            Some(Coupling {
                drag,
                formulation: formulation(&s.formulation)?,
                fluid: Fluid {
                    density: positive("transportProperties/rho", s.fluid_density)?,
                    viscosity: positive("transportProperties/nu", s.fluid_viscosity)?,
                },
                pressure_gradient_force: s.pressure_gradient_force,
                fluid_torque: s.fluid_torque,
                min_voidage,
                undisturbed_velocity: undisturbed_velocity(&s.undisturbed_velocity)?,
                depth: if s.empty_direction == [0.0; 3] {
                    0.0
                } else {
                    positive("mesh: depth of the 2D mesh", s.mesh_depth)?
                },
            })
        }
    };

    let empty = finite_vector("mesh: empty direction", s.empty_direction)?;
    let plane = if empty == Vec3::zeros() {
        None
    } else {
        if !s.mid_plane.is_finite() {
            return Err(format!("mesh: mid-plane {} must be finite", s.mid_plane));
        }
        // x . n = mid_plane for the unit n.
        Some(Plane {
            normal: empty.normalize(),
            offset: s.mid_plane,
        })
    };

    let pair = interaction("pairInteraction", &s.pair_interaction)?;
    let wall = interaction("wallInteraction", &s.wall_interaction)?;
    Ok(Config {
        material_names: names.clone(),
        materials,
        wall_material,
        pair,
        wall,
        gravity: finite_vector("g", s.gravity)?,
        coupling,
        collision_resolution_steps: steps_a_contact(s, &pair, &wall)?,
        min_impact_velocity: positive("minImpactVelocity", s.min_impact_velocity)?,
        neighbour_skin: positive("neighbourSkin", s.neighbour_skin)?,
        stepping: Stepping {
            multi_rate: s.multi_rate,
            restitution_tolerance: (s.restitution_tolerance != 0.0)
                .then_some(s.restitution_tolerance),
        },
        plane,
    })
}

/// collisionResolutionSteps, or the fewest that meet restitutionTolerance for the pair and
/// (unless adhesive) wall restitutions (contact/impact.rs).
fn steps_a_contact(s: &Settings, pair: &Interaction, wall: &Interaction) -> Checked<f64> {
    let tolerance = s.restitution_tolerance;
    if tolerance == 0.0 {
        return positive("collisionResolutionSteps", s.collision_resolution_steps);
    }
    if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
        return Err(format!(
            "restitutionTolerance = {tolerance}: must be between 0 and 1 (a relative error)"
        ));
    }
    let restitutions: Vec<f64> = [pair.restitution, wall.restitution]
        .into_iter()
        .filter(|&e| e > 0.0)
        .collect();
    crate::contact::impact::steps_for_restitution(&restitutions, tolerance)
}

/// Resolves and checks the particle list against the configuration.
pub fn particles_of(config: &Config, given: &[ParticleSettings]) -> Checked<Vec<ParticleInit>> {
    given
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = |k: &str| format!("particles[{i}]/{k}");
            let material = config
                .material_names
                .iter()
                .position(|n| *n == p.material)
                .ok_or_else(|| {
                    format!(
                        "{} = {}: unknown material; valid names: ({})",
                        key("material"),
                        p.material,
                        config.material_names.join(" ")
                    )
                })?;
            Ok(ParticleInit {
                position: finite_vector(&key("position"), p.position)?,
                velocity: finite_vector(&key("velocity"), p.velocity)?,
                angular_velocity: finite_vector(&key("angularVelocity"), p.angular_velocity)?,
                diameter: positive(&key("diameter"), p.diameter)?,
                material: material as u16,
            })
        })
        .collect()
}

fn state_text(scene: &Scene, time: f64, object: &str) -> String {
    scene.state_text(time, object)
}

fn keep_state(scene: &mut Scene, time: f64) {
    scene.keep_state(time)
}

fn kept_state_text(scene: &Scene, object: &str) -> String {
    scene.kept_state_text(object).unwrap_or_default()
}

fn restore_state(scene: &mut Scene, text: &str) -> Result<f64, String> {
    guarded("restore_state", || scene.restore_text(text))
}

fn relax_start_overlaps(scene: &mut Scene, tolerance: f64) -> Result<String, String> {
    guarded("relax_start_overlaps", || {
        let (moved, furthest) = scene.relax_start_overlaps(tolerance)?;
        Ok(format!(
            "relaxStartOverlaps: {moved} particles moved apart, the furthest by {furthest:.3e} m"
        ))
    })
}

fn check_start_overlaps(scene: &Scene, tolerance: f64) -> Result<(), String> {
    guarded("check_start_overlaps", || {
        scene.check_start_overlaps(tolerance)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_that_names_it() {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let result: Result<(), String> = guarded("advance", || panic!("index out of bounds"));
        std::panic::set_hook(previous);
        assert_eq!(
            result.unwrap_err(),
            "internal error in dem::advance: index out of bounds"
        );
    }

    #[test]
    fn an_error_passes_through() {
        let result: Result<(), String> =
            guarded("advance", || Err("pairInteraction/restitution".into()));
        assert_eq!(result.unwrap_err(), "pairInteraction/restitution");
    }

    /// A valid coupled configuration: glass spheres in air.
    pub fn example() -> Settings {
        Settings {
            materials: vec![ffi::MaterialSettings {
                name: "glass".into(),
                density: 2500.0,
                youngs_modulus: 5e6,
                poisson_ratio: 0.45,
            }],
            wall_material: "glass".into(),
            pair_interaction: ffi::InteractionSettings {
                restitution: 0.5,
                friction: 0.5,
                cohesion_energy_density: 0.0,
                rolling_friction: 0.0,
            },
            wall_interaction: ffi::InteractionSettings {
                restitution: 0.5,
                friction: 0.3,
                cohesion_energy_density: 0.0,
                rolling_friction: 0.0,
            },
            gravity: [0.0, -9.81, 0.0],
            fluid_coupling: true,
            drag_model: "ErgunWenYu".into(),
            formulation: "A".into(),
            pressure_gradient_force: false,
            fluid_torque: true,
            fluid_density: 1.225,
            fluid_viscosity: 1.8e-5,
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

    fn error_of(change: impl FnOnce(&mut Settings)) -> String {
        let mut s = example();
        change(&mut s);
        config(&s).unwrap_err()
    }

    #[test]
    fn example_is_valid_and_parsed_into_the_crates_types() {
        let c = config(&example()).unwrap();
        let coupling = c.coupling.unwrap();
        assert_eq!(coupling.drag, DragModel::ErgunWenYu);
        assert_eq!(coupling.formulation, Formulation::A);
        let mut s = example();
        (s.drag_model, s.formulation) = ("SchillerNaumann".into(), "B".into());
        let coupling = config(&s).unwrap().coupling.unwrap();
        assert_eq!(coupling.drag, DragModel::SchillerNaumann);
        assert_eq!(coupling.formulation, Formulation::B);
        (s.fluid_coupling, s.drag_model) = (false, "none".into());
        assert_eq!(config(&s).unwrap().coupling, None);
    }

    #[test]
    fn a_restitution_tolerance_picks_the_steps_a_contact() {
        let mut s = example();
        s.restitution_tolerance = 1e-3;
        let c = config(&s).unwrap();
        let (e_pair, e_wall) = (c.pair.restitution, c.wall.restitution);
        let picked = crate::contact::impact::steps_for_restitution(&[e_pair, e_wall], 1e-3);
        assert_eq!(c.collision_resolution_steps, picked.unwrap());
        assert_ne!(c.collision_resolution_steps, s.collision_resolution_steps);
        assert_eq!(c.stepping.restitution_tolerance, Some(1e-3));
        assert!(error_of(|s| s.restitution_tolerance = 2.0).starts_with("restitutionTolerance"));
        assert!(error_of(|s| s.restitution_tolerance = -1e-3).starts_with("restitutionTolerance"));
    }

    #[test]
    fn each_bad_value_names_its_keyword() {
        assert!(error_of(|s| s.materials[0].poisson_ratio = 0.5)
            .starts_with("materials/glass/poissonRatio"));
        assert!(error_of(|s| s.materials[0].density = -1.0).starts_with("materials/glass/density"));
        assert!(error_of(|s| s.materials[0].youngs_modulus = 0.0)
            .starts_with("materials/glass/youngsModulus"));
        assert!(error_of(|s| s.pair_interaction.restitution = 1.5)
            .starts_with("pairInteraction/restitution"));
        assert!(error_of(|s| s.pair_interaction.restitution = 0.0)
            .starts_with("pairInteraction/restitution"));
        assert!(error_of(|s| s.wall_interaction.restitution = -0.1)
            .starts_with("wallInteraction/restitution"));
        let mut adhesive = example();
        adhesive.wall_interaction.restitution = 0.0;
        assert_eq!(config(&adhesive).unwrap().wall.restitution, 0.0);
        assert!(error_of(|s| s.wall_interaction.friction = -0.1)
            .starts_with("wallInteraction/friction"));
        assert!(error_of(|s| s.pair_interaction.rolling_friction = -0.1)
            .starts_with("pairInteraction/rollingFriction"));
        assert!(error_of(|s| s.wall_interaction.rolling_friction = f64::NAN)
            .starts_with("wallInteraction/rollingFriction"));
        assert!(error_of(|s| s.drag_model = "foo".into())
            .starts_with("coupling/dragModel = foo: unknown model"));
        assert!(error_of(|s| s.drag_model = "none".into()).starts_with("coupling/dragModel"));
        assert!(error_of(|s| s.formulation = "C".into()).starts_with("coupling/formulation"));
        assert!(error_of(|s| s.wall_material = "steel".into()).contains("valid names: (glass)"));
        assert!(error_of(|s| s.collision_resolution_steps = 0.0)
            .starts_with("collisionResolutionSteps"));
        assert!(error_of(|s| s.min_voidage = 1.0).starts_with("coupling/minVoidage"));
    }

    #[test]
    fn bad_particles_name_their_index_and_keyword() {
        let c = config(&example()).unwrap();
        let p = |d: f64, m: &str| ParticleSettings {
            position: [0.5; 3],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            diameter: d,
            material: m.into(),
        };
        assert!(particles_of(&c, &[p(1e-3, "glass")]).is_ok());
        assert!(particles_of(&c, &[p(1e-3, "glass"), p(-1.0, "glass")])
            .unwrap_err()
            .starts_with("particles[1]/diameter"));
        assert!(particles_of(&c, &[p(0.0, "glass")])
            .unwrap_err()
            .starts_with("particles[0]/diameter"));
        assert!(particles_of(&c, &[p(1e-3, "sand")])
            .unwrap_err()
            .starts_with("particles[0]/material"));
    }

    #[test]
    fn flat_arrays_of_the_wrong_length_name_the_argument() {
        let mut scene = new_scene(&example(), &vec![]).unwrap();
        let err = advance(&mut scene, 1e-3, &[0.0; 4], &[], &[], &[], &[], &[]).unwrap_err();
        assert!(
            err.starts_with("advance: fluid velocity: 4 doubles"),
            "{err}"
        );
        let (mut eps, mut k, mut m) = ([0.0; 2], [0.0; 2], [0.0; 5]);
        let err = exchange(&scene, &[1.0; 2], &mut eps, &mut k, &mut m).unwrap_err();
        assert!(
            err.starts_with("exchange: exchange momentum has 5 doubles"),
            "{err}"
        );
    }
}
