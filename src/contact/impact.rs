//! The discrete head-on impact, integrated as the scene integrates a contact (velocity
//! Verlet with half kicks, the force after the drift from the half-kicked velocity and the
//! predicted one, the window of hertz.rs), and the steps a contact that a target error needs.
//!
//! Hertz with Tsuji damping scales out the speed, the sizes and the moduli: with the step a
//! fixed fraction of the contact time, the discrete impact, so its restitution error, depends
//! on the restitution, the steps a contact and the entry phase only (the unit tests of
//! contact/mod.rs check this to 1e-9 over pairs and speeds). One reference pair calibrates
//! every scene.

use super::cohesion::NoCohesion;
use super::rolling::NoRolling;
use super::{force_with, hertz, Contact, Interaction, Material, PairLaw};
use crate::Vec3;

/// A sphere: radius (m) and mass (kg).
#[derive(Clone, Copy, Debug)]
pub struct Body {
    pub radius: f64,
    pub mass: f64,
}

impl Body {
    pub fn new(material: &Material, diameter: f64) -> Self {
        Self {
            radius: 0.5 * diameter,
            mass: material.density * std::f64::consts::PI / 6.0 * diameter.powi(3),
        }
    }
}

/// What one integrated collision gives.
#[derive(Clone, Copy, Debug)]
pub struct Impact {
    /// -v_out / v_in of the relative normal velocity.
    pub restitution: f64,
    /// Kinetic energy after / before.
    pub energy_ratio: f64,
    /// Largest |E / E_in - 1| during the contact, E kinetic plus Hertz elastic energy
    /// (meaningful without damping).
    pub energy_drift: f64,
    /// From first touch to separation (interpolated within the last drift), s.
    pub duration: f64,
    /// Largest overlap, m.
    pub max_overlap: f64,
}

/// R* and m* of a contact of `i` with `j`, or with a wall (`None`: R* = r, m* = m).
pub fn effective(i: Body, j: Option<Body>) -> (f64, f64) {
    match j {
        Some(j) => (
            i.radius * j.radius / (i.radius + j.radius),
            i.mass * j.mass / (i.mass + j.mass),
        ),
        None => (i.radius, i.mass),
    }
}

/// Head-on collision along x of `i` with `j` (centre-of-mass frame) or with a fixed wall
/// (`j = None`), closing in at `v_in`, with the step `h`; the bodies start `1 + phase`
/// steps (0 <= phase < 1) before first touch, out of reach of the first step's window.
pub fn collide(law: &PairLaw, i: Body, j: Option<Body>, v_in: f64, h: f64, phase: f64) -> Impact {
    let (radius, mass) = effective(i, j);
    let k = hertz::stiffness(law.normal.e_star, radius);
    let mj = j.map_or(f64::INFINITY, |j| j.mass);
    let reach = i.radius + j.map_or(0.0, |j| j.radius);
    let gap = (1.0 + phase) * v_in * h;
    // i on the right moving left; j (or the wall's plane at x = 0) on the left.
    let (mut xi, mut vi) = (reach + gap, -v_in * mass / i.mass);
    let (mut xj, mut vj) = (0.0, if j.is_some() { v_in * mass / mj } else { 0.0 });
    let energy =
        |vi: f64, vj: f64| 0.5 * i.mass * vi * vi + j.map_or(0.0, |j| 0.5 * j.mass * vj * vj);
    let energy_in = energy(vi, vj);
    let mut shear = Vec3::zeros();
    let (mut force_x, mut t, mut before) = (0.0, 0.0, -gap);
    let mut end = None;
    let (mut touched, mut max_overlap, mut energy_drift) = (None, 0.0f64, 0.0f64);
    let duration = loop {
        vi += force_x / i.mass * 0.5 * h;
        vj -= force_x / mj * 0.5 * h;
        xi += vi * h;
        xj += vj * h;
        t += h;
        assert!(t < 1.0, "no separation");
        let overlap = reach - (xi - xj);
        // Positions are linear over a drift: the touch and the separation are interpolated.
        if touched.is_none() && overlap > 0.0 {
            touched = Some(t - h * overlap / (overlap - before));
        }
        if let (Some(start), true, None) = (touched, overlap <= 0.0, end) {
            end = Some(t - h + h * before / (before - overlap) - start);
        }
        let force_x_prev = force_x;
        force_x = 0.0;
        // As the scene: a force where the step's window, |v| h / 2 about the point,
        // reaches into the contact (hertz.rs); none once it is past.
        if overlap > -0.5 * h * (vi - vj).abs() {
            max_overlap = max_overlap.max(overlap);
            let c = Contact {
                normal: Vec3::x(),
                overlap,
                radius,
                mass,
                velocity: Vec3::new(vi - vj, 0.0, 0.0),
                spin: Vec3::zeros(),
                area: 0.0,
            };
            // The scene's prediction of the velocity at the point: h/2 a_n on top.
            let predicted = 0.5 * h * force_x_prev * (1.0 / i.mass + 1.0 / mj);
            let f = force_with::<hertz::Tsuji, NoCohesion, NoRolling>(
                law, &c, predicted, &mut shear, h,
            );
            assert_eq!(f.tangential, Vec3::zeros());
            force_x = f.force.x;
        } else if let Some(end) = end {
            break end;
        }
        vi += force_x / i.mass * 0.5 * h;
        vj -= force_x / mj * 0.5 * h;
        if overlap > 0.0 {
            // Kinetic plus elastic energy, 2/5 k delta^5/2, at the synchronous point.
            let total = energy(vi, vj) + 0.4 * k * overlap * overlap * overlap.sqrt();
            energy_drift = energy_drift.max((total / energy_in - 1.0).abs());
        }
        before = overlap;
    };
    Impact {
        restitution: (vi - vj) / v_in,
        energy_ratio: energy(vi, vj) / energy_in,
        energy_drift,
        duration,
        max_overlap,
    }
}

/// Entry phases an error is the worst over: the impact starts `1 + k / PHASES` steps before
/// the first touch.
pub const PHASES: usize = 8;

/// The largest relative restitution error `|e_measured / e - 1|` over [`PHASES`] entry phases
/// of the discrete impact at `steps` a contact (cohesion off; 0 < e <= 1).
pub fn restitution_error(e: f64, steps: f64) -> f64 {
    const REFERENCE: Material = Material {
        density: 2000.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };
    let dry = Interaction {
        restitution: e,
        friction: 0.0,
        cohesion_energy_density: 0.0,
        rolling_friction: 0.0,
    };
    let law = PairLaw::new(&REFERENCE, &REFERENCE, &dry);
    let ball = Body::new(&REFERENCE, 1e-3);
    let v_in = 1.0;
    let (radius, mass) = effective(ball, Some(ball));
    let h = hertz::contact_time(law.normal.e_star, radius, mass, v_in) / steps;
    (0..PHASES)
        .map(|k| {
            let impact = collide(&law, ball, Some(ball), v_in, h, k as f64 / PHASES as f64);
            (impact.restitution / e - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// The fewest steps a contact (a whole number, at least 8) at which every restitution of
/// `restitutions` is recovered within `tolerance` at every entry phase.
pub fn steps_for_restitution(restitutions: &[f64], tolerance: f64) -> Result<f64, String> {
    const MOST: f64 = 1e5;
    let worst = |steps: f64| {
        restitutions
            .iter()
            .map(|&e| restitution_error(e, steps))
            .fold(0.0, f64::max)
    };
    // Up by 2^(1/4) until it holds, then the bisection between the last two counts.
    let (mut low, mut high) = (8.0, 8.0);
    while worst(high) > tolerance {
        low = high;
        high = (high * 2f64.powf(0.25)).ceil();
        if high > MOST {
            return Err(format!(
                "restitutionTolerance {tolerance:e}: needs more than {MOST:e} steps a contact for restitutions {restitutions:?}; raise it"
            ));
        }
    }
    while high - low > 1.0 {
        let mid = (0.5 * (low + high)).floor();
        if worst(mid) > tolerance {
            low = mid;
        } else {
            high = mid;
        }
    }
    Ok(high)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_steps_picked_meet_the_target_and_one_fewer_does_not_or_is_the_floor() {
        for (restitutions, tolerance) in [
            (vec![0.5], 1e-3),
            (vec![0.5, 0.8], 1e-4),
            (vec![0.05, 0.5], 1e-3),
            (vec![0.9], 1e-2),
        ] {
            let steps = steps_for_restitution(&restitutions, tolerance).unwrap();
            let worst = |n: f64| {
                restitutions
                    .iter()
                    .map(|&e| restitution_error(e, n))
                    .fold(0.0, f64::max)
            };
            assert!(worst(steps) <= tolerance, "{restitutions:?}: {steps}");
            assert!(steps == 8.0 || worst(steps - 1.0) > tolerance, "{steps}");
        }
        // Second order: a tolerance 100x tighter costs about 10x the steps.
        let coarse = steps_for_restitution(&[0.5], 1e-3).unwrap();
        let fine = steps_for_restitution(&[0.5], 1e-5).unwrap();
        assert!((5.0..20.0).contains(&(fine / coarse)), "{coarse} -> {fine}");
        assert!(steps_for_restitution(&[0.5], 1e-30)
            .unwrap_err()
            .starts_with("restitutionTolerance"));
    }
}
