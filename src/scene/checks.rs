//! Checks of a scene's start, before the first step: particles that overlap each other or
//! a wall beyond a tolerance are refused with their ids, since the first contact force
//! would shoot them apart at many times any speed the case has (a particle 30 um into a
//! wall leaves at 22x its terminal speed; two at one position make the step unstable).

use super::Scene;
use crate::integrate::{Motion, Planar};
use crate::Vec3;

/// How many offenders an error lists (it gives the total too).
const LISTED: usize = 8;

/// Passes of the relaxation before it gives up.
const RELAX_PASSES: usize = 2000;

impl Scene {
    /// Moves overlapping particles apart (`relaxStartOverlaps`) until no overlap exceeds
    /// half of `tolerance` times the smaller diameter (the particle's own at a wall): each
    /// pass pushes every overlapping pair apart along its normal, each by its partner's share
    /// of the mass, and every particle out of the walls it overlaps along their normals, in a
    /// 2D scene within its plane. Velocities and spins are kept. Returns how many particles
    /// moved and the largest distance one moved, m; Err naming the keyword when the
    /// particles cannot be fitted (too many for the room).
    pub fn relax_start_overlaps(&mut self, tolerance: f64) -> Result<(usize, f64), String> {
        let start = self.particles.x.clone();
        let normal = self.config.plane.map(|plane| plane.normal);
        let in_plane = |v: Vec3| normal.map_or(v, |n| Planar::linear(v, &n));
        // Two centres at one point: apart along a fixed direction (in the plane).
        let apart = normal.map_or(Vec3::x(), |n| {
            let t = n.cross(&Vec3::x());
            if t.norm() > 0.5 {
                t.normalize()
            } else {
                n.cross(&Vec3::y()).normalize()
            }
        });
        let target = 0.5 * tolerance;
        let mut touches = Vec::new();
        let mut settled = false;
        for _ in 0..RELAX_PASSES {
            let mut worst: f64 = 0.0;
            for (i, j) in self.touching_pairs() {
                let (i, j) = (i as usize, j as usize);
                let p = &mut self.particles;
                let offset = p.x[i] - p.x[j];
                let dist = offset.norm();
                let overlap = p.radius[i] + p.radius[j] - dist;
                let d_min = p.diameter[i].min(p.diameter[j]);
                worst = worst.max(overlap / d_min);
                let push = overlap - target * d_min;
                if push <= 0.0 {
                    continue;
                }
                let n = if dist > 1e-12 * d_min {
                    offset / dist
                } else {
                    apart
                };
                let share = p.mass[j] / (p.mass[i] + p.mass[j]);
                p.x[i] += in_plane(n * (push * share));
                p.x[j] -= in_plane(n * (push * (1.0 - share)));
            }
            if let Some(walls) = &self.walls {
                let p = &mut self.particles;
                for i in 0..p.len() {
                    walls.contacts(p.x[i], p.radius[i], &mut touches);
                    for t in &touches {
                        worst = worst.max(t.overlap / p.diameter[i]);
                        let push = t.overlap - target * p.diameter[i];
                        if push > 0.0 {
                            p.x[i] += in_plane(t.normal * push);
                        }
                    }
                }
            }
            if worst <= tolerance {
                settled = true;
                break;
            }
        }
        self.neighbours.invalidate();
        self.forces_current = false;
        let moved: Vec<f64> = start
            .iter()
            .zip(&self.particles.x)
            .map(|(a, b)| (a - b).norm())
            .collect();
        let count = moved.iter().filter(|&&m| m > 0.0).count();
        let furthest = moved.iter().copied().fold(0.0, f64::max);
        if !settled {
            return Err(format!(
                "relaxStartOverlaps: {RELAX_PASSES} passes left overlaps beyond startOverlapTolerance {tolerance} ({count} particles moved, up to {furthest:.3e} m): too many particles for the room; give fewer or smaller particles (particles), or raise startOverlapTolerance"
            ));
        }
        Ok((count, furthest))
    }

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
    fn relaxed_overlaps_pass_the_check_and_keep_the_velocities() {
        // The same start as above, relaxed: apart, out of the floor, the resting one
        // untouched, within the tolerance afterwards.
        let mut s = scene(&[
            Vec3::new(0.0, 0.0, 2e-3),
            Vec3::new(0.0, 0.0, 2e-3),
            Vec3::new(4e-3, 0.0, 0.5e-3 - 30e-6),
            Vec3::new(-4e-3, 0.0, 0.5e-3 - 0.5e-6),
        ]);
        let (moved, furthest) = s.relax_start_overlaps(0.01).unwrap();
        assert_eq!(moved, 3);
        // Each of the pair half a diameter less half the tolerance's overlap.
        assert!(
            (furthest - 0.5 * (1e-3 - 0.005e-3)).abs() < 1e-12,
            "{furthest}"
        );
        assert!(s.check_start_overlaps(0.01).is_ok());
        let p = s.particles();
        assert!(
            (p.x[2].z - (0.5e-3 - 0.005e-3)).abs() < 1e-12,
            "{}",
            p.x[2].z
        );
        assert_eq!(p.x[3], Vec3::new(-4e-3, 0.0, 0.5e-3 - 0.5e-6));
        assert!(p.v.iter().all(|v| *v == Vec3::zeros()));
        // A heap in one spot: relaxed too, overlaps checked.
        let heap: Vec<Vec3> = (0..20)
            .map(|k| Vec3::new(1e-5 * k as f64, 2e-5 * (k % 3) as f64, 3e-3))
            .collect();
        let mut s = scene(&heap);
        assert!(s.check_start_overlaps(0.01).is_err());
        s.relax_start_overlaps(0.01).unwrap();
        assert!(s.check_start_overlaps(0.01).is_ok());
    }

    #[test]
    fn a_start_without_overlaps_passes() {
        let s = scene(&[Vec3::new(0.0, 0.0, 1e-3), Vec3::new(1.01e-3, 0.0, 1e-3)]);
        assert!(s.check_start_overlaps(0.0).is_ok());
    }
}
