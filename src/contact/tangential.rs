//! Tangential spring with history and the Coulomb limit (Mindlin stiffness; LIGGGHTS
//! tangential_model_history, references.md 7.2).
//!
//! The spring is turned into the current tangent plane (its length kept), stretched by the
//! tangential slip over the step, and cut back to `mu |F_n| / k_t` when it slides.

use super::{Contact, PairLaw};
use crate::Vec3;

/// Tangential force on i, N; updates `shear` (the spring's stretch, m).
#[inline(always)]
pub fn force(
    law: &PairLaw,
    c: &Contact,
    normal_force: f64,
    tangential_velocity: &Vec3,
    shear: &mut Vec3,
    h: f64,
) -> Vec3 {
    // Keep the spring in the tangent plane as the contact normal turns.
    let length_sq = shear.norm_squared();
    if length_sq > 0.0 {
        *shear -= c.normal * shear.dot(&c.normal);
        let turned_sq = shear.norm_squared();
        if turned_sq > 0.0 {
            *shear *= (length_sq / turned_sq).sqrt();
        }
    }
    *shear += tangential_velocity * h;

    let k_t = 8.0 * law.g_star * (c.radius * c.overlap).sqrt();
    let spring = -k_t * *shear;
    let limit = law.friction * normal_force;
    let spring_sq = spring.norm_squared();
    if spring_sq > limit * limit {
        // Sliding: the force sits on the Coulomb limit and the spring is cut back to it.
        let sliding = spring * (limit / spring_sq.sqrt());
        *shear = -sliding / k_t;
        sliding
    } else {
        // Sticking: spring plus the same damping ratio as the normal law (LIGGGHTS'
        // gamma_t = sqrt(2/3) alpha sqrt(m* k_t)).
        let damping = (2.0f64 / 3.0).sqrt() * law.alpha * (c.mass * k_t).sqrt();
        spring - damping * tangential_velocity
    }
}
