//! Checks of a scene's start, before the first step: particles that overlap each other or
//! a wall beyond a tolerance are refused with their ids, since the first contact force
//! would shoot them apart at many times any speed the case has (a particle 30 um into a
//! wall leaves at 22x its terminal speed; two at one position make the step unstable).

use super::Scene;

/// How many offenders an error lists (it gives the total too).
const LISTED: usize = 8;

impl Scene {
    /// Err naming every particle (by global id, the index in demProperties' `particles`)
    /// that overlaps another or a wall by more than `tolerance` times the smaller diameter
    /// (the particle's own at a wall), with the overlap and the keyword to change.
    pub fn check_start_overlaps(&self, tolerance: f64) -> Result<(), String> {
        let p = &self.particles;
        let mut found = Vec::new();
        let mut worst = 0.0f64;
        for (i, j) in self.touching_pairs() {
            let (i, j) = (i as usize, j as usize);
            let overlap = p.radius[i] + p.radius[j] - (p.x[i] - p.x[j]).norm();
            let by = overlap / p.diameter[i].min(p.diameter[j]);
            if by > tolerance {
                worst = worst.max(by);
                found.push(format!(
                    "particles[{}] and particles[{}] overlap by {overlap:.3e} m ({:.3} % of the smaller diameter)",
                    p.id[i],
                    p.id[j],
                    100.0 * by
                ));
            }
        }
        if let Some(walls) = &self.walls {
            let mut touches = Vec::new();
            for i in 0..p.len() {
                walls.contacts(p.x[i], p.radius[i], &mut touches);
                if let Some(overlap) = touches.iter().map(|t| t.overlap).reduce(f64::max) {
                    let by = overlap / p.diameter[i];
                    if by > tolerance {
                        worst = worst.max(by);
                        found.push(format!(
                            "particles[{}] overlaps a wall by {overlap:.3e} m ({:.3} % of its diameter)",
                            p.id[i],
                            100.0 * by
                        ));
                    }
                }
            }
        }
        if found.is_empty() {
            return Ok(());
        }
        let n = found.len();
        found.truncate(LISTED);
        Err(format!(
            "{n} overlap(s) at the start beyond startOverlapTolerance {tolerance} (of the smaller diameter; the largest is {worst:.3}): {}{}; move the particles apart in particles[i]/position (or give a smaller particles[i]/diameter), or raise startOverlapTolerance to accept them",
            found.join("; "),
            if n > LISTED { "; ..." } else { "" }
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Interaction, Material};
    use crate::settings::{Config, ParticleInit};
    use crate::Vec3;

    fn scene(positions: &[Vec3]) -> Scene {
        let glass = Material {
            density: 2500.0,
            youngs_modulus: 5e6,
            poisson_ratio: 0.45,
        };
        let i = Interaction {
            restitution: 0.5,
            friction: 0.4,
            cohesion_energy_density: 0.0,
            rolling_friction: 0.0,
        };
        let config = Config {
            material_names: vec!["glass".into()],
            materials: vec![glass],
            wall_material: glass,
            pair: i,
            wall: i,
            gravity: Vec3::zeros(),
            coupling: None,
            collision_resolution_steps: 30.0,
            min_impact_velocity: 0.1,
            neighbour_skin: 0.5,
            stepping: Default::default(),
            plane: None,
        };
        let initial: Vec<ParticleInit> = positions
            .iter()
            .map(|&x| ParticleInit {
                position: x,
                velocity: Vec3::zeros(),
                angular_velocity: Vec3::zeros(),
                diameter: 1e-3,
                material: 0,
            })
            .collect();
        let mut s = Scene::from_config(config, &initial);
        let l = 0.01;
        let points = [-l, -l, 0.0, l, -l, 0.0, l, l, 0.0, -l, l, 0.0];
        s.set_walls(&points, &[0, 1, 2, 0, 2, 3]).unwrap();
        s
    }

    #[test]
    fn overlaps_beyond_the_tolerance_are_refused_by_id() {
        // 0 and 1 at one position; 2 30 um into the floor; 3 resting (0.5 um) within 1 %.
        let s = scene(&[
            Vec3::new(0.0, 0.0, 2e-3),
            Vec3::new(0.0, 0.0, 2e-3),
            Vec3::new(4e-3, 0.0, 0.5e-3 - 30e-6),
            Vec3::new(-4e-3, 0.0, 0.5e-3 - 0.5e-6),
        ]);
        let err = s.check_start_overlaps(0.01).unwrap_err();
        assert!(err.starts_with("2 overlap(s)"), "{err}");
        assert!(err.contains("particles[0] and particles[1] overlap by 1.000e-3 m (100.000 %"));
        assert!(err.contains("particles[2] overlaps a wall by 3.000e-5 m (3.000 %"));
        assert!(!err.contains("particles[3]"), "{err}");
        assert!(err.contains("startOverlapTolerance"));
        // Accepted when asked for
        assert!(s.check_start_overlaps(1.5).is_ok());
    }

    #[test]
    fn a_start_without_overlaps_passes() {
        let s = scene(&[Vec3::new(0.0, 0.0, 1e-3), Vec3::new(1.01e-3, 0.0, 1e-3)]);
        assert!(s.check_start_overlaps(0.0).is_ok());
    }
}
