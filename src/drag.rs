//! Drag closures, as the per-particle exchange coefficient `K_i` (kg/s) with the force on the
//! particle `K_i (u - v)` and the opposite on the fluid (seed eqs. 3-4; design.md 4.2-4.3).
//!
//! Gidaspow's switch (OpenFOAM's ErgunWenYuDrag, references.md 2.1): Ergun below a voidage of
//! 0.8, Wen & Yu above. Written as `K_i = V_i beta / (1 - eps)` ("formulation A"); DPMFoam's
//! "formulation B" divides it by `eps`. At `eps = 1` Wen & Yu is Schiller-Naumann exactly.

use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragModel {
    SchillerNaumann,
    ErgunWenYu,
}

impl DragModel {
    pub fn name(self) -> &'static str {
        match self {
            DragModel::SchillerNaumann => "SchillerNaumann",
            DragModel::ErgunWenYu => "ErgunWenYu",
        }
    }
}

/// The fluid as the drag sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// kg/m^3
    pub density: f64,
    /// Dynamic viscosity, Pa s.
    pub viscosity: f64,
}

/// Schiller & Naumann (1935): `Cd Re / 24 = 1 + 0.15 Re^0.687` below Re = 1000, `Cd = 0.44` above.
#[inline]
pub fn schiller_naumann_cd_re_24(re: f64) -> f64 {
    if re > 1000.0 {
        0.44 * re / 24.0
    } else {
        1.0 + 0.15 * re.powf(0.687)
    }
}

/// Drag coefficient Cd of Schiller & Naumann.
pub fn schiller_naumann_cd(re: f64) -> f64 {
    24.0 / re * schiller_naumann_cd_re_24(re)
}

/// `K_i` (kg/s) of a sphere of diameter `d` slipping at `slip` (m/s) through fluid of voidage
/// `eps`. `eps_pow` is `eps^-2.65`, computed once per fluid step by the caller.
#[inline]
pub fn exchange_coefficient(
    model: DragModel,
    fluid: &Fluid,
    d: f64,
    eps: f64,
    eps_pow: f64,
    slip: f64,
) -> f64 {
    let stokes = 3.0 * PI * fluid.viscosity * d;
    match model {
        DragModel::SchillerNaumann => {
            stokes * schiller_naumann_cd_re_24(fluid.density * d * slip / fluid.viscosity)
        }
        DragModel::ErgunWenYu if eps < 0.8 => {
            let volume = PI / 6.0 * d * d * d;
            volume
                * (150.0 * (1.0 - eps) * fluid.viscosity / (eps * d * d)
                    + 1.75 * fluid.density * slip / d)
        }
        DragModel::ErgunWenYu => {
            // 0.75 Cd rho eps |u-v| / d eps^-2.65 V, with Cd Re from Re = eps rho d |u-v| / mu.
            let re = eps * fluid.density * d * slip / fluid.viscosity;
            stokes * schiller_naumann_cd_re_24(re) * eps_pow
        }
    }
}
