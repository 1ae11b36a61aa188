//! The scene and its step pipeline: what happens, in order, in one DEM sub-step.
//!
//! `advance(dt)` splits the fluid step into `n = ceil(dt / h)` sub-steps of velocity Verlet:
//! half kick (contacts, gravity, exact drag relaxation) -> drift -> neighbour update and
//! contact forces -> half kick. The contact-force routine is monomorphised over the scene's
//! laws (with or without cohesion) and picked once, at construction.

use crate::bridge::ffi;
use crate::contact::cohesion::{self, Cohesion, NoCohesion, WithCohesion};
use crate::contact::{self, hertz, Contact, PairLaw};
use crate::coupling::{self, FluidAtParticles};
use crate::integrate::kick;
use crate::neighbours::NeighbourList;
use crate::particles::{flat, retain_flagged, vectors, Particles};
use crate::report::ForceStats;
use crate::settings::{Config, ParticleInit};
use crate::walls::{WallContact, WallMesh};
use crate::Vec3;
use rayon::prelude::*;
use std::f64::consts::PI;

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

type ForceKernel = fn(&mut Scene, f64) -> ForceStats;

pub struct Scene {
    config: Config,
    particles: Particles,
    /// Laws of particle pairs, indexed `material_a * materials + material_b`.
    pair_laws: Vec<PairLaw>,
    /// Laws of particle-wall contacts, indexed by the particle's material.
    wall_laws: Vec<PairLaw>,
    neighbours: NeighbourList,
    walls: Option<WallMesh>,
    wall_springs: Vec<WallSprings>,
    wall_touches: Vec<WallContact>,
    fluid: FluidAtParticles,
    kernel: ForceKernel,
    buffers: Vec<ForceBuffer>,
    forces_current: bool,
    speed_hold: SpeedHold,
    /// Largest diameter ever inserted, m (sets the skin and the wall bins).
    d_max: f64,
    next_id: u64,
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
    /// Builds a scene from the bridge's settings (validated; errors name the keyword).
    pub fn new(
        settings: &ffi::Settings,
        particles: &[ffi::ParticleSettings],
    ) -> Result<Self, String> {
        let config = Config::from_settings(settings)?;
        let initial = config.particles(particles)?;
        Ok(Self::from_config(config, &initial))
    }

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
        let cohesive =
            config.pair.cohesion_energy_density > 0.0 || config.wall.cohesion_energy_density > 0.0;
        let kernel: ForceKernel = if cohesive {
            contact_forces::<WithCohesion>
        } else {
            contact_forces::<NoCohesion>
        };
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
            kernel,
            buffers: Vec::new(),
            forces_current: false,
            speed_hold: SpeedHold::default(),
            d_max: 0.0,
            next_id: 0,
        };
        for p in initial {
            scene.insert(p);
        }
        scene
    }

    /// Adds one particle (between steps), with a new global id.
    pub fn insert(&mut self, p: &ParticleInit) {
        let density = self.config.materials[p.material as usize].density;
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

    /// Sets the wall triangles (flat arrays, as they cross the bridge).
    pub fn set_wall_mesh(&mut self, points: &[f64], triangles: &[u32]) -> Result<(), String> {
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
        self.walls = Some(WallMesh::new(points.to_vec(), triangles, bin)?);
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

    pub fn cohesive(&self) -> bool {
        self.kernel as usize == contact_forces::<WithCohesion> as ForceKernel as usize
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

    pub fn ids(&self) -> &[u64] {
        &self.particles.id
    }

    /// DEM step: the Hertz contact duration of the stiffest contact the scene can have, at
    /// the approach speed, over `collisionResolutionSteps`, s. The approach speed is the
    /// fastest particle's, held for one contact duration: a contact under way keeps the
    /// resolution its impact speed needs while the particle slows down inside it.
    pub fn substep(&self) -> f64 {
        self.substep_at(self.fastest_speed().max(self.speed_hold.speed))
    }

    fn fastest_speed(&self) -> f64 {
        self.particles
            .v
            .iter()
            .map(|v| v.norm_squared())
            .fold(0.0, f64::max)
            .sqrt()
    }

    fn substep_at(&self, v_max: f64) -> f64 {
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
        for i in 0..p.len() {
            let s = &mut smallest[p.material[i] as usize];
            if p.radius[i] < s.0 {
                *s = (p.radius[i], p.mass[i]);
            }
        }
        let mut t = f64::INFINITY;
        for (a, &(ra, ma)) in smallest.iter().enumerate() {
            if ra.is_infinite() {
                continue;
            }
            for (b, &(rb, mb)) in smallest.iter().enumerate() {
                if rb.is_infinite() {
                    continue;
                }
                let law = &self.pair_laws[a * n_materials + b];
                let (r, m) = (ra * rb / (ra + rb), ma * mb / (ma + mb));
                t = t.min(hertz::contact_time(law.e_star, r, m, pair_speed));
            }
            if self.walls.is_some() {
                t = t.min(hertz::contact_time(
                    self.wall_laws[a].e_star,
                    ra,
                    ma,
                    wall_speed,
                ));
            }
        }
        t / self.config.collision_resolution_steps
    }

    /// Updates the held approach speed for a step of `dt` and returns the sub-step.
    fn hold_speed(&mut self, dt: f64) -> f64 {
        let v_now = self.fastest_speed();
        let hold = &mut self.speed_hold;
        if v_now >= hold.speed || hold.time_left <= 0.0 {
            let contact = self.substep_at(v_now) * self.config.collision_resolution_steps;
            self.speed_hold = SpeedHold {
                speed: v_now,
                time_left: dt + contact,
            };
        }
        let h = self.substep_at(self.speed_hold.speed);
        self.speed_hold.time_left -= dt;
        h
    }

    /// Advances the particles by one fluid step `dt`, holding the fluid at its values at the
    /// particles (3 n or n doubles each; empty when the scene is not coupled).
    pub fn advance(
        &mut self,
        dt: f64,
        fluid_velocity: &[f64],
        fluid_half_vorticity: &[f64],
        pressure_gradient: &[f64],
        voidage: &[f64],
    ) -> Result<ffi::StepReport, String> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("evolve: time step {dt} must be positive"));
        }
        let n = self.particles.len();
        if let Some(c) = &self.config.coupling {
            self.fluid.set(
                n,
                c,
                fluid_velocity,
                fluid_half_vorticity,
                pressure_gradient,
                voidage,
            )?;
        }
        if n == 0 {
            return Ok(ffi::StepReport::default());
        }
        let substeps = (dt / self.hold_speed(dt)).ceil().max(1.0);
        if substeps > 1e9 {
            return Err(format!(
                "evolve: {substeps} DEM sub-steps for one fluid step: check youngsModulus"
            ));
        }
        let h = dt / substeps;
        if !self.forces_current {
            (self.kernel)(self, 0.0);
            self.forces_current = true;
        }
        let mut stats = ForceStats::default();
        for _ in 0..substeps as usize {
            self.kick(0.5 * h);
            for (x, v) in self.particles.x.iter_mut().zip(&self.particles.v) {
                *x += v * h;
            }
            stats.merge((self.kernel)(self, h));
            self.kick(0.5 * h);
        }
        self.check_finite()?;
        Ok(stats.report(n, substeps as usize, self.particles.kinetic_energy()))
    }

    /// Half kick: contact forces, gravity, buoyancy and the exact drag and fluid-torque
    /// relaxation (integrate.rs).
    fn kick(&mut self, h: f64) {
        let p = &mut self.particles;
        let g = self.config.gravity;
        match &self.config.coupling {
            None => {
                for i in 0..p.len() {
                    p.v[i] += (p.force[i] / p.mass[i] + g) * h;
                    p.omega[i] += p.torque[i] * (h / p.inertia[i]);
                }
            }
            Some(c) => {
                let f = &self.fluid;
                for i in 0..p.len() {
                    let d = p.diameter[i];
                    let mut a = p.force[i] / p.mass[i] + g;
                    if c.pressure_gradient_force {
                        // -V grad(p_real) with p_real / rho_f = p + g.x (the fluid's p has no gravity).
                        let volume = PI / 6.0 * d * d * d;
                        a -= (f.grad_p[i] + g) * (c.fluid.density * volume / p.mass[i]);
                    }
                    let k = f.coefficient(c, i, d, (f.u[i] - p.v[i]).norm());
                    p.v[i] = kick(p.v[i], a, f.u[i], k / p.mass[i], h);
                    let alpha = p.torque[i] / p.inertia[i];
                    if c.fluid_torque {
                        // Stokes rotational drag pi mu d^3 (curl(u)/2 - omega).
                        let rate = PI * c.fluid.viscosity * d * d * d / p.inertia[i];
                        p.omega[i] = kick(p.omega[i], alpha, f.half_vorticity[i], rate, h);
                    } else {
                        p.omega[i] += alpha * h;
                    }
                }
            }
        }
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

    /// Removes the particles located in no cell (they left the mesh); returns how many.
    pub fn remove_outside(&mut self, cells: &[i32]) -> Result<usize, String> {
        if cells.len() != self.particles.len() {
            return Err(format!(
                "remove_lost: {} cells for {} particles",
                cells.len(),
                self.particles.len()
            ));
        }
        let keep: Vec<bool> = cells.iter().map(|&c| c >= 0).collect();
        let lost = keep.iter().filter(|k| !**k).count();
        if lost > 0 {
            self.particles.retain(&keep);
            retain_flagged(&mut self.wall_springs, &keep);
            self.fluid.retain(&keep);
            self.neighbours.invalidate();
        }
        Ok(lost)
    }

    /// Per-cell voidage, exchange coefficient K / rho_f and K Up / rho_f (coupling.rs).
    pub fn exchange_fields(
        &self,
        cells: &[i32],
        cell_volumes: &[f64],
        voidage: &mut [f64],
        exchange_coefficient: &mut [f64],
        exchange_momentum: &mut [f64],
    ) -> Result<usize, String> {
        coupling::cell_fields(
            &self.particles,
            self.config.coupling.as_ref(),
            &self.fluid,
            cells,
            cell_volumes,
            voidage,
            exchange_coefficient,
            exchange_momentum,
        )
    }
}

/// Force and torque sums of one thread's share of the pairs (no atomics: each thread owns
/// its buffer; the buffers are added up afterwards).
#[derive(Default)]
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

/// Contact forces and torques of every pair and wall contact; the spring histories advance
/// by the step `h` (0 for a first evaluation).
fn contact_forces<C: Cohesion>(scene: &mut Scene, h: f64) -> ForceStats {
    let Scene {
        particles: p,
        neighbours,
        walls,
        wall_springs,
        wall_touches,
        pair_laws,
        wall_laws,
        config,
        buffers,
        ..
    } = scene;
    let n = p.len();
    neighbours.update(&p.x, &p.radius, &p.id);
    let n_materials = config.materials.len();
    let (pairs, history) = neighbours.pairs_and_history_mut();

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
        pair_forces::<C>(
            particles,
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
                pair_forces::<C>(particles, pair_laws, n_materials, pairs, history, buffer, h);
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
    let mut stats = first.stats;

    if let Some(walls) = walls {
        for i in 0..n {
            walls.contacts(p.x[i], p.radius[i], wall_touches);
            let old = wall_springs[i];
            let mut springs = WallSprings::default();
            let law = &wall_laws[p.material[i] as usize];
            for touch in wall_touches.iter() {
                let r = p.radius[i];
                let arm = r - touch.overlap;
                let c = Contact {
                    normal: touch.normal,
                    overlap: touch.overlap,
                    radius: r,
                    mass: p.mass[i],
                    velocity: p.v[i] - (p.omega[i] * arm).cross(&touch.normal),
                    area: if C::ACTIVE {
                        cohesion::sphere_wall_area(r, arm)
                    } else {
                        0.0
                    },
                };
                let mut shear = old.find(touch.feature);
                let (f, tangential) = contact::force::<C>(law, &c, &mut shear, h);
                p.force[i] += f;
                p.torque[i] -= touch.normal.cross(&tangential) * arm;
                springs.push(touch.feature, shear);
                stats.touch_wall(touch.overlap / p.diameter[i]);
            }
            wall_springs[i] = springs;
        }
    }
    stats
}

/// The pair loop over one share of the pairs, summing into `out`.
#[inline(always)]
fn pair_forces<C: Cohesion>(
    p: &Particles,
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
        if dist_sq >= reach * reach {
            *shear = Vec3::zeros();
            continue;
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
            area: if C::ACTIVE {
                cohesion::sphere_sphere_area(ri, rj, dist)
            } else {
                0.0
            },
        };
        let law = &pair_laws[p.material[i] as usize * n_materials + p.material[j] as usize];
        let (f, tangential) = contact::force::<C>(law, &c, shear, h);
        out.force[i] += f;
        out.force[j] -= f;
        let arm = normal.cross(&tangential);
        out.torque[i] -= arm * ai;
        out.torque[j] -= arm * aj;
        out.stats.touch(overlap / (2.0 * ri.min(rj)));
    }
}
