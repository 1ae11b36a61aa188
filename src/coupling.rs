//! The fluid seen by the particles, and the particles seen by the fluid (seed eq. 3;
//! design.md 4.2, 4.4): per-cell solid volume -> voidage, exchange coefficient and momentum.

use crate::drag;
use crate::particles::{retain_flagged, vectors, Particles};
use crate::settings::{Coupling, Formulation};
use crate::Vec3;
use std::f64::consts::PI;

/// Fluid values at each particle, held over one fluid step.
#[derive(Clone, Debug, Default)]
pub struct FluidAtParticles {
    pub u: Vec<Vec3>,
    pub half_vorticity: Vec<Vec3>,
    pub grad_p: Vec<Vec3>,
    pub voidage: Vec<f64>,
    /// voidage^-2.65 (Wen & Yu), once per step rather than once per sub-step.
    pub voidage_pow: Vec<f64>,
}

fn copy_vectors(
    name: &str,
    n: usize,
    values: &[f64],
    needed: bool,
    into: &mut Vec<Vec3>,
) -> Result<(), String> {
    into.clear();
    if values.is_empty() && !needed {
        into.resize(n, Vec3::zeros());
        return Ok(());
    }
    match vectors(values) {
        Some(v) if v.len() == n => {
            into.extend_from_slice(v);
            Ok(())
        }
        _ => Err(format!(
            "evolve: {name} has {} values for {n} particles (3 each)",
            values.len()
        )),
    }
}

impl FluidAtParticles {
    /// Takes the fluid fields at the particles for the coming step (checked lengths).
    pub fn set(
        &mut self,
        n: usize,
        c: &Coupling,
        u: &[f64],
        half_vorticity: &[f64],
        grad_p: &[f64],
        voidage: &[f64],
    ) -> Result<(), String> {
        copy_vectors("fluid velocity", n, u, true, &mut self.u)?;
        copy_vectors(
            "fluid half vorticity",
            n,
            half_vorticity,
            c.fluid_torque,
            &mut self.half_vorticity,
        )?;
        copy_vectors(
            "pressure gradient",
            n,
            grad_p,
            c.pressure_gradient_force,
            &mut self.grad_p,
        )?;
        if voidage.len() != n {
            return Err(format!(
                "evolve: voidage has {} values for {n} particles",
                voidage.len()
            ));
        }
        if let Some(bad) = voidage.iter().find(|e| !(**e > 0.0 && **e <= 1.0)) {
            return Err(format!(
                "evolve: voidage {bad} at a particle is outside (0, 1]"
            ));
        }
        self.voidage.clear();
        self.voidage.extend_from_slice(voidage);
        self.voidage_pow.clear();
        self.voidage_pow
            .extend(voidage.iter().map(|e| e.powf(-2.65)));
        Ok(())
    }

    /// Keeps the values of the particles that stay (as `Particles::retain`), so the exchange
    /// right after a removal still sees the step's fluid.
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T>(values: &mut Vec<T>, keep: &[bool]) {
            if values.len() == keep.len() {
                retain_flagged(values, keep);
            } else {
                values.clear();
            }
        }
        filter(&mut self.u, keep);
        filter(&mut self.half_vorticity, keep);
        filter(&mut self.grad_p, keep);
        filter(&mut self.voidage, keep);
        filter(&mut self.voidage_pow, keep);
    }

    /// K_i of particle `i` (kg/s) slipping at `slip` through the fluid.
    #[inline]
    pub fn coefficient(&self, c: &Coupling, i: usize, d: f64, slip: f64) -> f64 {
        let eps = self.voidage[i];
        let k = drag::exchange_coefficient(c.drag, &c.fluid, d, eps, self.voidage_pow[i], slip);
        match c.formulation {
            Formulation::A => k,
            Formulation::B => k / eps,
        }
    }
}

/// Per cell: voidage `1 - Vs / Vcell` (clipped below at `min_voidage`), `K / rho_f` (1/s) and
/// `K Up / rho_f` (m/s^2) with `K = sum K_i / Vcell`. Returns the number of clipped cells.
#[allow(clippy::too_many_arguments)]
pub fn cell_fields(
    p: &Particles,
    coupling: Option<&Coupling>,
    fluid: &FluidAtParticles,
    cells: &[i32],
    cell_volumes: &[f64],
    voidage: &mut [f64],
    exchange_coefficient: &mut [f64],
    exchange_momentum: &mut [f64],
) -> Result<usize, String> {
    let n_cells = cell_volumes.len();
    if cells.len() != p.len() {
        return Err(format!(
            "exchange: {} cells for {} particles",
            cells.len(),
            p.len()
        ));
    }
    if voidage.len() != n_cells
        || exchange_coefficient.len() != n_cells
        || exchange_momentum.len() != 3 * n_cells
    {
        return Err(format!(
            "exchange: output fields do not match the {n_cells} cells"
        ));
    }
    voidage.fill(0.0);
    exchange_coefficient.fill(0.0);
    exchange_momentum.fill(0.0);
    let have_fluid = fluid.u.len() == p.len();
    for (i, &cell) in cells.iter().enumerate() {
        if cell < 0 || cell as usize >= n_cells {
            return Err(format!(
                "exchange: particle {} is in cell {cell}, not in the mesh",
                p.id[i]
            ));
        }
        let cell = cell as usize;
        let d = p.diameter[i];
        voidage[cell] += PI / 6.0 * d * d * d;
        if let (Some(c), true) = (coupling, have_fluid) {
            let k = fluid.coefficient(c, i, d, (fluid.u[i] - p.v[i]).norm());
            exchange_coefficient[cell] += k;
            for a in 0..3 {
                exchange_momentum[3 * cell + a] += k * p.v[i][a];
            }
        }
    }
    let rho = coupling.map_or(1.0, |c| c.fluid.density);
    let min_voidage = coupling.map_or(0.0, |c| c.min_voidage);
    let mut clipped = 0;
    for cell in 0..n_cells {
        let volume = cell_volumes[cell];
        let eps = 1.0 - voidage[cell] / volume;
        voidage[cell] = if eps < min_voidage {
            clipped += 1;
            min_voidage
        } else {
            eps
        };
        exchange_coefficient[cell] /= volume * rho;
        for a in 0..3 {
            exchange_momentum[3 * cell + a] /= volume * rho;
        }
    }
    Ok(clipped)
}
