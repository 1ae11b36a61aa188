//! Typed settings, validated once (bridge.rs converts the solver's settings into these).
//! Every error names the constant/demProperties keyword at fault, so the OpenFOAM side can
//! report it as a FatalIOError on that file.

use crate::contact::{Interaction, Material};
use crate::drag::{DragModel, Fluid};
use crate::Vec3;

/// How the momentum equations carry the pressure (design.md 4.1, 4.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// The fluid carries `eps grad p`; `K_i = V_i beta / (1 - eps)` (the seed).
    A,
    /// The fluid carries `grad p`; `K_i = V_i beta / (eps (1 - eps))` (DPMFoam).
    B,
}

/// The fluid coupling, when there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coupling {
    pub drag: DragModel,
    pub formulation: Formulation,
    pub fluid: Fluid,
    pub pressure_gradient_force: bool,
    pub fluid_torque: bool,
    pub min_voidage: f64,
    /// Esmaily & Horwitz's undisturbed fluid velocity (issue 13 item 2): the drag sees the
    /// slip to the fluid without the particle's own disturbance (coupling.rs
    /// `self_induced_fraction`).
    pub undisturbed_velocity: bool,
    /// A 2D mesh's depth, m (0: 3D): the fluid there sees a particle's force as a line force
    /// of F / depth.
    pub depth: f64,
}

/// How the DEM step is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stepping {
    /// Only the particles in reach of a contact take the fine sub-steps; the others one step
    /// of the whole fluid step (`multiRate`, default on).
    pub multi_rate: bool,
    /// The target the steps a contact were picked from (`restitutionTolerance`: the
    /// largest relative restitution error at any entry phase, contact/impact.rs), if any.
    pub restitution_tolerance: Option<f64>,
}

impl Default for Stepping {
    fn default() -> Self {
        Self {
            multi_rate: true,
            restitution_tolerance: None,
        }
    }
}

/// The plane of a 2D scene (a mesh with `empty` patches): the particles live on it and move
/// in it, `normal . x = offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal, the mesh's empty direction.
    pub normal: Vec3,
    /// m
    pub offset: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub material_names: Vec<String>,
    pub materials: Vec<Material>,
    pub wall_material: Material,
    pub pair: Interaction,
    pub wall: Interaction,
    pub gravity: Vec3,
    pub coupling: Option<Coupling>,
    pub collision_resolution_steps: f64,
    pub min_impact_velocity: f64,
    /// Fraction of the largest diameter.
    pub neighbour_skin: f64,
    /// How the DEM step is chosen (multi-rate, error target).
    pub stepping: Stepping,
    /// `Some` for a 2D scene.
    pub plane: Option<Plane>,
}

/// One particle as given, with its material resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleInit {
    pub position: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    pub diameter: f64,
    pub material: u16,
}

pub type Checked<T> = Result<T, String>;

pub fn positive(keyword: &str, value: f64) -> Checked<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{keyword} = {value}: must be a positive number"))
    }
}

pub fn non_negative(keyword: &str, value: f64) -> Checked<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!("{keyword} = {value}: must be zero or positive"))
    }
}

pub fn finite_vector(keyword: &str, v: [f64; 3]) -> Checked<Vec3> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(Vec3::from(v))
    } else {
        Err(format!(
            "{keyword} = ({} {} {}): must be finite",
            v[0], v[1], v[2]
        ))
    }
}
