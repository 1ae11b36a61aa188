//! The DEM's energy check (issue 14 item 5): a fluid step whose kinetic energy grows past
//! what gravity, the fluid and the contacts' stored energy can give stops the run, naming the
//! fastest particle, while the growth is still finite (an unresolved contact gains orders of
//! magnitude a step before it reaches a NaN).

use super::Scene;
use crate::Vec3;
use std::f64::consts::PI;

/// How many times the energy its sources can give a step may be exceeded: the bounds are
/// loose (every particle brought to its fluid's velocity, every contact's cohesion worked
/// over its whole overlap), so a sound step stays below 1 (a resolved elastic impact errs by
/// 1e-4); a pair stepped at a whole contact time a step leaves with 7.6 times its energy.
const GROWTH: f64 = 2.0;

/// The start of a fluid step, as the check needs it.
pub(super) struct EnergyStart {
    x: Vec<Vec3>,
    kinetic: f64,
}

impl Scene {
    pub(super) fn energy_start(&self) -> EnergyStart {
        EnergyStart {
            x: self.particles.x.clone(),
            kinetic: self.particles.kinetic_energy(),
        }
    }

    /// Err when the kinetic energy after a step of `dt` exceeds GROWTH times the start's
    /// kinetic energy plus what the step's sources can give. The contacts' stored energy
    /// (Hertz's `8/15 E* sqrt(R*) delta^5/2` and, as a bound on cohesion's work,
    /// `chi 2 pi R* delta^2`) is summed only when the cheap test fails.
    pub(super) fn check_energy(&self, start: &EnergyStart, dt: f64) -> Result<(), String> {
        let p = &self.particles;
        if p.len() != start.x.len() {
            return Ok(());
        }
        let kinetic = p.kinetic_energy();
        let g = self.config.gravity;
        let mut sources = 0.0;
        for i in 0..p.len() {
            let moved = p.x[i] - start.x[i];
            // Gravity's work, exactly (a 2D scene moves in its plane: its normal part none).
            sources += p.mass[i] * g.dot(&moved);
            if let Some(c) = &self.config.coupling {
                let f = &self.fluid;
                // The fluid brings a particle at most to its velocity and spin, and the
                // pressure-gradient force works over its path.
                let (u, w) = (f.u.get(i), f.half_vorticity.get(i));
                sources += 0.5 * p.mass[i] * u.map_or(0.0, |u| u.norm_squared())
                    + 0.5 * p.inertia[i] * w.map_or(0.0, |w| w.norm_squared());
                if c.pressure_gradient_force {
                    let volume = PI / 6.0 * p.diameter[i].powi(3);
                    let grad_p = f.grad_p.get(i).map_or(0.0, |v| v.norm());
                    sources += c.fluid.density * volume * (grad_p + g.norm()) * moved.norm();
                }
            }
        }
        let sources = sources.max(0.0);
        if kinetic <= GROWTH * (start.kinetic + sources) {
            return Ok(());
        }
        let (elastic_0, cohesion_0) = self.contact_energy(&start.x);
        let (elastic_1, cohesion_1) = self.contact_energy(&p.x);
        let budget = start.kinetic + elastic_0 + sources + cohesion_0.max(cohesion_1);
        if kinetic + elastic_1 <= GROWTH * budget {
            return Ok(());
        }
        let fastest = (0..p.len())
            .max_by(|&a, &b| p.v[a].norm_squared().total_cmp(&p.v[b].norm_squared()))
            .unwrap_or(0);
        Err(format!(
            "the DEM's energy grows without a source: {:e} J of kinetic and elastic energy after a fluid step of {dt:e} s, from {:e} J, more than {GROWTH} times what gravity, the fluid and the contacts' stored energy can give ({budget:e} J); the fastest is particle {} (diameter {:e} m) at {:?}, {:e} m/s: its contacts are not resolved; raise collisionResolutionSteps (or lower youngsModulus)",
            kinetic + elastic_1,
            start.kinetic + elastic_0,
            p.id[fastest],
            p.diameter[fastest],
            p.x[fastest].as_slice(),
            p.v[fastest].norm()
        ))
    }

    /// (Hertz's stored energy, the bound on cohesion's work) of the contacts with the
    /// particles at `x`, J.
    fn contact_energy(&self, x: &[Vec3]) -> (f64, f64) {
        let p = &self.particles;
        let n_materials = self.config.materials.len();
        let (chi_pair, chi_wall) = (
            self.config.pair.cohesion_energy_density,
            self.config.wall.cohesion_energy_density,
        );
        let (mut elastic, mut cohesion) = (0.0, 0.0);
        let mut add = |e_star: f64, r: f64, overlap: f64, chi: f64| {
            elastic += 8.0 / 15.0 * e_star * r.sqrt() * overlap * overlap * overlap.sqrt();
            cohesion += chi * 2.0 * PI * r * overlap * overlap;
        };
        for (i, j) in self.touching_pairs_at(x) {
            let (i, j) = (i as usize, j as usize);
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let overlap = ri + rj - (x[i] - x[j]).norm();
            let law =
                &self.pair_laws[p.material[i] as usize * n_materials + p.material[j] as usize];
            add(law.normal.e_star, ri * rj / (ri + rj), overlap, chi_pair);
        }
        if let Some(walls) = &self.walls {
            let mut touches = Vec::new();
            for (i, &xi) in x.iter().enumerate() {
                walls.contacts(xi, p.radius[i], &mut touches);
                let law = &self.wall_laws[p.material[i] as usize];
                for t in &touches {
                    add(law.normal.e_star, p.radius[i], t.overlap, chi_wall);
                }
            }
        }
        (elastic, cohesion)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{ball, config, interaction, DRY};
    use crate::scene::Scene;
    use crate::Vec3;

    /// Two 1 mm glass beads head on at 1 m/s each, `steps` a contact, no gravity; the
    /// first error of 20 fluid steps of 1e-4 s, and the largest kinetic energy before it.
    fn head_on(steps: f64) -> (Option<String>, f64) {
        let mut c = config(Vec3::zeros(), interaction(0.0, 0.0), interaction(0.0, 0.0));
        c.collision_resolution_steps = steps;
        let d = 1e-3;
        let mut scene = Scene::from_config(
            c,
            &[
                ball(Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0), Vec3::zeros(), d),
                ball(
                    Vec3::new(1.1 * d, 0.0, 0.0),
                    Vec3::new(-1.0, 0.0, 0.0),
                    Vec3::zeros(),
                    d,
                ),
            ],
        );
        let mut most: f64 = 0.0;
        for _ in 0..20 {
            match scene.advance(1e-4, &DRY) {
                Ok(r) => most = most.max(r.kinetic_energy),
                Err(e) => return (Some(e), most),
            }
        }
        (None, most)
    }

    #[test]
    fn an_unresolved_contact_stops_while_its_energy_is_finite_and_a_resolved_one_runs() {
        let initial = 2.0 * 0.5 * 2500.0 * std::f64::consts::PI / 6.0 * 1e-9;
        // Resolved (30 steps a contact): e = 0.5 takes energy away.
        let (error, most) = head_on(30.0);
        assert_eq!(error, None);
        assert!(most <= initial * (1.0 + 1e-12), "{most} vs {initial}");
        // A step of the contact time: the overlap of one step is far beyond Hertz's peak,
        // and the pair would fly apart with 7.6 times its energy.
        let (error, most) = head_on(1.0);
        assert!(most <= initial * (1.0 + 1e-12), "{most} vs {initial}");
        let error = error.expect("no stop");
        assert!(
            error.starts_with("the DEM's energy grows without a source")
                && error.contains("collisionResolutionSteps"),
            "{error}"
        );
    }
}
