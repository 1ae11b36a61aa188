//! What the fouling-cell tests share: case 3A's foulant, its interactions and the 2D cell
//! (cases/foamFouling: 0.5 mm square, depth 0.05 mm, mid-plane z = depth / 2), dry.

use dem::contact::{Interaction, Material};
use dem::settings::{Config, Plane};
use dem::Vec3;

pub const MM: f64 = 1e-3;
/// The cell's depth, m.
pub const DEPTH: f64 = 0.05 * MM;

/// Friction 0.3, restitution `e`, cohesion `chi` (J/m^3), no rolling resistance.
pub fn interaction(e: f64, chi: f64) -> Interaction {
    Interaction {
        restitution: e,
        friction: 0.3,
        cohesion_energy_density: chi,
        rolling_friction: 0.0,
    }
}

/// Case 3A's foulant (1250 kg/m^3, E 5e6 Pa), restitution 0.5 between particles and the
/// adhesive wall (restitution 0), cohesion 5e4 J/m^3 at both, gravity -y, no air (the
/// wiring is under test, not the drag), particles on the mid-plane z = DEPTH / 2.
pub fn foulant_2d() -> Config {
    let foulant = Material {
        density: 1250.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };
    Config {
        material_names: vec!["foulant".into()],
        materials: vec![foulant],
        wall_material: foulant,
        pair: interaction(0.5, 5e4),
        wall: interaction(0.0, 5e4),
        gravity: Vec3::new(0.0, -9.81, 0.0),
        coupling: None,
        collision_resolution_steps: 30.0,
        min_impact_velocity: 0.1,
        neighbour_skin: 0.5,
        stepping: Default::default(),
        plane: Some(Plane {
            normal: Vec3::z(),
            offset: 0.5 * DEPTH,
        }),
    }
}
