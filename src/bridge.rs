//! The only door between OpenFOAM (C++) and the DEM (Rust).
//!
//! Settings cross once as shared structs; arrays cross as slices over OpenFOAM's own field
//! storage (a `vectorField` is `3 n` contiguous doubles); the scene stays an opaque `Box`.
//! Every call that can fail returns `Result`, and every body runs inside `catch_unwind`, so
//! neither a bad input nor a bug takes the solver down without a message.

use crate::scene::Scene;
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
        /// Normal coefficient of restitution, in (0, 1].
        pub restitution: f64,
        /// Coulomb friction coefficient, >= 0.
        pub friction: f64,
        /// Cohesion energy density chi (seed eq. 6), J/m^3, >= 0; 0 switches cohesion off.
        pub cohesion_energy_density: f64,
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
        /// Verlet skin as a fraction of the largest diameter.
        pub neighbour_skin: f64,
        /// Bounding box of the mesh, m.
        pub bounds_min: [f64; 3],
        pub bounds_max: [f64; 3],
    }

    /// What one `evolve` did, for the log and postProcessing/dem/<t>/dem.dat.
    #[derive(Clone, Copy, Debug, Default)]
    pub struct StepReport {
        pub particles: usize,
        pub substeps: usize,
        /// Translational + rotational, J.
        pub kinetic_energy: f64,
        /// Largest overlap over its pair's smaller diameter, during the step.
        pub max_overlap_by_diameter: f64,
        pub contacts: usize,
        pub wall_contacts: usize,
    }

    extern "Rust" {
        type Scene;

        /// Validates the settings (an error names the demProperties keyword) and builds the scene.
        fn new_scene(settings: &Settings, particles: &Vec<ParticleSettings>) -> Result<Box<Scene>>;
        /// Wall triangles: `points` 3 doubles a point, `triangles` 3 point indices a triangle.
        fn set_walls(self: &mut Scene, points: &[f64], triangles: &[u32]) -> Result<()>;
        /// The active models, one line each, for the solver log.
        fn describe(self: &Scene) -> String;
        fn size(self: &Scene) -> usize;
        /// 3 n doubles each; valid until the next mutating call.
        fn positions(self: &Scene) -> &[f64];
        fn velocities(self: &Scene) -> &[f64];
        fn angular_velocities(self: &Scene) -> &[f64];
        fn diameters(self: &Scene) -> &[f64];
        fn ids(self: &Scene) -> &[u64];
        /// The DEM step length the next evolve would use, s.
        fn substep(self: &Scene) -> f64;
        /// Advances by `dt`. Per particle (3 n doubles or n doubles): fluid velocity, half the
        /// fluid vorticity, kinematic pressure gradient, voidage. Empty slices when uncoupled.
        fn evolve(
            self: &mut Scene,
            dt: f64,
            fluid_velocity: &[f64],
            fluid_half_vorticity: &[f64],
            pressure_gradient: &[f64],
            voidage: &[f64],
        ) -> Result<StepReport>;
        /// Removes the particles whose cell is negative (left the mesh); returns how many.
        fn remove_lost(self: &mut Scene, cells: &[i32]) -> Result<usize>;
        /// Per cell: voidage (clipped at min_voidage), exchange coefficient K / rho_f (1/s) and
        /// K Up / rho_f (m/s^2, 3 per cell). Returns the number of clipped cells.
        fn exchange(
            self: &Scene,
            cells: &[i32],
            cell_volumes: &[f64],
            voidage: &mut [f64],
            exchange_coefficient: &mut [f64],
            exchange_momentum: &mut [f64],
        ) -> Result<usize>;
    }
}

use ffi::{ParticleSettings, Settings, StepReport};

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

// cxx hands a Rust Vec over as &Vec.
#[allow(clippy::ptr_arg)]
fn new_scene(settings: &Settings, particles: &Vec<ParticleSettings>) -> Result<Box<Scene>, String> {
    guarded("new_scene", || {
        Scene::new(settings, particles).map(Box::new)
    })
}

impl Scene {
    fn set_walls(&mut self, points: &[f64], triangles: &[u32]) -> Result<(), String> {
        guarded("set_walls", || self.set_wall_mesh(points, triangles))
    }

    #[allow(clippy::too_many_arguments)]
    fn evolve(
        &mut self,
        dt: f64,
        fluid_velocity: &[f64],
        fluid_half_vorticity: &[f64],
        pressure_gradient: &[f64],
        voidage: &[f64],
    ) -> Result<StepReport, String> {
        guarded("evolve", || {
            self.advance(
                dt,
                fluid_velocity,
                fluid_half_vorticity,
                pressure_gradient,
                voidage,
            )
        })
    }

    fn remove_lost(&mut self, cells: &[i32]) -> Result<usize, String> {
        guarded("remove_lost", || self.remove_outside(cells))
    }

    fn exchange(
        &self,
        cells: &[i32],
        cell_volumes: &[f64],
        voidage: &mut [f64],
        exchange_coefficient: &mut [f64],
        exchange_momentum: &mut [f64],
    ) -> Result<usize, String> {
        guarded("exchange", || {
            self.exchange_fields(
                cells,
                cell_volumes,
                voidage,
                exchange_coefficient,
                exchange_momentum,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_that_names_it() {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let result: Result<(), String> = guarded("evolve", || panic!("index out of bounds"));
        std::panic::set_hook(previous);
        assert_eq!(
            result.unwrap_err(),
            "internal error in dem::evolve: index out of bounds"
        );
    }

    #[test]
    fn an_error_passes_through() {
        let result: Result<(), String> =
            guarded("evolve", || Err("pairInteraction/restitution".into()));
        assert_eq!(result.unwrap_err(), "pairInteraction/restitution");
    }
}
