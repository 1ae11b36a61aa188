//! Structure-of-arrays particle store: one contiguous array per quantity, so the hot loops
//! walk plain slices and the positions cross to OpenFOAM as `3 n` doubles without a copy.

use crate::settings::ParticleInit;
use crate::Vec3;
use std::f64::consts::PI;

#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Centre, m.
    pub x: Vec<Vec3>,
    /// Velocity, m/s.
    pub v: Vec<Vec3>,
    /// Angular velocity, rad/s.
    pub omega: Vec<Vec3>,
    /// Contact force of the last evaluation, N.
    pub force: Vec<Vec3>,
    /// Contact torque of the last evaluation, N m.
    pub torque: Vec<Vec3>,
    /// m
    pub diameter: Vec<f64>,
    /// m
    pub radius: Vec<f64>,
    /// kg
    pub mass: Vec<f64>,
    /// Moment of inertia of a solid sphere, 1/10 m d^2, kg m^2.
    pub inertia: Vec<f64>,
    /// Index into the scene's materials.
    pub material: Vec<u16>,
    /// Global id, stable across removals (for contact history and output).
    pub id: Vec<u64>,
    /// The mesh cell holding the centre, set by the solver's locate step (-1: not located
    /// yet, or outside the mesh).
    pub cell: Vec<i32>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds a particle of `density` (kg/m^3) with the global id `id`.
    pub fn push(&mut self, p: &ParticleInit, density: f64, id: u64) {
        let diameter = p.diameter;
        let mass = density * PI / 6.0 * diameter.powi(3);
        self.x.push(p.position);
        self.v.push(p.velocity);
        self.omega.push(p.angular_velocity);
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.diameter.push(diameter);
        self.radius.push(0.5 * diameter);
        self.mass.push(mass);
        self.inertia.push(0.1 * mass * diameter * diameter);
        self.material.push(p.material);
        self.id.push(id);
        self.cell.push(-1);
    }

    /// Keeps the particles for which `keep(i)` holds, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        retain_flagged(&mut self.x, keep);
        retain_flagged(&mut self.v, keep);
        retain_flagged(&mut self.omega, keep);
        retain_flagged(&mut self.force, keep);
        retain_flagged(&mut self.torque, keep);
        retain_flagged(&mut self.diameter, keep);
        retain_flagged(&mut self.radius, keep);
        retain_flagged(&mut self.mass, keep);
        retain_flagged(&mut self.inertia, keep);
        retain_flagged(&mut self.material, keep);
        retain_flagged(&mut self.id, keep);
        retain_flagged(&mut self.cell, keep);
    }

    /// Translational plus rotational kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.v[i].norm_squared()
                    + 0.5 * self.inertia[i] * self.omega[i].norm_squared()
            })
            .sum()
    }
}

/// Keeps `values[i]` where `keep[i]`, in order (`keep` as long as `values`).
pub fn retain_flagged<T>(values: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    values.retain(|_| *k.next().unwrap());
}

/// `3 n` doubles over a slice of vectors (nalgebra's `Vector3<f64>` is three packed f64).
pub fn flat(v: &[Vec3]) -> &[f64] {
    const _: () = assert!(std::mem::size_of::<Vec3>() == 3 * std::mem::size_of::<f64>());
    // SAFETY: Vector3<f64> is repr(C) over [f64; 3], so n vectors are 3 n contiguous f64.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const f64, 3 * v.len()) }
}

/// Mutable vectors over `3 n` doubles; None when the length is not a multiple of 3.
pub fn vectors_mut(values: &mut [f64]) -> Option<&mut [Vec3]> {
    if !values.len().is_multiple_of(3) {
        return None;
    }
    // SAFETY: as in `vectors`, with the unique borrow carried over.
    Some(unsafe {
        std::slice::from_raw_parts_mut(values.as_mut_ptr() as *mut Vec3, values.len() / 3)
    })
}

/// Vectors over `3 n` doubles; None when the length is not a multiple of 3.
pub fn vectors(values: &[f64]) -> Option<&[Vec3]> {
    if !values.len().is_multiple_of(3) {
        return None;
    }
    // SAFETY: as in `flat`; alignment of Vec3 is that of f64.
    Some(unsafe { std::slice::from_raw_parts(values.as_ptr() as *const Vec3, values.len() / 3) })
}
