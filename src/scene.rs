//! The scene and its step pipeline: what happens, in order, in one DEM sub-step.
//!
//! `advance(dt)` splits the fluid step into `n = ceil(dt / h)` sub-steps of velocity Verlet,
//! each one the stages of `Scene::substep_once` in order: half kick (contacts, gravity,
//! exact drag relaxation) -> drift -> neighbour update -> pair forces -> wall forces -> half
//! kick. The stages that depend on the scene's laws (contact laws, fluid forces, drag) are
//! instantiated for them and picked once, at construction (`Stepper::pick`).

use crate::aggregates::{self, Aggregates, Bookkeeping};
use crate::contact::cohesion::{Cohesion, NoCohesion, WithCohesion};
use crate::contact::hertz::{self, Adhesive, Tsuji};
use crate::contact::rolling::{ConstantTorque, NoRolling, Rolling};
use crate::contact::{self, Contact, NormalLaw, PairLaw};
use crate::coupling::{
    self, Buoyancy, CellFields, Exchange, ExchangeLaw, FluidAtParticles, FluidSample, FluidTorque,
    FormulationA, FormulationB, NoExchange, NoFluidTorque, NoPressureForce, PressureForce,
    StokesTorque,
};
use crate::drag::{DragModel, ErgunWenYu, SchillerNaumann};
use crate::injection::{InjectionSettings, Injector, MidPlane};
use crate::integrate::{kick, Free, Motion, Planar};
use crate::neighbours::NeighbourList;
use crate::particles::{flat, retain_flagged, vectors, Particles};
use crate::report::{ForceStats, StepReport};
use crate::settings::{Config, Coupling, Formulation, ParticleInit};
use crate::walls::{WallContact, WallMesh};
use crate::Vec3;
use rayon::prelude::*;
use std::sync::Arc;

mod checks;
mod energy;
mod restart;

/// The largest number of wall features one sphere touches at once that keep their history
/// (a sphere in a box corner touches three).
const WALL_SPRINGS: usize = 6;

/// Tangential springs of one particle's wall contacts, keyed by wall feature.
#[derive(Clone, Copy, Debug, Default)]
struct WallSprings {
    count: usize,
    feature: [u64; WALL_SPRINGS],
    shear: [Vec3; WALL_SPRINGS],
}

impl WallSprings {
    fn find(&self, feature: u64) -> Vec3 {
        (0..self.count)
            .find(|&k| self.feature[k] == feature)
            .map_or_else(Vec3::zeros, |k| self.shear[k])
    }

    fn push(&mut self, feature: u64, shear: Vec3) {
        if self.count < WALL_SPRINGS {
            self.feature[self.count] = feature;
            self.shear[self.count] = shear;
            self.count += 1;
        }
    }
}

/// The optional laws a scene runs, as chosen at construction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Laws {
    /// Cohesion (seed eq. 6) at pairs or walls.
    pub cohesion: bool,
    /// Rolling resistance at pairs or walls.
    pub rolling: bool,
    /// Drag and the exchange fields (dragModel is not `none`).
    pub coupled: bool,
    pub pressure_gradient_force: bool,
    pub fluid_torque: bool,
    /// 2D: the particles move in a plane.
    pub planar: bool,
    /// The adhesive wall (wall restitution 0, hertz.rs).
    pub adhesive_wall: bool,
}

impl Laws {
    fn of(config: &Config) -> Self {
        let (pair, wall) = (&config.pair, &config.wall);
        let coupling = config.coupling.as_ref();
        Self {
            cohesion: pair.cohesion_energy_density > 0.0 || wall.cohesion_energy_density > 0.0,
            rolling: pair.rolling_friction > 0.0 || wall.rolling_friction > 0.0,
            coupled: coupling.is_some(),
            pressure_gradient_force: coupling.is_some_and(|c| c.pressure_gradient_force),
            fluid_torque: coupling.is_some_and(|c| c.fluid_torque),
            planar: config.plane.is_some(),
            adhesive_wall: config.wall.restitution == 0.0,
        }
    }
}

/// The stages of a step that depend on the laws, each instantiated for the scene's.
#[derive(Clone, Copy)]
struct Stepper {
    laws: Laws,
    pair_forces: fn(&mut Scene, f64) -> ForceStats,
    wall_forces: fn(&mut Scene, f64, Moving) -> ForceStats,
    kick: fn(&mut Scene, f64, Moving),
    exchange: fn(&Scene, CellFields) -> Result<usize, String>,
}

impl Stepper {
    /// The stepper of the scene's laws. With the helpers it calls (`fluid`, `fluid_forces`,
    /// `motion`, `of`), the only place that looks at which laws are on.
    fn pick(config: &Config) -> Self {
        let laws = Laws::of(config);
        match (laws.cohesion, laws.rolling) {
            (false, false) => Self::fluid::<NoCohesion, NoRolling>(laws, config.coupling.as_ref()),
            (true, false) => Self::fluid::<WithCohesion, NoRolling>(laws, config.coupling.as_ref()),
            (false, true) => {
                Self::fluid::<NoCohesion, ConstantTorque>(laws, config.coupling.as_ref())
            }
            (true, true) => {
                Self::fluid::<WithCohesion, ConstantTorque>(laws, config.coupling.as_ref())
            }
        }
    }

    fn fluid<C: Cohesion, R: Rolling>(laws: Laws, coupling: Option<&Coupling>) -> Self {
        let Some(c) = coupling else {
            let kick = if laws.planar {
                dry_kick::<Planar>
            } else {
                dry_kick::<Free>
            };
            return Self::of::<C, R, NoExchange>(laws, kick);
        };
        match (c.drag, c.formulation) {
            (DragModel::SchillerNaumann, Formulation::A) => {
                Self::fluid_forces::<C, R, Exchange<SchillerNaumann, FormulationA>>(laws, c)
            }
            (DragModel::SchillerNaumann, Formulation::B) => {
                Self::fluid_forces::<C, R, Exchange<SchillerNaumann, FormulationB>>(laws, c)
            }
            (DragModel::ErgunWenYu, Formulation::A) => {
                Self::fluid_forces::<C, R, Exchange<ErgunWenYu, FormulationA>>(laws, c)
            }
            (DragModel::ErgunWenYu, Formulation::B) => {
                Self::fluid_forces::<C, R, Exchange<ErgunWenYu, FormulationB>>(laws, c)
            }
        }
    }

    fn fluid_forces<C: Cohesion, R: Rolling, K: ExchangeLaw>(laws: Laws, c: &Coupling) -> Self {
        let kick: fn(&mut Scene, f64, Moving) = match (c.pressure_gradient_force, c.fluid_torque) {
            (false, false) => Self::motion::<K, NoPressureForce, NoFluidTorque>(laws),
            (true, false) => Self::motion::<K, Buoyancy, NoFluidTorque>(laws),
            (false, true) => Self::motion::<K, NoPressureForce, StokesTorque>(laws),
            (true, true) => Self::motion::<K, Buoyancy, StokesTorque>(laws),
        };
        Self::of::<C, R, K>(laws, kick)
    }

    fn motion<K: ExchangeLaw, P: PressureForce, T: FluidTorque>(
        laws: Laws,
    ) -> fn(&mut Scene, f64, Moving) {
        if laws.planar {
            coupled_kick::<K, P, T, Planar>
        } else {
            coupled_kick::<K, P, T, Free>
        }
    }

    fn of<C: Cohesion, R: Rolling, K: ExchangeLaw>(
        laws: Laws,
        kick: fn(&mut Scene, f64, Moving),
    ) -> Self {
        Self {
            laws,
            pair_forces: pair_forces::<C, R>,
            wall_forces: if laws.adhesive_wall {
                wall_forces::<Adhesive, C, R>
            } else {
                wall_forces::<Tsuji, C, R>
            },
            kick,
            exchange: exchange::<K>,
        }
    }
}

/// Cloned whole for the last good state ([`Scene::keep_state`]); the wall mesh is shared.
#[derive(Clone)]
pub struct Scene {
    config: Config,
    particles: Particles,
    /// Laws of particle pairs, indexed `material_a * materials + material_b`.
    pair_laws: Vec<PairLaw>,
    /// Laws of particle-wall contacts, indexed by the particle's material.
    wall_laws: Vec<PairLaw>,
    neighbours: NeighbourList,
    walls: Option<Arc<WallMesh>>,
    wall_springs: Vec<WallSprings>,
    wall_touches: Vec<WallContact>,
    fluid: FluidAtParticles,
    stepper: Stepper,
    buffers: Vec<ForceBuffer>,
    /// The velocities at the start of the sub-step: `v_half - v_start = h/2 a_n` predicts the
    /// velocity at the drifted point for the dashpot (hertz.rs).
    v_start: Vec<Vec3>,
    forces_current: bool,
    /// The last `advance` was one whole step, nothing in reach.
    free_step: bool,
    /// The last sub-step, s.
    last_substep: f64,
    speed_hold: SpeedHold,
    /// Largest diameter ever inserted, m (sets the skin and the wall bins).
    d_max: f64,
    next_id: u64,
    /// The injectors, in the order given (each sees the particles the earlier ones placed).
    injectors: Vec<Injector>,
    /// Where the particles went: in the scene, left through a patch, lost.
    bookkeeping: Bookkeeping,
    /// The state kept by [`Scene::keep_state`] (the last good step's, for the solver's
    /// divergence guard), with its DEM time.
    kept: Option<(Box<Scene>, f64)>,
}

/// How many times what a particle can travel in a fluid step counts as its reach in the
/// multi-rate split ([`Scene::split_by_reach`]): room for the windows of the fine steps.
const REACH_MARGIN: f64 = 1.5;

/// The particles of a fluid step: those that take the fine sub-steps and those that take one.
struct Split {
    fine: Vec<u32>,
    free: Vec<u32>,
}

impl Split {
    fn of(fine: &[bool]) -> Self {
        let (mut f, mut free) = (Vec::new(), Vec::new());
        for (i, &is_fine) in fine.iter().enumerate() {
            if is_fine {
                f.push(i as u32)
            } else {
                free.push(i as u32)
            }
        }
        Self { fine: f, free }
    }
}

/// The particles a stage works on: all, or a subset (the multi-rate split).
#[derive(Clone, Copy)]
enum Moving<'a> {
    All(usize),
    Only(&'a [u32]),
}

impl Moving<'_> {
    #[inline(always)]
    fn each(self, mut f: impl FnMut(usize)) {
        match self {
            Moving::All(n) => (0..n).for_each(f),
            Moving::Only(list) => list.iter().for_each(|&i| f(i as usize)),
        }
    }
}

/// The approach speed that sets the sub-step, kept for one contact duration.
#[derive(Clone, Copy, Debug, Default)]
struct SpeedHold {
    /// m/s
    speed: f64,
    /// s
    time_left: f64,
}

impl Scene {
    pub fn from_config(config: Config, initial: &[ParticleInit]) -> Self {
        let n_materials = config.materials.len();
        let mut pair_laws = Vec::with_capacity(n_materials * n_materials);
        for a in &config.materials {
            for b in &config.materials {
                pair_laws.push(PairLaw::new(a, b, &config.pair));
            }
        }
        let wall_laws = config
            .materials
            .iter()
            .map(|m| PairLaw::new(m, &config.wall_material, &config.wall))
            .collect();
        let stepper = Stepper::pick(&config);
        let mut scene = Scene {
            neighbours: NeighbourList::new(0.0),
            config,
            particles: Particles::default(),
            pair_laws,
            wall_laws,
            walls: None,
            wall_springs: Vec::new(),
            wall_touches: Vec::with_capacity(8),
            fluid: FluidAtParticles::default(),
            stepper,
            buffers: Vec::new(),
            v_start: Vec::new(),
            forces_current: false,
            free_step: false,
            last_substep: 0.0,
            speed_hold: SpeedHold::default(),
            d_max: 0.0,
            next_id: 0,
            injectors: Vec::new(),
            bookkeeping: Bookkeeping::new(initial.len() as u64),
            kept: None,
        };
        for p in initial {
            scene.insert(p);
        }
        scene
    }

    /// Adds one particle (between steps), with a new global id and no cell yet. In a 2D
    /// scene it is put on the plane, with its velocity in it and its spin about its normal.
    pub fn insert(&mut self, p: &ParticleInit) {
        let density = self.config.materials[p.material as usize].density;
        let p = match self.config.plane {
            None => *p,
            Some(plane) => {
                let n = &plane.normal;
                ParticleInit {
                    position: p.position - n * (p.position.dot(n) - plane.offset),
                    velocity: Planar::linear(p.velocity, n),
                    angular_velocity: Planar::angular(p.angular_velocity, n),
                    ..*p
                }
            }
        };
        let p = &p;
        self.particles.push(p, density, self.next_id);
        self.next_id += 1;
        self.wall_springs.push(WallSprings::default());
        // The skin follows the largest diameter; the pair list is rebuilt on the next step.
        if p.diameter > self.d_max {
            self.d_max = p.diameter;
            // In place: a new list would drop every pair's spring history.
            self.neighbours
                .set_skin(self.config.neighbour_skin * self.d_max);
        } else {
            self.neighbours.invalidate();
        }
        self.forces_current = false;
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The optional laws the scene's stepper runs.
    pub fn laws(&self) -> Laws {
        self.stepper.laws
    }

    /// Sets the wall triangles: `points` 3 doubles a point, `triangles` 3 point indices each.
    pub fn set_walls(&mut self, points: &[f64], triangles: &[u32]) -> Result<(), String> {
        let points = vectors(points).ok_or("wall points: length is not a multiple of 3")?;
        if !triangles.len().is_multiple_of(3) {
            return Err("wall triangles: length is not a multiple of 3".into());
        }
        let triangles = triangles
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let bin = if self.d_max > 0.0 {
            2.0 * self.d_max
        } else {
            1.0
        };
        self.walls = Some(Arc::new(WallMesh::new(points.to_vec(), triangles, bin)?));
        self.forces_current = false;
        Ok(())
    }

    /// The active models, one line each, for the solver log.
    pub fn describe(&self) -> String {
        crate::report::describe(self)
    }

    pub fn wall_triangles(&self) -> usize {
        self.walls.as_ref().map_or(0, |w| w.triangles())
    }

    pub fn size(&self) -> usize {
        self.particles.len()
    }

    pub fn positions(&self) -> &[f64] {
        flat(&self.particles.x)
    }

    pub fn velocities(&self) -> &[f64] {
        flat(&self.particles.v)
    }

    pub fn angular_velocities(&self) -> &[f64] {
        flat(&self.particles.omega)
    }

    pub fn diameters(&self) -> &[f64] {
        &self.particles.diameter
    }

    pub fn materials(&self) -> &[u16] {
        &self.particles.material
    }

    pub fn ids(&self) -> &[u64] {
        &self.particles.id
    }

    /// Where the particle of global id `id` is in the scene's arrays, if it is still there.
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.particles.id.iter().position(|&i| i == id)
    }

    /// The mesh cell of each particle (-1: not located, or outside the mesh).
    pub fn cells(&self) -> &[i32] {
        &self.particles.cell
    }

    /// The cells, for the solver's locate step to update in place.
    pub fn cells_mut(&mut self) -> &mut [i32] {
        &mut self.particles.cell
    }

    /// DEM step: the Hertz contact duration of the stiffest contact the scene can have, at
    /// the approach speed, over `collisionResolutionSteps`, s. The approach speed is the
    /// fastest particle's, held for one contact duration: a contact under way keeps the
    /// resolution its impact speed needs while the particle slows down inside it.
    pub fn substep(&self) -> f64 {
        let all = Moving::All(self.particles.len());
        self.substep_at(self.fastest_speed(all).max(self.speed_hold.speed), all)
    }

    fn fastest_speed(&self, moving: Moving) -> f64 {
        let v = &self.particles.v;
        let mut fastest: f64 = 0.0;
        moving.each(|i| fastest = fastest.max(v[i].norm_squared()));
        fastest.sqrt()
    }

    /// The sub-step of the particles `moving` at the approach speed `v_max`.
    fn substep_at(&self, v_max: f64, moving: Moving) -> f64 {
        let p = &self.particles;
        if p.is_empty() {
            return f64::INFINITY;
        }
        // Two particles may close in at twice the fastest speed; walls at the fastest.
        let pair_speed = (2.0 * v_max).max(self.config.min_impact_velocity);
        let wall_speed = v_max.max(self.config.min_impact_velocity);
        let n_materials = self.config.materials.len();
        // The smallest particle of each material has the shortest contacts.
        let mut smallest = vec![(f64::INFINITY, 0.0); n_materials];
        moving.each(|i| {
            let s = &mut smallest[p.material[i] as usize];
            if p.radius[i] < s.0 {
                *s = (p.radius[i], p.mass[i]);
            }
        });
        let mut t = f64::INFINITY;
        for (a, &(ra, ma)) in smallest.iter().enumerate() {
            if ra.is_infinite() {
                continue;
            }
            for (b, &(rb, mb)) in smallest.iter().enumerate() {
                if rb.is_infinite() {
                    continue;
                }
                let law = &self.pair_laws[a * n_materials + b].normal;
                let (r, m) = (ra * rb / (ra + rb), ma * mb / (ma + mb));
                t = t.min(hertz::contact_time(law.e_star, r, m, pair_speed));
            }
            if self.walls.is_some() {
                t = t.min(hertz::contact_time(
                    self.wall_laws[a].normal.e_star,
                    ra,
                    ma,
                    wall_speed,
                ));
            }
        }
        t / self.config.collision_resolution_steps
    }

    /// Updates the held approach speed for a step of `dt` of the particles `moving` and
    /// returns their sub-step.
    fn hold_speed(&mut self, dt: f64, moving: Moving) -> f64 {
        let v_now = self.fastest_speed(moving);
        let hold = &mut self.speed_hold;
        if v_now >= hold.speed || hold.time_left <= 0.0 {
            let contact = self.substep_at(v_now, moving) * self.config.collision_resolution_steps;
            self.speed_hold = SpeedHold {
                speed: v_now,
                time_left: dt + contact,
            };
        }
        let h = self.substep_at(self.speed_hold.speed, moving);
        self.speed_hold.time_left -= dt;
        h
    }

    /// Advances the particles by one fluid step `dt`, holding the fluid at its values at the
    /// particles (empty slices when the scene is not coupled).
    pub fn advance(&mut self, dt: f64, fluid: &FluidSample) -> Result<StepReport, String> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("advance: time step {dt} must be positive"));
        }
        let n = self.particles.len();
        if let Some(c) = &self.config.coupling {
            let p = &self.particles;
            self.fluid.set(n, c, fluid, dt, &p.v, &p.diameter)?;
        }
        if n == 0 {
            return Ok(StepReport::default());
        }
        let energy = self.energy_start();
        // Multi-rate: the particles in reach of a contact take the fine steps, the others
        // one step of the whole fluid step, after them (nothing of theirs can be reached).
        let split = self.split_by_reach(dt);
        let mixed =
            self.config.stepping.multi_rate && !split.fine.is_empty() && !split.free.is_empty();
        let moving = if mixed {
            Moving::Only(&split.fine)
        } else {
            Moving::All(n)
        };
        let mut substeps = (dt / self.hold_speed(dt, moving)).ceil().max(1.0);
        self.check_wall_impacts(dt, dt / substeps)?;
        let free = substeps > 1.0 && split.fine.is_empty();
        if free {
            // No contact exists or can start within the step: one step of the whole fluid
            // step (exact for constant forces; the drag's relaxation is exact as ever).
            substeps = 1.0;
            if !self.free_step && self.forces_current {
                self.release(Moving::All(n));
                self.forces_current = false;
            }
        } else if self.free_step {
            // Out of a whole-step: the forces again for the fine step's window.
            self.forces_current = false;
        }
        if substeps > 1e9 {
            return Err(format!(
                "advance: {substeps} DEM sub-steps for one fluid step: check youngsModulus"
            ));
        }
        let h = dt / substeps;
        if !self.forces_current {
            self.keep_start_velocities();
            // A first evaluation has no step (0); after a whole-step, the fine step's window.
            self.forces(
                if self.free_step && !free { h } else { 0.0 },
                Moving::All(n),
            );
            self.forces_current = true;
        }
        if mixed {
            self.release(Moving::Only(&split.free));
        }
        self.free_step = free;
        self.last_substep = h;
        let mut stats = ForceStats::default();
        if free {
            // The end's forces without a window: it would reach into a contact the next,
            // fine, step resolves (and gives its window share).
            self.keep_start_velocities();
            self.kick(0.5 * h, moving);
            self.drift(h, moving);
            stats.merge(self.forces(0.0, moving));
            self.kick(0.5 * h, moving);
        } else {
            for _ in 0..substeps as usize {
                stats.merge(self.substep_once(h, moving));
            }
        }
        if mixed {
            // Without contact forces (released above, and out of every pair's reach since).
            let free = Moving::Only(&split.free);
            self.kick(0.5 * dt, free);
            self.drift(dt, free);
            self.kick(0.5 * dt, free);
        }
        self.check_finite()?;
        self.check_energy(&energy, dt)?;
        let mut report = stats.report(n, substeps as usize, self.particles.kinetic_energy());
        report.fine_particles = match (free, mixed) {
            (true, _) => 0,
            (false, true) => split.fine.len(),
            (false, false) => n,
        };
        Ok(report)
    }

    /// The last fine step's forces (a dashpot's share from a window at a contact's end) get
    /// their trailing half kick at that step, then none: for particles leaving the fine
    /// steps for a whole step (free particles' forces are zero, a no-op).
    fn release(&mut self, leaving: Moving) {
        let (p, h) = (&mut self.particles, self.last_substep);
        let springs = &mut self.wall_springs;
        leaving.each(|i| {
            p.v[i] += p.force[i] * (0.5 * h / p.mass[i]);
            p.omega[i] += p.torque[i] * (0.5 * h / p.inertia[i]);
            p.force[i] = Vec3::zeros();
            p.torque[i] = Vec3::zeros();
            springs[i] = WallSprings::default();
        });
    }

    /// One velocity-Verlet sub-step of length `h`, stage by stage.
    fn substep_once(&mut self, h: f64, moving: Moving) -> ForceStats {
        self.keep_start_velocities();
        self.kick(0.5 * h, moving);
        self.drift(h, moving);
        let stats = self.forces(h, moving);
        self.kick(0.5 * h, moving);
        stats
    }

    fn keep_start_velocities(&mut self) {
        self.v_start.clear();
        self.v_start.extend_from_slice(&self.particles.v);
    }

    /// The contact forces at the current positions: neighbour update, pair forces, then wall
    /// forces of the particles `moving` added on; the springs advance by `h` (0 for a first
    /// evaluation). Pairs are not filtered: a pair out of reach costs a distance test.
    fn forces(&mut self, h: f64, moving: Moving) -> ForceStats {
        if self.v_start.len() != self.particles.len() {
            // A first evaluation: nothing to predict from.
            self.keep_start_velocities();
        }
        self.update_neighbours();
        let mut stats = (self.stepper.pair_forces)(self, h);
        stats.add(&(self.stepper.wall_forces)(self, h, moving));
        stats
    }

    /// Half kick of the particles `moving`: contact forces, gravity and the fluid forces of
    /// the scene's laws.
    fn kick(&mut self, h: f64, moving: Moving) {
        (self.stepper.kick)(self, h, moving)
    }

    /// x += v h for the particles `moving`.
    fn drift(&mut self, h: f64, moving: Moving) {
        let p = &mut self.particles;
        moving.each(|i| p.x[i] += p.v[i] * h);
    }

    /// Rebuilds the pair list when a particle moved more than half the skin (neighbours.rs).
    fn update_neighbours(&mut self) {
        let p = &self.particles;
        self.neighbours.update(&p.x, &p.radius, &p.id);
    }

    /// How far each particle can travel within `dt`, m: `(max(|v|, |u|) + a dt) dt`, the
    /// drag relaxing towards the fluid's `u`, `a` bounding gravity and the pressure-gradient
    /// force (`rho_f / rho_p (|grad p| + |g|)`).
    fn travels(&self, dt: f64) -> Vec<f64> {
        let p = &self.particles;
        // A 2D scene moves in its plane only: the gravity across it does nothing.
        let g = match self.config.plane {
            Some(plane) => Planar::linear(self.config.gravity, &plane.normal).norm(),
            None => self.config.gravity.norm(),
        };
        let coupling = self.config.coupling.as_ref();
        (0..p.len())
            .map(|i| {
                let u = self.fluid.u.get(i).map_or(0.0, |u| u.norm());
                let mut a = g;
                if let Some(c) = coupling.filter(|c| c.pressure_gradient_force) {
                    let grad_p = self.fluid.grad_p.get(i).map_or(0.0, |v| v.norm());
                    let rho_p = p.mass[i] / (std::f64::consts::PI / 6.0 * p.diameter[i].powi(3));
                    a += c.fluid.density / rho_p * (grad_p + g);
                }
                (p.v[i].norm().max(u) + a * dt) * dt
            })
            .collect()
    }

    /// Splits the particles for a fluid step `dt` (multi-rate): `fine`, those that touch or
    /// can reach a wall or another particle within the step, and `free`, the others. What a
    /// particle can reach is `REACH_MARGIN` times what it can travel ([`Scene::travels`]),
    /// and a particle of the fine set may be pushed as fast as the fastest of them (a
    /// contact hands on speed); so a free particle is beyond every window of the fine steps
    /// and, in the next step, beyond its first sub-step's window. Pairs come from the
    /// neighbour list (any in reach: fine at once), rebuilt so that an unlisted pair's gap
    /// exceeds the skin, or, when a particle can travel half the skin, from a search of its
    /// own.
    fn split_by_reach(&mut self, dt: f64) -> Split {
        let n = self.particles.len();
        let travel: Vec<f64> = self.travels(dt).iter().map(|t| REACH_MARGIN * t).collect();
        let furthest = travel.iter().copied().fold(0.0, f64::max);
        if furthest.is_nan() {
            return Split::of(&vec![true; n]);
        }
        let mut fine = vec![false; n];
        // A pair marks both of its particles; one whose two are marked already costs no
        // distance (most of a bed's), and none costs a root.
        let mark = |pairs: &[(u32, u32)], p: &Particles, travel: &[f64], fine: &mut [bool]| {
            for &(i, j) in pairs {
                let (i, j) = (i as usize, j as usize);
                if fine[i] && fine[j] {
                    continue;
                }
                let reach = p.radius[i] + p.radius[j] + travel[i] + travel[j];
                if (p.x[i] - p.x[j]).norm_squared() < reach * reach {
                    (fine[i], fine[j]) = (true, true);
                }
            }
        };
        self.update_neighbours();
        mark(self.neighbours.pairs(), &self.particles, &travel, &mut fine);
        if fine.iter().all(|&f| f) {
            return Split::of(&fine);
        }
        // No pair left out: the list as it is while it holds every pair within the reach
        // (most steps: no rebuild), else rebuilt once, or a search out to what two can travel.
        let covered = {
            let p = &self.particles;
            self.neighbours.covered_gap(&p.x, &p.id)
        };
        let (mut wide, mut fresh) = (None, false);
        let mut fresh_pairs = |scene: &mut Scene, reach: f64| -> Vec<(u32, u32)> {
            if reach < covered && !fresh {
                scene.neighbours.pairs().to_vec()
            } else if reach < scene.neighbours.skin() {
                if !fresh {
                    scene.neighbours.invalidate();
                    scene.update_neighbours();
                    fresh = true;
                }
                scene.neighbours.pairs().to_vec()
            } else {
                let p = &scene.particles;
                let list = wide.get_or_insert_with(|| NeighbourList::new(reach));
                list.set_skin(reach);
                list.update(&p.x, &p.radius, &p.id);
                list.pairs().to_vec()
            }
        };
        if 2.0 * furthest >= covered {
            let pairs = fresh_pairs(self, 2.0 * furthest);
            mark(&pairs, &self.particles, &travel, &mut fine);
        }
        if let Some(walls) = &self.walls {
            let p = &self.particles;
            let mut touches = Vec::new();
            for i in 0..n {
                if !fine[i] {
                    walls.contacts(p.x[i], p.radius[i] + travel[i], &mut touches);
                    fine[i] = !touches.is_empty();
                }
            }
        }
        // The fine set's reach at its fastest member's speed.
        let group = (0..n)
            .filter(|&i| fine[i])
            .map(|i| travel[i])
            .fold(0.0, f64::max);
        if group > 0.0 && fine.iter().any(|&f| !f) {
            let reach = |i: usize| if fine[i] { group } else { travel[i] };
            let pairs = fresh_pairs(self, furthest + group);
            let p = &self.particles;
            let mut reached = fine.clone();
            for &(i, j) in &pairs {
                let (i, j) = (i as usize, j as usize);
                if fine[i] != fine[j] {
                    let gap = (p.x[i] - p.x[j]).norm() - p.radius[i] - p.radius[j];
                    if gap < reach(i) + reach(j) {
                        (reached[i], reached[j]) = (true, true);
                    }
                }
            }
            fine = reached;
        }
        Split::of(&fine)
    }

    /// Stops, naming the particle, before a wall impact it cannot survive: the Hertz overlap
    /// of its approach would exceed its radius (too soft for that speed), or one DEM step
    /// `h` would carry its centre further than its radius (through the wall).
    fn check_wall_impacts(&self, dt: f64, h: f64) -> Result<(), String> {
        let Some(walls) = &self.walls else {
            return Ok(());
        };
        let p = &self.particles;
        let mut touches = Vec::new();
        for i in 0..p.len() {
            let (r, speed_sq) = (p.radius[i], p.v[i].norm_squared());
            // Hertz's overlap reaches r at v^2 = 16/15 E* r^3 / m (= 0.25 E* / rho for a
            // sphere), a step carries the centre r at v = r / h: slower particles need no
            // wall search.
            let e_star = self.wall_laws[p.material[i] as usize].normal.e_star;
            let critical = (16.0 / 15.0 * e_star * r * r * r / p.mass[i]).min(r * r / (h * h));
            if speed_sq < critical {
                continue;
            }
            let speed = speed_sq.sqrt();
            walls.contacts(p.x[i], r + speed * dt, &mut touches);
            for touch in &touches {
                let closing = -p.v[i].dot(&touch.normal);
                if closing <= 0.0 {
                    continue;
                }
                let law = &self.wall_laws[p.material[i] as usize].normal;
                let k = hertz::stiffness(law.e_star, r);
                let overlap = (1.25 * p.mass[i] * closing * closing / k).powf(0.4);
                let material = &self.config.material_names[p.material[i] as usize];
                if overlap >= r {
                    return Err(format!(
                        "particle {} (diameter {:e} m, material {material}) at {:?} approaches a wall at {closing:e} m/s: its Hertz overlap would be {overlap:e} m, more than its radius, and it would pass through the wall; raise youngsModulus of {material} (or of the wallMaterial), or lower the impact speed",
                        p.id[i], p.diameter[i], p.x[i].as_slice()
                    ));
                }
                if closing * h >= r {
                    return Err(format!(
                        "particle {} (diameter {:e} m, material {material}) at {:?} approaches a wall at {closing:e} m/s: one DEM step of {h:e} s carries its centre {:e} m, more than its radius, through the wall; raise collisionResolutionSteps",
                        p.id[i], p.diameter[i], p.x[i].as_slice(), closing * h
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> Result<(), String> {
        let p = &self.particles;
        for i in 0..p.len() {
            if !(p.x[i].iter().all(|c| c.is_finite()) && p.v[i].iter().all(|c| c.is_finite())) {
                return Err(format!(
                    "particle {} (diameter {}) has a non-finite position or velocity: the DEM step is unstable; raise collisionResolutionSteps",
                    p.id[i], p.diameter[i]
                ));
            }
        }
        Ok(())
    }

    /// Keeps a copy of the whole state at DEM time `time` (s), replacing the last one: the
    /// solver keeps each step that passed its checks, to write if a later one diverges.
    pub fn keep_state(&mut self, time: f64) {
        self.kept = None;
        self.kept = Some((Box::new(self.clone()), time));
    }

    /// The kept state as [`Scene::state_text`] writes it (`None`: nothing kept).
    pub fn kept_state_text(&self, object: &str) -> Option<String> {
        self.kept
            .as_ref()
            .map(|(scene, time)| scene.state_text(*time, object))
    }

    /// Removes the particles located in no cell (cell < 0: they left the mesh); returns how
    /// many. The others keep their order, their springs and the step's fluid values.
    pub fn remove_lost(&mut self) -> usize {
        let keep: Vec<bool> = self.particles.cell.iter().map(|&c| c >= 0).collect();
        let lost = keep.iter().filter(|k| !**k).count();
        if lost > 0 {
            self.particles.retain(&keep);
            retain_flagged(&mut self.wall_springs, &keep);
            self.fluid.retain(&keep);
            self.neighbours.invalidate();
        }
        lost
    }

    /// Adds an injector from its settings and its patch as triangles (`points` 3 doubles a
    /// point, `triangles` 3 point indices each) with outward unit normals (3 doubles a
    /// triangle). In a 2D scene it places on the mid-plane. The largest diameter it can give
    /// sets the neighbour skin and the wall bins from now on, so a scene that starts empty
    /// is binned for its particles: add the injectors before the walls.
    pub fn add_injector(
        &mut self,
        settings: InjectionSettings,
        points: &[f64],
        triangles: &[u32],
        outward_normals: &[f64],
    ) -> Result<(), String> {
        let name = settings.name.clone();
        let what = |k: &str| format!("injection/{name}: patch {k}: length is not a multiple of 3");
        let points = vectors(points).ok_or_else(|| what("points"))?;
        let normals = vectors(outward_normals).ok_or_else(|| what("normals"))?;
        if !triangles.len().is_multiple_of(3) {
            return Err(what("triangles"));
        }
        let triangles: Vec<[u32; 3]> = triangles
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let two_d = self.config.plane.map(|plane| MidPlane {
            empty_direction: plane.normal,
            position: plane.offset,
        });
        let injector = Injector::new(
            settings,
            self.config.materials.len(),
            points,
            &triangles,
            normals,
            two_d,
        )?;
        let d = injector.settings().diameter.max_diameter();
        if d > self.d_max {
            self.d_max = d;
            self.neighbours
                .set_skin(self.config.neighbour_skin * self.d_max);
        }
        self.injectors.push(injector);
        Ok(())
    }

    pub fn injectors(&self) -> &[Injector] {
        &self.injectors
    }

    /// Adds the particles the injectors release in (t_from, t_to] (with those still pending
    /// from earlier steps); they carry no cell until the next locate. Returns how many.
    pub fn inject(&mut self, t_from: f64, t_to: f64) -> Result<usize, String> {
        let mut added = 0;
        for k in 0..self.injectors.len() {
            let new = {
                let p = &self.particles;
                self.injectors[k].inject(t_from, t_to, &p.x, &p.radius)?
            };
            for p in &new {
                self.insert(p);
            }
            added += new.len();
        }
        self.bookkeeping.record_injected(added as u64);
        Ok(added)
    }

    /// Particles that left through the boundary patch `patch` (removed by
    /// [`Scene::remove_lost`] afterwards).
    pub fn record_left(&mut self, patch: &str, n: u64) {
        self.bookkeeping.record_left(patch, n);
    }

    /// Particles that left the mesh by no known patch.
    pub fn record_lost(&mut self, n: u64) {
        self.bookkeeping.record_lost(n);
    }

    pub fn bookkeeping(&self) -> &Bookkeeping {
        &self.bookkeeping
    }

    /// initial + injected == in the scene + left + lost, or an error that gives each term.
    pub fn check_bookkeeping(&self) -> Result<(), String> {
        self.bookkeeping.check(self.particles.len())
    }

    /// The pairs (i, j), i < j, of particles that overlap now, from a hash grid of cells
    /// 2 r_max wide (independent of the neighbour list, which may be stale between steps).
    pub fn touching_pairs(&self) -> Vec<(u32, u32)> {
        self.touching_pairs_at(&self.particles.x)
    }

    /// [`Scene::touching_pairs`] with the particles at the positions `x`.
    fn touching_pairs_at(&self, x: &[Vec3]) -> Vec<(u32, u32)> {
        let p = &self.particles;
        let n = p.len();
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let mut pairs = Vec::new();
        if n < 2 || r_max <= 0.0 {
            return pairs;
        }
        let bin = 2.0 * r_max;
        let key = |x: &Vec3| {
            [
                (x.x / bin).floor() as i64,
                (x.y / bin).floor() as i64,
                (x.z / bin).floor() as i64,
            ]
        };
        let mut grid: std::collections::HashMap<[i64; 3], Vec<u32>> =
            std::collections::HashMap::new();
        for (i, xi) in x.iter().enumerate() {
            grid.entry(key(xi)).or_default().push(i as u32);
        }
        for i in 0..n {
            let c = key(&x[i]);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(cell) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                            continue;
                        };
                        for &j in cell {
                            let j = j as usize;
                            if j <= i {
                                continue;
                            }
                            let reach = p.radius[i] + p.radius[j];
                            if (x[i] - x[j]).norm_squared() < reach * reach {
                                pairs.push((i as u32, j as u32));
                            }
                        }
                    }
                }
            }
        }
        pairs
    }

    /// The aggregates (groups of two or more particles in contact) now, labelled by their
    /// smallest global id (aggregates.rs).
    pub fn aggregates(&self) -> Aggregates {
        aggregates::aggregates(&self.particles.id, &self.touching_pairs())
    }

    /// Per particle: whether it touched a wall at the last force evaluation.
    pub fn wall_touching(&self) -> Vec<bool> {
        self.wall_springs.iter().map(|s| s.count > 0).collect()
    }

    /// Per-cell voidage, exchange coefficient K / rho_f and K Up / rho_f (coupling.rs), from
    /// the particles' cells; returns the number of cells clipped at minVoidage.
    pub fn exchange(&self, out: CellFields) -> Result<usize, String> {
        (self.stepper.exchange)(self, out)
    }
}

fn exchange<K: ExchangeLaw>(scene: &Scene, out: CellFields) -> Result<usize, String> {
    coupling::cell_fields::<K>(
        &scene.particles,
        scene.config.coupling.as_ref(),
        &scene.fluid,
        out,
    )
}

/// The plane's normal of a 2D scene (unused in 3D).
fn plane_normal(config: &Config) -> Vec3 {
    config.plane.map_or_else(Vec3::zeros, |plane| plane.normal)
}

/// Half kick without a fluid: contact forces and gravity, in the motion `D` allows.
fn dry_kick<D: Motion>(scene: &mut Scene, h: f64, moving: Moving) {
    let p = &mut scene.particles;
    let g = scene.config.gravity;
    let n = plane_normal(&scene.config);
    moving.each(|i| {
        p.v[i] = D::linear(p.v[i] + (p.force[i] / p.mass[i] + g) * h, &n);
        p.omega[i] = D::angular(p.omega[i] + p.torque[i] * (h / p.inertia[i]), &n);
    });
}

/// Half kick in a fluid: contact forces, gravity, the pressure-gradient force `P`, and the
/// exact drag (`K`) and fluid-torque (`T`) relaxation (integrate.rs), in the motion `D`
/// allows.
fn coupled_kick<K: ExchangeLaw, P: PressureForce, T: FluidTorque, D: Motion>(
    scene: &mut Scene,
    h: f64,
    moving: Moving,
) {
    let p = &mut scene.particles;
    let g = scene.config.gravity;
    let n = plane_normal(&scene.config);
    let c = scene
        .config
        .coupling
        .as_ref()
        .expect("the coupled kick is picked for coupled scenes only");
    let f = &scene.fluid;
    moving.each(|i| {
        let d = p.diameter[i];
        let mut a = p.force[i] / p.mass[i] + g;
        P::add(&mut a, f.grad_p[i], g, c.fluid.density, d, p.mass[i]);
        let k = f.coefficient_of::<K>(c, i, d, (f.u[i] - p.v[i]).norm());
        p.v[i] = D::linear(kick(p.v[i], a, f.u[i], k / p.mass[i], h), &n);
        let alpha = p.torque[i] / p.inertia[i];
        let omega = T::kick(
            p.omega[i],
            alpha,
            f.half_vorticity[i],
            c.fluid.viscosity,
            d,
            p.inertia[i],
            h,
        );
        p.omega[i] = D::angular(omega, &n);
    });
}

/// Force and torque sums of one thread's share of the pairs (no atomics: each thread owns
/// its buffer; the buffers are added up afterwards).
#[derive(Clone, Default)]
struct ForceBuffer {
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    stats: ForceStats,
}

impl ForceBuffer {
    fn reset(&mut self, n: usize) {
        self.force.clear();
        self.force.resize(n, Vec3::zeros());
        self.torque.clear();
        self.torque.resize(n, Vec3::zeros());
        self.stats = ForceStats::default();
    }
}

/// Pairs below this count run on one thread: rayon's start-up would cost more than it saves.
const PARALLEL_PAIRS: usize = 4096;

/// Pair forces and torques into the particles' arrays (which they overwrite); the springs
/// advance by the step `h`.
fn pair_forces<C: Cohesion, R: Rolling>(scene: &mut Scene, h: f64) -> ForceStats {
    let Scene {
        particles: p,
        neighbours,
        pair_laws,
        config,
        buffers,
        v_start,
        ..
    } = scene;
    let n = p.len();
    let n_materials = config.materials.len();
    let (pairs, history) = neighbours.pairs_and_history_mut();
    // The widest window of a pair, |v_i - v_j| h / 2 <= v_max h.
    let reach_max = h * p
        .v
        .iter()
        .map(|v| v.norm_squared())
        .fold(0.0, f64::max)
        .sqrt();

    let threads = if pairs.len() < PARALLEL_PAIRS {
        1
    } else {
        rayon::current_num_threads()
    };
    buffers.resize_with(threads, ForceBuffer::default);
    // Thread 0 sums straight into the particles' own arrays.
    std::mem::swap(&mut buffers[0].force, &mut p.force);
    std::mem::swap(&mut buffers[0].torque, &mut p.torque);
    let chunk = pairs.len().div_ceil(threads).max(1);
    let particles: &Particles = p;
    if threads == 1 {
        buffers[0].reset(n);
        pair_share::<C, R>(
            particles,
            v_start,
            reach_max,
            pair_laws,
            n_materials,
            pairs,
            history,
            &mut buffers[0],
            h,
        );
    } else {
        pairs
            .par_chunks(chunk)
            .zip(history.par_chunks_mut(chunk))
            .zip(buffers.par_iter_mut())
            .for_each(|((pairs, history), buffer)| {
                buffer.reset(n);
                pair_share::<C, R>(
                    particles,
                    v_start,
                    reach_max,
                    pair_laws,
                    n_materials,
                    pairs,
                    history,
                    buffer,
                    h,
                );
            });
    }
    let (first, rest) = buffers.split_at_mut(1);
    let first = &mut first[0];
    for other in rest.iter() {
        for i in 0..n {
            first.force[i] += other.force[i];
            first.torque[i] += other.torque[i];
        }
        first.stats.add(&other.stats);
    }
    std::mem::swap(&mut first.force, &mut p.force);
    std::mem::swap(&mut first.torque, &mut p.torque);
    first.stats
}

/// Wall forces and torques with the normal law `N`, added to the particles' arrays; the
/// springs (kept per wall feature) advance by the step `h`.
fn wall_forces<N: NormalLaw, C: Cohesion, R: Rolling>(
    scene: &mut Scene,
    h: f64,
    moving: Moving,
) -> ForceStats {
    let Scene {
        particles: p,
        v_start,
        walls,
        wall_springs,
        wall_touches,
        wall_laws,
        ..
    } = scene;
    let mut stats = ForceStats::default();
    let Some(walls) = walls else {
        return stats;
    };
    moving.each(|i| {
        // Out to where the step's window may reach into a contact (hertz.rs): |v| h / 2
        // (no root for a particle at rest, most of a bed).
        let r = p.radius[i];
        let speed_sq = p.v[i].norm_squared();
        let reach = if speed_sq * h * h < 1e-6 * r * r {
            1e-3 * r
        } else {
            0.5 * h * speed_sq.sqrt()
        };
        walls.contacts(p.x[i], r + reach, wall_touches);
        let old = wall_springs[i];
        let mut springs = WallSprings::default();
        let law = &wall_laws[p.material[i] as usize];
        for touch in wall_touches.iter() {
            let overlap = touch.overlap - reach;
            let arm = r - overlap;
            let c = Contact {
                normal: touch.normal,
                overlap,
                radius: r,
                mass: p.mass[i],
                velocity: p.v[i] - (p.omega[i] * arm).cross(&touch.normal),
                spin: p.omega[i],
                area: C::wall_area(r, arm),
            };
            let mut shear = old.find(touch.feature);
            let predicted = (p.v[i] - v_start[i]).dot(&touch.normal);
            let f = contact::force_with::<N, C, R>(law, &c, predicted, &mut shear, h);
            p.force[i] += f.force;
            p.torque[i] -= touch.normal.cross(&f.tangential) * arm;
            if let Some(rolling) = f.rolling {
                p.torque[i] += rolling;
            }
            if overlap > 0.0 {
                springs.push(touch.feature, shear);
                stats.touch_wall(overlap / p.diameter[i]);
            }
        }
        wall_springs[i] = springs;
    });
    stats
}

/// The pair loop over one share of the pairs, summing into `out`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_share<C: Cohesion, R: Rolling>(
    p: &Particles,
    v_start: &[Vec3],
    reach_max: f64,
    pair_laws: &[PairLaw],
    n_materials: usize,
    pairs: &[(u32, u32)],
    history: &mut [Vec3],
    out: &mut ForceBuffer,
    h: f64,
) {
    for (&(i, j), shear) in pairs.iter().zip(history.iter_mut()) {
        let (i, j) = (i as usize, j as usize);
        let offset = p.x[i] - p.x[j];
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let reach = ri + rj;
        let dist_sq = offset.norm_squared();
        let excess = dist_sq - reach * reach;
        if excess >= 0.0 {
            *shear = Vec3::zeros();
            // Beyond any window (`w <= reach_max`): most pairs, without their velocities.
            if excess >= reach_max * (2.0 * reach + reach_max) {
                continue;
            }
            // Apart, but the step's window may reach into a contact (hertz.rs): the gap
            // `dist - reach` is below `w = |v_i - v_j| h / 2` iff `excess < 2 reach w + w^2`,
            // tested without a root.
            let w_sq = 0.25 * h * h * (p.v[i] - p.v[j]).norm_squared();
            let rest = excess - w_sq;
            if rest > 0.0 && rest * rest >= 4.0 * reach * reach * w_sq {
                continue;
            }
        }
        let dist = dist_sq.sqrt();
        let normal = offset / dist;
        let overlap = reach - dist;
        // Lever arms from each centre to the middle of the overlap.
        let (ai, aj) = (ri - 0.5 * overlap, rj - 0.5 * overlap);
        let (mi, mj) = (p.mass[i], p.mass[j]);
        let c = Contact {
            normal,
            overlap,
            radius: ri * rj / reach,
            mass: mi * mj / (mi + mj),
            velocity: p.v[i] - p.v[j] - (p.omega[i] * ai + p.omega[j] * aj).cross(&normal),
            spin: p.omega[i] - p.omega[j],
            area: C::pair_area(ri, rj, dist),
        };
        let law = &pair_laws[p.material[i] as usize * n_materials + p.material[j] as usize];
        // h/2 a_n along the normal: the velocity predicted at the point (hertz.rs).
        let predicted = (p.v[i] - v_start[i] - p.v[j] + v_start[j]).dot(&normal);
        let f = contact::force_with::<Tsuji, C, R>(law, &c, predicted, shear, h);
        out.force[i] += f.force;
        out.force[j] -= f.force;
        let arm = normal.cross(&f.tangential);
        out.torque[i] -= arm * ai;
        out.torque[j] -= arm * aj;
        if let Some(rolling) = f.rolling {
            out.torque[i] += rolling;
            out.torque[j] -= rolling;
        }
        if overlap > 0.0 {
            out.stats.touch(overlap / (2.0 * ri.min(rj)));
        }
    }
}

#[cfg(test)]
mod tests {
    //! The pipeline: each stage's effect, their order, and the stepper the match picks.

    use super::*;
    use crate::contact::{Interaction, Material};

    const GLASS: Material = Material {
        density: 2500.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };

    pub(super) fn interaction(chi: f64, mu_r: f64) -> Interaction {
        Interaction {
            restitution: 0.5,
            friction: 0.4,
            cohesion_energy_density: chi,
            rolling_friction: mu_r,
        }
    }

    pub(super) fn config(gravity: Vec3, pair: Interaction, wall: Interaction) -> Config {
        Config {
            material_names: vec!["glass".into()],
            materials: vec![GLASS],
            wall_material: GLASS,
            pair,
            wall,
            gravity,
            coupling: None,
            collision_resolution_steps: 30.0,
            min_impact_velocity: 0.1,
            neighbour_skin: 0.5,
            stepping: Default::default(),
            plane: None,
        }
    }

    pub(super) fn ball(x: Vec3, v: Vec3, omega: Vec3, d: f64) -> ParticleInit {
        ParticleInit {
            position: x,
            velocity: v,
            angular_velocity: omega,
            diameter: d,
            material: 0,
        }
    }

    pub(super) const DRY: FluidSample = FluidSample {
        velocity: &[],
        half_vorticity: &[],
        pressure_gradient: &[],
        voidage: &[],
        kernel_radius: &[],
        cell_size: &[],
    };

    #[test]
    fn a_free_particle_drifts_as_the_exact_parabola() {
        // Constant acceleration: velocity Verlet is exact, whatever the number of sub-steps.
        let g = Vec3::new(0.3, -9.81, 1.2);
        let (x0, v0, w0) = (
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.5, 0.0, -0.2),
            Vec3::new(4.0, 5.0, 6.0),
        );
        let mut scene = Scene::from_config(
            config(g, interaction(0.0, 0.0), interaction(0.0, 0.0)),
            &[ball(x0, v0, w0, 1e-3)],
        );
        let (mut t, dt) = (0.0, 0.013);
        for _ in 0..10 {
            let report = scene.advance(dt, &DRY).unwrap();
            assert_eq!((report.contacts, report.wall_contacts), (0, 0));
            t += dt;
        }
        let p = scene.particles();
        let x = x0 + v0 * t + g * (0.5 * t * t);
        // Round-off of some 10^4 sub-steps.
        let v = v0 + g * t;
        assert!((p.x[0] - x).norm() < 1e-13 * x.norm(), "{} vs {x}", p.x[0]);
        assert!((p.v[0] - v).norm() < 1e-12 * v.norm(), "{} vs {v}", p.v[0]);
        // Nothing turns a free particle.
        assert_eq!(p.omega[0], w0);
    }

    /// One particle resting into the floor z = 0 (two triangles), no friction.
    fn pressed(z: f64, vz: f64) -> Scene {
        let dry = Interaction {
            friction: 0.0,
            ..interaction(0.0, 0.0)
        };
        let g = Vec3::new(0.0, 0.0, -9.81);
        let mut scene = Scene::from_config(
            config(g, dry, dry),
            &[ball(
                Vec3::new(0.0, 0.0, z),
                Vec3::new(0.0, 0.0, vz),
                Vec3::zeros(),
                1e-3,
            )],
        );
        let l = 0.01;
        let points = [-l, -l, 0.0, l, -l, 0.0, l, l, 0.0, -l, l, 0.0];
        scene.set_walls(&points, &[0, 1, 2, 0, 2, 3]).unwrap();
        scene
    }

    #[test]
    fn a_substep_is_kick_drift_forces_kick_in_that_order() {
        // By hand: v' = v + h/2 (F(x, v)/m + g); x' = x + h v'; v'' = v' + h/2 (F/m + g), F
        // the Hertz-Tsuji force of the floor over the step at x' (hertz.rs), given the
        // half-kicked velocity v' and the start acceleration's share h/2 a = v' - v; the first
        // evaluation (h = 0) is the point value.
        let (r, z0, v0) = (0.5e-3, 0.5e-3 - 2e-6, -0.05);
        let mut scene = pressed(z0, v0);
        let h = scene.substep();
        let p = scene.particles();
        let (m, g) = (p.mass[0], -9.81);
        let law = scene.wall_laws[0].normal;
        let k = hertz::stiffness(law.e_star, r);
        let force = |z: f64, v: f64, predicted: f64, h: f64| {
            hertz::normal_force_over_step(k, law.alpha, m, r - z, v, predicted, h)
        };
        let v_half = v0 + 0.5 * h * (force(z0, v0, 0.0, 0.0) / m + g);
        let z1 = z0 + h * v_half;
        let f1 = force(z1, v_half, v_half - v0, h);
        let v1 = v_half + 0.5 * h * (f1 / m + g);

        let report = scene.advance(h, &DRY).unwrap();
        assert_eq!((report.substeps, report.wall_contacts), (1, 1));
        let p = scene.particles();
        assert!((p.x[0].z / z1 - 1.0).abs() < 1e-15, "{} vs {z1}", p.x[0].z);
        assert!((p.v[0].z / v1 - 1.0).abs() < 1e-12, "{} vs {v1}", p.v[0].z);
        assert_eq!(
            (p.x[0].x, p.x[0].y, p.v[0].x, p.v[0].y),
            (0.0, 0.0, 0.0, 0.0)
        );
        // The force kept for the next sub-step's first half kick is the one at z1.
        assert!((p.force[0].z / f1 - 1.0).abs() < 1e-12);
        // h = 0 is the point value of the law.
        assert_eq!(
            force(z0, v0, 0.0, 0.0),
            hertz::normal_force(k, law.alpha, m, r - z0, v0)
        );
    }

    /// Two unequal spheres overlapping, sliding and spinning past each other.
    fn pair(pair: Interaction) -> Scene {
        let zero = Vec3::zeros();
        Scene::from_config(
            config(zero, pair, interaction(0.0, 0.0)),
            &[
                ball(
                    zero,
                    Vec3::new(0.01, 0.02, -0.01),
                    Vec3::new(1.0, -2.0, 3.0),
                    1e-3,
                ),
                ball(
                    Vec3::new(0.4e-3, 0.6e-3, 0.5e-3),
                    Vec3::new(-0.02, 0.0, 0.01),
                    Vec3::new(-4.0, 0.5, 2.0),
                    0.8e-3,
                ),
            ],
        )
    }

    #[test]
    fn a_pairs_forces_are_equal_and_opposite_and_conserve_momentum() {
        for laws in [interaction(0.0, 0.0), interaction(1e4, 0.1)] {
            let mut scene = pair(laws);
            let p = scene.particles();
            let momentum = |p: &Particles| p.v[0] * p.mass[0] + p.v[1] * p.mass[1];
            let before = momentum(p);
            let report = scene.advance(1e-5, &DRY).unwrap();
            assert_eq!(report.contacts, 1);
            let p = scene.particles();
            assert!(p.force[0].norm() > 0.0);
            assert_eq!(p.force[0], -p.force[1]);
            // Angular momentum about the contact point is kept too: the torques are those
            // of -F_t at the lever arms (plus the rolling torque's +-M).
            assert!((momentum(p) - before).norm() < 1e-15 * before.norm().max(1e-12));
        }
    }

    #[test]
    fn the_match_picks_cohesion_and_rolling_iff_asked() {
        let off = pair(interaction(0.0, 0.0));
        assert_eq!(off.laws(), Laws::default());
        for (chi, mu_r) in [(1e4, 0.0), (0.0, 0.1), (1e4, 0.1)] {
            let mut on = pair(interaction(chi, mu_r));
            let mut off = pair(interaction(0.0, 0.0));
            let laws = on.laws();
            assert_eq!((laws.cohesion, laws.rolling), (chi > 0.0, mu_r > 0.0));
            assert!(!laws.coupled && !laws.pressure_gradient_force && !laws.fluid_torque);
            on.forces(0.0, Moving::All(2));
            off.forces(0.0, Moving::All(2));
            let (a, b) = (on.particles(), off.particles());
            let p = a;
            let offset = p.x[0] - p.x[1];
            let dist = offset.norm();
            let normal = offset / dist;
            // Cohesion pulls by chi A along -n, nothing else.
            let pull =
                chi * crate::contact::cohesion::sphere_sphere_area(p.radius[0], p.radius[1], dist);
            let along = (a.force[0] - b.force[0]).dot(&normal);
            assert!(
                (along + pull).abs() < 1e-12 * b.force[0].norm(),
                "{along} vs {pull}"
            );
            // Rolling resistance turns the spheres, it does not push them.
            let torque = a.torque[0] - b.torque[0];
            if mu_r > 0.0 {
                assert!(torque.norm() > 0.0);
                assert!(torque.dot(&normal).abs() < 1e-12 * torque.norm());
            } else {
                assert_eq!(torque, Vec3::zeros());
            }
        }
    }

    #[test]
    fn removing_a_particle_keeps_the_others_spring_history() {
        // A row of three touching spheres along x, sliding sideways: two springs.
        let d = 1e-3;
        let zero = Vec3::zeros();
        let row: Vec<ParticleInit> = (0..3)
            .map(|k| {
                ball(
                    Vec3::new(k as f64 * (d - 1e-6), 0.0, 0.0),
                    Vec3::new(0.0, 0.01 * k as f64, 0.0),
                    zero,
                    d,
                )
            })
            .collect();
        let mut scene = Scene::from_config(
            config(zero, interaction(0.0, 0.0), interaction(0.0, 0.0)),
            &row,
        );
        scene.advance(1e-4, &DRY).unwrap();
        let springs = |scene: &mut Scene| -> Vec<(u64, u64, Vec3)> {
            let ids = scene.particles.id.clone();
            let (pairs, history) = scene.neighbours.pairs_and_history_mut();
            pairs
                .iter()
                .zip(history.iter())
                .filter(|(_, s)| s.norm() > 0.0)
                .map(|(&(i, j), s)| {
                    let (a, b) = (ids[i as usize], ids[j as usize]);
                    (a.min(b), a.max(b), *s * if a < b { 1.0 } else { -1.0 })
                })
                .collect()
        };
        let before = springs(&mut scene);
        assert_eq!(before.len(), 2, "{before:?}");
        // The solver's locate step finds particle 0 outside the mesh.
        scene.cells_mut().copy_from_slice(&[-1, 7, 7]);
        assert_eq!(scene.remove_lost(), 1);
        assert_eq!(scene.ids(), &[1, 2]);
        assert_eq!(scene.cells(), &[7, 7]);
        assert_eq!(scene.index_of(2), Some(1));
        assert_eq!(scene.index_of(0), None);
        scene.update_neighbours();
        let after = springs(&mut scene);
        assert_eq!(after, vec![before[1]], "{before:?} -> {after:?}");
    }

    /// A small pile in the plane z = Z0 on the floor y = 0 (the floor's triangles stand
    /// across the plane), falling and colliding for 30 ms; `planar` makes it a 2D scene.
    fn pile(planar: bool, gravity: Vec3, off_plane: f64) -> Scene {
        const Z0: f64 = 2e-4;
        let mut c = config(gravity, interaction(0.0, 0.0), interaction(0.0, 0.0));
        c.plane = planar.then_some(crate::settings::Plane {
            normal: Vec3::z(),
            offset: Z0,
        });
        let d = 1e-3;
        let particles: Vec<ParticleInit> = (0..6)
            .map(|k| {
                let k = k as f64;
                ball(
                    Vec3::new(
                        0.9 * d * (k % 3.0 - 1.0) + 1e-5 * k,
                        d * (0.6 + 0.95 * (k / 3.0).floor()),
                        Z0 + off_plane,
                    ),
                    Vec3::new(0.02 * (k - 2.5), -0.05, off_plane * 1e3),
                    Vec3::new(off_plane * 1e4, -off_plane * 1e4, 10.0 * (k - 3.0)),
                    d * (1.0 - 0.05 * k),
                )
            })
            .collect();
        let mut scene = Scene::from_config(c, &particles);
        let l = 0.05;
        let points = [-l, 0.0, -l, l, 0.0, -l, l, 0.0, l, -l, 0.0, l];
        scene.set_walls(&points, &[0, 2, 1, 0, 3, 2]).unwrap();
        let mut contacts = (0, 0);
        for _ in 0..30 {
            let r = scene.advance(1e-3, &DRY).unwrap();
            contacts = (
                contacts.0.max(r.wall_contacts),
                contacts.1 + usize::from(r.max_overlap_by_diameter > 0.0),
            );
        }
        // The clean pile has contacts all along (the counts are those at a step's end:
        // walls there; a step's largest overlap shows the pairs inside it).
        assert!(
            off_plane > 0.0 || (contacts.0 > 0 && contacts.1 > 20),
            "{contacts:?}"
        );
        scene
    }

    #[test]
    fn a_planar_scene_moves_as_the_3d_one_in_its_plane_and_never_leaves_it() {
        let g = Vec3::new(0.0, -9.81, 0.0);
        let (free, planar) = (pile(false, g, 0.0), pile(true, g, 0.0));
        assert!(planar.laws().planar && !free.laws().planar);
        let (a, b) = (free.particles(), planar.particles());
        // In-plane initial conditions: the 2D scene's motion is the 3D one's, bit for bit.
        // (Here the 3D one stays in the plane exactly too; a sphere rolling off a floor's
        // edge would give it round-off across the plane, 1e-19 m/s.)
        let in_plane = |p: &Particles| -> Vec<[f64; 5]> {
            (0..p.len())
                .map(|i| [p.x[i].x, p.x[i].y, p.v[i].x, p.v[i].y, p.omega[i].z])
                .collect()
        };
        assert_eq!(in_plane(a), in_plane(b));
        let across = |p: &Particles| -> f64 {
            (0..p.len())
                .map(|i| {
                    (p.x[i].z - 2e-4)
                        .abs()
                        .max(p.v[i].z.abs())
                        .max(p.omega[i].x.abs())
                        .max(p.omega[i].y.abs())
                })
                .fold(0.0, f64::max)
        };
        assert_eq!((across(a), across(b)), (0.0, 0.0));
        // Out of plane at start and a gravity across the plane: the 2D scene puts the
        // particles on the plane, takes the velocity and spin across it away, and ignores the
        // gravity's normal part: the same motion again, never out of the plane.
        let tilted = pile(true, g + Vec3::new(0.0, 0.0, 3.0), 1e-4);
        let c = tilted.particles();
        assert_eq!(in_plane(c), in_plane(b));
        assert_eq!(across(c), 0.0);
        // While the 3D scene leaves the plane.
        let drifting = pile(false, g + Vec3::new(0.0, 0.0, 3.0), 1e-4);
        assert!(drifting.particles().x.iter().all(|x| x.z > 2e-4 + 1e-4));
    }

    /// The floor z = 0 (two triangles, 2 cm square) under one sphere of diameter `d` and
    /// Young's modulus `e`, at height `z` moving at `vz`, gravity on.
    fn over_floor(e: f64, d: f64, z: f64, vz: f64) -> Scene {
        let stiff = Material {
            youngs_modulus: e,
            ..GLASS
        };
        let dry = Interaction {
            friction: 0.0,
            ..interaction(0.0, 0.0)
        };
        let mut c = config(Vec3::new(0.0, 0.0, -9.81), dry, dry);
        c.collision_resolution_steps = 60.0;
        (c.materials, c.wall_material) = (vec![stiff], stiff);
        let mut scene = Scene::from_config(
            c,
            &[ball(
                Vec3::new(0.0, 0.0, z),
                Vec3::new(0.0, 0.0, vz),
                Vec3::zeros(),
                d,
            )],
        );
        let l = 0.01;
        let points = [-l, -l, 0.0, l, -l, 0.0, l, l, 0.0, -l, l, 0.0];
        scene.set_walls(&points, &[0, 1, 2, 0, 2, 3]).unwrap();
        scene
    }

    #[test]
    fn a_particle_out_of_reach_takes_one_step_and_one_in_reach_the_fine_ones() {
        // Issue 12: a free 10 um particle of E = 7e10 Pa took 629,086 sub-steps per 1e-3 s.
        let (d, dt) = (10e-6, 1e-3);
        let (z0, v0) = (5e-3, -0.5);
        let mut scene = over_floor(7e10, d, z0, v0);
        let fine = (dt / scene.substep()).ceil() as usize;
        assert!(fine > 1000, "{fine}");
        let mut t = 0.0;
        for _ in 0..3 {
            let report = scene.advance(dt, &DRY).unwrap();
            assert_eq!(report.substeps, 1);
            t += dt;
        }
        // Velocity Verlet under constant gravity is exact at any step: the whole step's
        // trajectory is the all-fine one's (the parabola) to round-off.
        let z = z0 + v0 * t - 0.5 * 9.81 * t * t;
        let p = scene.particles();
        assert!((p.x[0].z - z).abs() < 1e-15, "{} vs {z}", p.x[0].z);
        assert!((p.v[0].z - (v0 - 9.81 * t)).abs() < 1e-15);
        // Within reach of the floor in the coming step (its gap 3.5e-3 m closes at 0.53 m/s
        // within 1e-2 s): the fine steps.
        let report = scene.advance(1e-2, &DRY).unwrap();
        assert!(report.substeps > 1000, "{report:?}");
    }

    /// A pair colliding head-on in flight (1 mm, 0.3 m/s each) beside five smaller free
    /// particles, gravity on; `multi_rate` as given. Returns the scene after 3 ms, the pair's
    /// restitution and the largest sub-step count and fine-set size of a step.
    fn pair_beside_free_ones(multi_rate: bool) -> (Scene, f64, usize, usize) {
        let mut c = config(
            Vec3::new(0.0, 0.0, -9.81),
            interaction(0.0, 0.0),
            interaction(0.0, 0.0),
        );
        c.stepping.multi_rate = multi_rate;
        let (d, v) = (1e-3, 0.3);
        let mut particles = vec![
            ball(
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(v, 0.0, 0.0),
                Vec3::zeros(),
                d,
            ),
            ball(
                Vec3::new(1.2 * d, 0.0, 0.0),
                Vec3::new(-v, 0.0, 0.0),
                Vec3::zeros(),
                d,
            ),
        ];
        for k in 0..5 {
            let k = k as f64;
            particles.push(ball(
                Vec3::new(-0.02 + 8e-3 * k, 0.01, 0.005 * k),
                Vec3::new(0.01 * k, -0.02, 0.05 - 0.03 * k),
                Vec3::new(k, 2.0, -3.0),
                0.5 * d * (1.0 - 0.1 * k),
            ));
        }
        let mut scene = Scene::from_config(c, &particles);
        let (mut substeps, mut fine) = (0, 0);
        for _ in 0..30 {
            let r = scene.advance(1e-4, &DRY).unwrap();
            substeps = substeps.max(r.substeps);
            fine = fine.max(r.fine_particles);
        }
        let p = scene.particles();
        let e = (p.v[1].x - p.v[0].x) / (2.0 * v);
        (scene, e, substeps, fine)
    }

    #[test]
    fn multi_rate_free_particles_follow_the_all_fine_run_and_the_pair_keeps_its_restitution() {
        let (multi, e_multi, steps_multi, fine_multi) = pair_beside_free_ones(true);
        let (all, e_all, steps_all, fine_all) = pair_beside_free_ones(false);
        // Only the pair took the fine steps, at its own (larger) particles' sub-step.
        assert_eq!((fine_multi, fine_all), (2, 7));
        assert!(steps_multi < steps_all, "{steps_multi} vs {steps_all}");
        // Its restitution is the input's either way (cohesion off: within 0.1 %).
        assert!((e_multi / 0.5 - 1.0).abs() < 1e-3, "{e_multi}");
        assert!((e_all / 0.5 - 1.0).abs() < 1e-3, "{e_all}");
        // The free ones took one step a fluid step: the exact parabola, as in the all-fine
        // run, to round-off.
        let t = 30.0 * 1e-4;
        let g = Vec3::new(0.0, 0.0, -9.81);
        let (a, b) = (multi.particles(), all.particles());
        for i in 2..7 {
            let k = (i - 2) as f64;
            let (x0, v0) = (
                Vec3::new(-0.02 + 8e-3 * k, 0.01, 0.005 * k),
                Vec3::new(0.01 * k, -0.02, 0.05 - 0.03 * k),
            );
            let x = x0 + v0 * t + g * (0.5 * t * t);
            assert!((a.x[i] - x).norm() < 1e-15, "{i}: {} vs {x}", a.x[i]);
            assert!(
                (a.x[i] - b.x[i]).norm() < 1e-15,
                "{i}: {} vs {}",
                a.x[i],
                b.x[i]
            );
            assert!(
                (a.v[i] - b.v[i]).norm() < 1e-14,
                "{i}: {} vs {}",
                a.v[i],
                b.v[i]
            );
            assert_eq!(a.omega[i], b.omega[i]);
        }
    }

    #[test]
    fn a_stiff_fast_impact_rebounds_and_a_soft_one_stops_with_a_reason() {
        // 10 um, E = 7e10 Pa, 100 m/s onto the floor: Hertz's overlap 0.4 um, resolved.
        let (d, v) = (10e-6, 100.0);
        let mut scene = over_floor(7e10, d, 0.5 * d + 1e-5, -v);
        let mut out = 0.0;
        for _ in 0..100 {
            scene.advance(1e-7, &DRY).unwrap();
            let p = scene.particles();
            assert!(p.x[0].z > 0.25 * d, "{}", p.x[0].z);
            out = p.v[0].z;
        }
        // e = 0.5 (gravity is nothing here).
        assert!((out / (0.5 * v) - 1.0).abs() < 1e-3, "{out}");
        // 100 um, E = 5e6 Pa at 100 m/s: Hertz would sink it 3 mm into the floor; it
        // stops before the step, naming the particle, the cause and the keyword.
        let mut soft = over_floor(5e6, 100e-6, 50e-6 + 1e-4, -v);
        let error = soft.advance(1e-5, &DRY).unwrap_err();
        assert!(
            error.starts_with("particle 0 ")
                && error.contains("pass through the wall")
                && error.contains("youngsModulus"),
            "{error}"
        );
        assert_eq!(soft.particles().x[0].z, 50e-6 + 1e-4);
    }
}
