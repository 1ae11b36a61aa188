//! `dem`: a discrete-element library for particle-laden flow, coupled to OpenFOAM's
//! `demPimpleFoam` through a thin `cxx` bridge.
//!
//! Module map (one concern each; `scene` is the step pipeline that calls them in order,
//! [`Scene::advance`]):
//! - [`settings`]: typed, validated settings; errors name the demProperties keyword;
//! - [`particles`]: structure-of-arrays store;
//! - [`contact`]: the contact laws, one a file: Hertz + Tsuji damping, tangential history +
//!   Coulomb, cohesion, rolling resistance;
//! - [`neighbours`]: linked cells + Verlet list with a skin;
//! - [`walls`]: triangle walls from the mesh, one contact per touch;
//! - [`drag`]: Schiller-Naumann, Ergun / Wen & Yu (Gidaspow);
//! - [`integrate`]: velocity Verlet with exact drag relaxation;
//! - [`coupling`]: the fluid at the particles (drag formulation, pressure-gradient force,
//!   fluid torque) and the voidage and momentum exchange per cell;
//! - [`report`]: the per-step summary and the model list;
//! - [`bridge`]: the only FFI surface: converts the solver's settings and arrays into these
//!   types.
//!
//! ```
//! use dem::{FluidSample, Scene, Vec3};
//! use dem::settings::{Config, ParticleInit};
//! use dem::contact::{Interaction, Material};
//!
//! let glass = Material { density: 2500.0, youngs_modulus: 5e6, poisson_ratio: 0.45 };
//! let dry = Interaction {
//!     restitution: 0.5,
//!     friction: 0.5,
//!     cohesion_energy_density: 0.0,
//!     rolling_friction: 0.0,
//! };
//! let config = Config {
//!     material_names: vec!["glass".into()],
//!     materials: vec![glass],
//!     wall_material: glass,
//!     pair: dry,
//!     wall: dry,
//!     gravity: Vec3::new(0.0, 0.0, -9.81),
//!     coupling: None,
//!     collision_resolution_steps: 30.0,
//!     min_impact_velocity: 0.1,
//!     neighbour_skin: 0.5,
//!     stepping: Default::default(),
//!     plane: None,
//! };
//! let ball = ParticleInit {
//!     position: Vec3::new(0.0, 0.0, 1.0),
//!     velocity: Vec3::zeros(),
//!     angular_velocity: Vec3::zeros(),
//!     diameter: 1e-3,
//!     material: 0,
//! };
//! let mut scene = Scene::from_config(config, &[ball]);
//! scene.advance(0.1, &FluidSample::default()).unwrap();
//! // Free fall: z = 1 - g t^2 / 2.
//! assert!((scene.positions()[2] - (1.0 - 0.5 * 9.81 * 0.01)).abs() < 1e-9);
//! ```

pub mod aggregates;
pub mod bridge;
pub mod contact;
pub mod coupling;
pub mod drag;
pub mod injection;
pub mod integrate;
pub mod neighbours;
pub mod particles;
pub mod report;
pub mod scene;
pub mod settings;
pub mod walls;

pub use coupling::FluidSample;
pub use scene::Scene;

/// Vectors are nalgebra's, in SI units.
pub type Vec3 = nalgebra::Vector3<f64>;
