//! What a step did (for the log and dem.dat) and which models a scene runs (for the log).

use crate::scene::Scene;
use crate::settings::Formulation;

/// What one `advance` did, for the log and `postProcessing/dem/<t>/dem.dat`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    pub particles: usize,
    pub substeps: usize,
    /// Particles that took the `substeps` (multi-rate: the others took one step).
    pub fine_particles: usize,
    /// Translational + rotational, J.
    pub kinetic_energy: f64,
    /// Largest overlap over its pair's smaller diameter, during the step.
    pub max_overlap_by_diameter: f64,
    /// Pair contacts at the step's last force evaluation.
    pub contacts: usize,
    /// Wall contacts at the step's last force evaluation.
    pub wall_contacts: usize,
}

/// Contact statistics of one force evaluation, merged over a fluid step.
#[derive(Clone, Copy, Debug, Default)]
pub struct ForceStats {
    pub max_overlap_by_diameter: f64,
    pub contacts: usize,
    pub wall_contacts: usize,
}

impl ForceStats {
    #[inline(always)]
    pub fn touch(&mut self, overlap_by_diameter: f64) {
        self.contacts += 1;
        self.max_overlap_by_diameter = self.max_overlap_by_diameter.max(overlap_by_diameter);
    }

    #[inline(always)]
    pub fn touch_wall(&mut self, overlap_by_diameter: f64) {
        self.wall_contacts += 1;
        self.max_overlap_by_diameter = self.max_overlap_by_diameter.max(overlap_by_diameter);
    }

    /// Adds another share of the same evaluation.
    pub fn add(&mut self, other: &ForceStats) {
        self.max_overlap_by_diameter = self
            .max_overlap_by_diameter
            .max(other.max_overlap_by_diameter);
        self.contacts += other.contacts;
        self.wall_contacts += other.wall_contacts;
    }

    /// Keeps the largest overlap and the latest contact counts.
    pub fn merge(&mut self, later: ForceStats) {
        self.max_overlap_by_diameter = self
            .max_overlap_by_diameter
            .max(later.max_overlap_by_diameter);
        self.contacts = later.contacts;
        self.wall_contacts = later.wall_contacts;
    }

    pub fn report(&self, particles: usize, substeps: usize, kinetic_energy: f64) -> StepReport {
        StepReport {
            particles,
            substeps,
            fine_particles: particles,
            kinetic_energy,
            max_overlap_by_diameter: self.max_overlap_by_diameter,
            contacts: self.contacts,
            wall_contacts: self.wall_contacts,
        }
    }
}

/// One line per active model.
pub fn describe(scene: &Scene) -> String {
    let c = scene.config();
    let mut lines = vec![
        format!("particles: {} ({} materials)", scene.size(), c.materials.len()),
        format!(
            "contact: Hertz + Tsuji damping (pair e = {}, wall e = {}), tangential history + Coulomb (pair mu = {}, wall mu = {})",
            c.pair.restitution, c.wall.restitution, c.pair.friction, c.wall.friction
        ),
        if scene.laws().adhesive_wall {
            "wall law: adhesive (e = 0: over-damped Hertz, the particle stays unless pushed or knocked off)".into()
        } else {
            "wall law: Hertz + Tsuji damping".into()
        },
        if scene.laws().cohesion {
            format!(
                "cohesion: chi * overlap area (pair chi = {} J/m^3, wall chi = {} J/m^3)",
                c.pair.cohesion_energy_density, c.wall.cohesion_energy_density
            )
        } else {
            "cohesion: none".into()
        },
        if scene.laws().rolling {
            format!(
                "rolling resistance: constant torque mu_r |F_n| R* (pair mu_r = {}, wall mu_r = {})",
                c.pair.rolling_friction, c.wall.rolling_friction
            )
        } else {
            "rolling resistance: none".into()
        },
        format!("walls: {} triangles", scene.wall_triangles()),
        match c.plane {
            Some(plane) => format!(
                "motion: 2D, in the plane n.x = {} m with n = ({} {} {}) (the mesh's empty direction)",
                plane.offset, plane.normal.x, plane.normal.y, plane.normal.z
            ),
            None => "motion: 3D".into(),
        },
        format!(
            "sub-steps: Hertz contact time / {}{} (approach speed >= {} m/s); {}",
            c.collision_resolution_steps,
            match c.stepping.restitution_tolerance {
                Some(t) => format!(" (the fewest for restitution within {t:e} at any entry phase)"),
                None => String::new(),
            },
            c.min_impact_velocity,
            if c.stepping.multi_rate {
                "multi-rate: particles out of every contact's reach take one step"
            } else {
                "every particle takes them"
            }
        ),
    ];
    match &c.coupling {
        None => lines.push("fluid coupling: none (DEM only)".into()),
        Some(k) => {
            lines.push(format!(
                "fluid coupling: drag {}, formulation {}, rho_f = {} kg/m^3, mu = {} Pa s",
                k.drag.name(),
                if k.formulation == Formulation::A {
                    "A (eps grad p)"
                } else {
                    "B (grad p)"
                },
                k.fluid.density,
                k.fluid.viscosity
            ));
            lines.push(format!(
                "fluid forces: pressure gradient + buoyancy {}, fluid torque {}, voidage clipped at {}",
                if k.pressure_gradient_force { "on" } else { "off" },
                if k.fluid_torque { "on" } else { "off" },
                k.min_voidage
            ));
        }
    }
    lines.join("\n")
}
