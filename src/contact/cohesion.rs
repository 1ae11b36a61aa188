//! Cohesion, the seed's eq. 6: `F = chi A`, pulling along the normal while in contact, with
//! `A` the area of the lens where the two spheres (or sphere and wall) overlap
//! (LIGGGHTS cohesion sjkr; OpenFOAM's overlapArea; references.md 7.3).
//!
//! A scene without cohesion is compiled with [`NoCohesion`]: `ACTIVE` is a constant, so
//! neither the area nor the force is computed in its pair loop.

use std::f64::consts::PI;

/// Chosen once per scene; the kernel is monomorphised over it.
pub trait Cohesion: Send + Sync + 'static {
    const ACTIVE: bool;
}

pub struct NoCohesion;
pub struct WithCohesion;

impl Cohesion for NoCohesion {
    const ACTIVE: bool = false;
}

impl Cohesion for WithCohesion {
    const ACTIVE: bool = true;
}

/// Area of the circle where spheres of radii `ri`, `rj` at centre distance `dist` intersect, m^2.
#[inline(always)]
pub fn sphere_sphere_area(ri: f64, rj: f64, dist: f64) -> f64 {
    let product = (-dist + ri - rj) * (-dist - ri + rj) * (-dist + ri + rj) * (dist + ri + rj);
    (PI / 4.0 * product / (dist * dist)).max(0.0)
}

/// Area where a sphere of radius `r` at distance `dist` from a plane cuts it, m^2.
#[inline(always)]
pub fn sphere_wall_area(r: f64, dist: f64) -> f64 {
    (PI * (r * r - dist * dist)).max(0.0)
}
