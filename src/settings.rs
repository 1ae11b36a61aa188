//! Typed settings, validated once. Every error names the constant/demProperties keyword at
//! fault, so the OpenFOAM side can report it as a FatalIOError on that file.

use crate::bridge::ffi;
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
    pub bounds: (Vec3, Vec3),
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

type Checked<T> = Result<T, String>;

fn positive(keyword: &str, value: f64) -> Checked<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{keyword} = {value}: must be a positive number"))
    }
}

fn non_negative(keyword: &str, value: f64) -> Checked<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!("{keyword} = {value}: must be zero or positive"))
    }
}

fn finite_vector(keyword: &str, v: [f64; 3]) -> Checked<Vec3> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(Vec3::from(v))
    } else {
        Err(format!(
            "{keyword} = ({} {} {}): must be finite",
            v[0], v[1], v[2]
        ))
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
    if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(format!("{dict}/restitution = {e}: must lie in (0, 1]"));
    }
    Ok(Interaction {
        restitution: e,
        friction: non_negative(&format!("{dict}/friction"), i.friction)?,
        cohesion_energy_density: non_negative(
            &format!("{dict}/cohesionEnergyDensity"),
            i.cohesion_energy_density,
        )?,
    })
}

impl Config {
    pub fn from_settings(s: &ffi::Settings) -> Checked<Self> {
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

        let coupling = if s.fluid_coupling {
            let drag = match s.drag_model.as_str() {
                "SchillerNaumann" => DragModel::SchillerNaumann,
                "ErgunWenYu" => DragModel::ErgunWenYu,
                other => {
                    return Err(format!(
                        "coupling/dragModel = {other}: unknown model; valid models: (none SchillerNaumann ErgunWenYu)"
                    ))
                }
            };
            let formulation = match s.formulation.as_str() {
                "A" => Formulation::A,
                "B" => Formulation::B,
                other => return Err(format!("coupling/formulation = {other}: must be A or B")),
            };
            let min_voidage = s.min_voidage;
            if !(min_voidage.is_finite() && min_voidage > 0.0 && min_voidage < 1.0) {
                return Err(format!(
                    "coupling/minVoidage = {min_voidage}: must lie in (0, 1)"
                ));
            }
            Some(Coupling {
                drag,
                formulation,
                fluid: Fluid {
                    density: positive("transportProperties/rho", s.fluid_density)?,
                    viscosity: positive("transportProperties/nu", s.fluid_viscosity)?,
                },
                pressure_gradient_force: s.pressure_gradient_force,
                fluid_torque: s.fluid_torque,
                min_voidage,
            })
        } else if s.drag_model != "none" && !s.drag_model.is_empty() {
            return Err(format!(
                "coupling/dragModel = {}: unknown model; valid models: (none SchillerNaumann ErgunWenYu)",
                s.drag_model
            ));
        } else {
            None
        };

        let lower = finite_vector("bounds", s.bounds_min)?;
        let upper = finite_vector("bounds", s.bounds_max)?;
        Ok(Config {
            material_names: names.clone(),
            materials,
            wall_material,
            pair: interaction("pairInteraction", &s.pair_interaction)?,
            wall: interaction("wallInteraction", &s.wall_interaction)?,
            gravity: finite_vector("g", s.gravity)?,
            coupling,
            collision_resolution_steps: positive(
                "collisionResolutionSteps",
                s.collision_resolution_steps,
            )?,
            min_impact_velocity: positive("minImpactVelocity", s.min_impact_velocity)?,
            neighbour_skin: positive("neighbourSkin", s.neighbour_skin)?,
            bounds: (lower, upper),
        })
    }

    /// Resolves and checks the particle list against this configuration.
    pub fn particles(&self, given: &[ffi::ParticleSettings]) -> Checked<Vec<ParticleInit>> {
        given
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let key = |k: &str| format!("particles[{i}]/{k}");
                let material = self
                    .material_names
                    .iter()
                    .position(|n| *n == p.material)
                    .ok_or_else(|| {
                        format!(
                            "{} = {}: unknown material; valid names: ({})",
                            key("material"),
                            p.material,
                            self.material_names.join(" ")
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
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A valid coupled configuration: glass spheres in air.
    pub fn example() -> ffi::Settings {
        ffi::Settings {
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
            },
            wall_interaction: ffi::InteractionSettings {
                restitution: 0.5,
                friction: 0.3,
                cohesion_energy_density: 0.0,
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
            neighbour_skin: 0.5,
            bounds_min: [0.0; 3],
            bounds_max: [1.0; 3],
        }
    }

    fn error_of(change: impl FnOnce(&mut ffi::Settings)) -> String {
        let mut s = example();
        change(&mut s);
        Config::from_settings(&s).unwrap_err()
    }

    #[test]
    fn example_is_valid() {
        let c = Config::from_settings(&example()).unwrap();
        assert_eq!(c.coupling.unwrap().drag, DragModel::ErgunWenYu);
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
        assert!(error_of(|s| s.wall_interaction.restitution = 0.0)
            .starts_with("wallInteraction/restitution"));
        assert!(error_of(|s| s.wall_interaction.friction = -0.1)
            .starts_with("wallInteraction/friction"));
        assert!(error_of(|s| s.drag_model = "foo".into())
            .starts_with("coupling/dragModel = foo: unknown model"));
        assert!(error_of(|s| s.formulation = "C".into()).starts_with("coupling/formulation"));
        assert!(error_of(|s| s.wall_material = "steel".into()).contains("valid names: (glass)"));
        assert!(error_of(|s| s.collision_resolution_steps = 0.0)
            .starts_with("collisionResolutionSteps"));
        assert!(error_of(|s| s.min_voidage = 1.0).starts_with("coupling/minVoidage"));
    }

    #[test]
    fn bad_particles_name_their_index_and_keyword() {
        let c = Config::from_settings(&example()).unwrap();
        let p = |d: f64, m: &str| ffi::ParticleSettings {
            position: [0.5; 3],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            diameter: d,
            material: m.into(),
        };
        assert!(c.particles(&[p(1e-3, "glass")]).is_ok());
        assert!(c
            .particles(&[p(1e-3, "glass"), p(-1.0, "glass")])
            .unwrap_err()
            .starts_with("particles[1]/diameter"));
        assert!(c
            .particles(&[p(0.0, "glass")])
            .unwrap_err()
            .starts_with("particles[0]/diameter"));
        assert!(c
            .particles(&[p(1e-3, "sand")])
            .unwrap_err()
            .starts_with("particles[0]/material"));
    }
}
