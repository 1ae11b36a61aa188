//! Hertz normal contact with Tsuji damping (Tsuji, Tanaka & Ishida 1992):
//! `F_n = k delta^1.5 - alpha sqrt(m* k) delta^0.25 (v . n)`, `k = 4/3 E* sqrt(R*)`.
//!
//! With `alpha = sqrt(5) (-ln e) / sqrt(pi^2 + ln^2 e)` the restitution is exactly `e` at
//! every impact speed (Antypov & Elliott 2011; references.md 7.1). The force is not clipped
//! at zero near separation (as LIGGGHTS' default): clipping would break that exactness.

use std::f64::consts::PI;

/// Tsuji damping coefficient alpha that gives the restitution `e` for a Hertz contact.
pub fn damping_from_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let log_e = -e.ln();
    5f64.sqrt() * log_e / (PI * PI + log_e * log_e).sqrt()
}

/// Hertz stiffness `k = 4/3 E* sqrt(R*)`, N/m^1.5.
#[inline(always)]
pub fn stiffness(e_star: f64, radius: f64) -> f64 {
    4.0 / 3.0 * e_star * radius.sqrt()
}

/// Normal force on i along the normal (positive pushes apart), N. `approach` is the relative
/// velocity along the normal, negative while the bodies close in.
#[inline(always)]
pub fn normal_force(k: f64, alpha: f64, mass: f64, overlap: f64, approach: f64) -> f64 {
    let root = overlap.sqrt();
    let elastic = k * overlap * root;
    let damping = alpha * (mass * k).sqrt() * root.sqrt();
    elastic - damping * approach
}

/// Duration of a Hertz impact at approach speed `speed` (undamped), s:
/// `2.87 (m*^2 / (R* E*^2 v))^(1/5)` (LIGGGHTS fix check/timestep/gran; references.md 7.1).
pub fn contact_time(e_star: f64, radius: f64, mass: f64, speed: f64) -> f64 {
    2.87 * (mass * mass / (radius * e_star * e_star * speed)).powf(0.2)
}
