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

/// A drag closure: `K_i` (kg/s) of a sphere of diameter `d` slipping at `slip` (m/s) through
/// fluid of voidage `eps`. `eps_pow` is `eps^-2.65`, computed once per fluid step by the
/// caller. Chosen once per scene: the kick and the exchange are monomorphised over it.
pub trait DragLaw: Send + Sync + 'static {
    const MODEL: DragModel;
    fn coefficient(fluid: &Fluid, d: f64, eps: f64, eps_pow: f64, slip: f64) -> f64;
}

/// Schiller & Naumann: `K_i = 3 pi mu d (Cd Re / 24)`, no voidage correction.
pub struct SchillerNaumann;

/// Gidaspow's switch: Ergun below eps = 0.8, Wen & Yu above.
pub struct ErgunWenYu;

impl DragLaw for SchillerNaumann {
    const MODEL: DragModel = DragModel::SchillerNaumann;
    #[inline(always)]
    fn coefficient(fluid: &Fluid, d: f64, _eps: f64, _eps_pow: f64, slip: f64) -> f64 {
        let stokes = 3.0 * PI * fluid.viscosity * d;
        stokes * schiller_naumann_cd_re_24(fluid.density * d * slip / fluid.viscosity)
    }
}

impl DragLaw for ErgunWenYu {
    const MODEL: DragModel = DragModel::ErgunWenYu;
    #[inline(always)]
    fn coefficient(fluid: &Fluid, d: f64, eps: f64, eps_pow: f64, slip: f64) -> f64 {
        if eps < 0.8 {
            let volume = PI / 6.0 * d * d * d;
            volume
                * (150.0 * (1.0 - eps) * fluid.viscosity / (eps * d * d)
                    + 1.75 * fluid.density * slip / d)
        } else {
            // 0.75 Cd rho eps |u-v| / d eps^-2.65 V, with Cd Re from Re = eps rho d |u-v| / mu.
            let stokes = 3.0 * PI * fluid.viscosity * d;
            let re = eps * fluid.density * d * slip / fluid.viscosity;
            stokes * schiller_naumann_cd_re_24(re) * eps_pow
        }
    }
}

/// `K_i` of the named model (for one-off use; the scene's loops use [`DragLaw`] directly).
pub fn exchange_coefficient(
    model: DragModel,
    fluid: &Fluid,
    d: f64,
    eps: f64,
    eps_pow: f64,
    slip: f64,
) -> f64 {
    match model {
        DragModel::SchillerNaumann => SchillerNaumann::coefficient(fluid, d, eps, eps_pow, slip),
        DragModel::ErgunWenYu => ErgunWenYu::coefficient(fluid, d, eps, eps_pow, slip),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::FluidAtParticles;
    use crate::integrate::kick;
    use crate::settings::{Coupling, Formulation};
    use crate::Vec3;

    const AIR: Fluid = Fluid {
        density: 1.2,
        viscosity: 1.8e-5,
    };
    const D: f64 = 1e-3;

    /// Slip velocities giving particle Reynolds numbers (no eps) 1e-3 ... 1e4, both sides of
    /// the Re = 1000 switch included.
    fn slips(fluid: &Fluid, d: f64) -> Vec<f64> {
        let mut re: Vec<f64> = (0..=56)
            .map(|k| 10f64.powf(-3.0 + k as f64 / 8.0))
            .collect();
        re.extend([999.0, 1000.0, 1001.0, 1250.0, 1389.0]);
        re.iter()
            .map(|r| r * fluid.viscosity / (fluid.density * d))
            .collect()
    }

    fn coupling(drag: DragModel, formulation: Formulation, fluid: Fluid) -> Coupling {
        Coupling {
            drag,
            formulation,
            fluid,
            pressure_gradient_force: false,
            fluid_torque: false,
            min_voidage: 0.3,
            undisturbed_velocity: false,
            depth: 0.0,
        }
    }

    /// K_i of one particle at voidage `eps` through the scene's path (coupling.rs).
    fn scene_coefficient(c: &Coupling, d: f64, eps: f64, slip: f64) -> f64 {
        let at = FluidAtParticles {
            voidage: vec![eps],
            voidage_pow: vec![eps.powf(-2.65)],
            ..Default::default()
        };
        at.coefficient(c, 0, d, slip)
    }

    /// OpenFOAM ESI v1912 ErgunWenYuDragForce.C, Sp (references.md 2.1), written as it reads.
    fn openfoam_ergun_wen_yu_sp(fluid: &Fluid, d: f64, rho_p: f64, alphac: f64, slip: f64) -> f64 {
        let mass = rho_p * PI / 6.0 * d * d * d;
        let (muc, rhoc) = (fluid.viscosity, fluid.density);
        let re = rhoc * slip * d / muc.max(f64::MIN_POSITIVE);
        let cd_re = |re: f64| {
            if re > 1000.0 {
                0.44 * re
            } else {
                24.0 * (1.0 + 0.15 * re.powf(0.687))
            }
        };
        if alphac < 0.8 {
            (mass / rho_p) * (150.0 * (1.0 - alphac) / alphac + 1.75 * re) * muc / (alphac * d * d)
        } else {
            (mass / rho_p) * 0.75 * cd_re(alphac * re) * muc * alphac.powf(-2.65) / (alphac * d * d)
        }
    }

    #[test]
    fn wen_yu_at_unit_voidage_is_schiller_naumann_exactly() {
        for formulation in [Formulation::A, Formulation::B] {
            let sn = coupling(DragModel::SchillerNaumann, formulation, AIR);
            let ewy = coupling(DragModel::ErgunWenYu, formulation, AIR);
            for slip in slips(&AIR, D) {
                let k_sn =
                    exchange_coefficient(DragModel::SchillerNaumann, &AIR, D, 1.0, 1.0, slip);
                let k_ewy = exchange_coefficient(DragModel::ErgunWenYu, &AIR, D, 1.0, 1.0, slip);
                assert_eq!(k_sn, k_ewy, "slip {slip}");
                assert_eq!(scene_coefficient(&sn, D, 1.0, slip), k_sn);
                assert_eq!(scene_coefficient(&ewy, D, 1.0, slip), k_sn);
            }
        }
    }

    #[test]
    fn schiller_naumann_is_half_rho_cd_area_slip_and_stokes_at_low_re() {
        let stokes = 3.0 * PI * AIR.viscosity * D;
        for model in [DragModel::SchillerNaumann, DragModel::ErgunWenYu] {
            assert_eq!(exchange_coefficient(model, &AIR, D, 1.0, 1.0, 0.0), stokes);
            // Re = 1e-10: 1 + 0.15 Re^0.687 - 1 = 2e-8.
            let slip = 1e-10 * AIR.viscosity / (AIR.density * D);
            let k = exchange_coefficient(model, &AIR, D, 1.0, 1.0, slip);
            assert!(k > stokes && k / stokes - 1.0 < 1e-7, "{k} vs {stokes}");
        }
        // F = K U = 1/2 rho Cd (pi d^2 / 4) U^2, Cd = 24/Re (1 + 0.15 Re^0.687), 0.44 above 1000.
        for slip in slips(&AIR, D) {
            let re = AIR.density * D * slip / AIR.viscosity;
            let cd = if re > 1000.0 {
                0.44
            } else {
                24.0 / re * (1.0 + 0.15 * re.powf(0.687))
            };
            assert!((schiller_naumann_cd(re) / cd - 1.0).abs() < 1e-14);
            let k = exchange_coefficient(DragModel::SchillerNaumann, &AIR, D, 1.0, 1.0, slip);
            let expected = 0.125 * cd * AIR.density * PI * D * D * slip;
            assert!(
                (k / expected - 1.0).abs() < 1e-13,
                "Re {re}: {k} vs {expected}"
            );
        }
    }

    #[test]
    fn ergun_wen_yu_over_eps_is_openfoams_sp() {
        let water = Fluid {
            density: 1000.0,
            viscosity: 1e-3,
        };
        for fluid in [AIR, water] {
            let b = coupling(DragModel::ErgunWenYu, Formulation::B, fluid);
            let a = coupling(DragModel::ErgunWenYu, Formulation::A, fluid);
            for eps in [0.4, 0.5, 0.6, 0.79, 0.8, 0.81, 0.95] {
                for slip in slips(&fluid, D) {
                    let re = fluid.density * D * slip / fluid.viscosity;
                    if (eps * re - 1000.0).abs() < 1e-6 {
                        // On the Cd switch: the two roundings of eps Re may take either side.
                        continue;
                    }
                    let k_a = exchange_coefficient(
                        DragModel::ErgunWenYu,
                        &fluid,
                        D,
                        eps,
                        eps.powf(-2.65),
                        slip,
                    );
                    let sp = openfoam_ergun_wen_yu_sp(&fluid, D, 2500.0, eps, slip);
                    assert!(
                        (k_a / eps / sp - 1.0).abs() < 1e-12,
                        "eps {eps}, slip {slip}"
                    );
                    assert_eq!(scene_coefficient(&a, D, eps, slip), k_a);
                    let k_b = scene_coefficient(&b, D, eps, slip);
                    assert!((k_b / sp - 1.0).abs() < 1e-12, "eps {eps}, slip {slip}");
                    if eps == 0.5 {
                        // The expanded Ergun branch: V [150 (1-a) mu/(a^2 d^2) + 1.75 rho U/(a d)].
                        let volume = PI / 6.0 * D * D * D;
                        let ergun = volume
                            * (150.0 * 0.5 * fluid.viscosity / (0.25 * D * D)
                                + 1.75 * fluid.density * slip / (0.5 * D));
                        assert!((k_b / ergun - 1.0).abs() < 1e-12);
                    }
                }
            }
        }
    }

    #[test]
    fn settling_velocity_of_the_cfdem_case() {
        // CFDEM settlingTestMPI (references.md 9): d = 1e-4 m, rho_p = 3000, rho_f = 10,
        // nu = 1e-5 m^2/s; gravity with buoyancy. Schiller-Naumann: 0.13734 m/s.
        let fluid = Fluid {
            density: 10.0,
            viscosity: 1e-4,
        };
        let (d, rho_p, g) = (1e-4, 3000.0, 9.81);
        let mass = rho_p * PI / 6.0 * d * d * d;
        let a = Vec3::new(0.0, -(1.0 - fluid.density / rho_p) * g, 0.0);
        let (u, h) = (Vec3::zeros(), 1e-3);
        let mut v = Vec3::zeros();
        for _ in 0..1000 {
            let k = exchange_coefficient(
                DragModel::SchillerNaumann,
                &fluid,
                d,
                1.0,
                1.0,
                (u - v).norm(),
            );
            v = kick(v, a, u, k / mass, h);
        }
        let v_t = -v.y;
        // The force balance K(v) v = (rho_p - rho_f) V g, solved by bisection.
        let excess = |v: f64| {
            exchange_coefficient(DragModel::SchillerNaumann, &fluid, d, 1.0, 1.0, v) * v
                - (rho_p - fluid.density) * PI / 6.0 * d * d * d * g
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if excess(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let stokes = (rho_p - fluid.density) * g * d * d / (18.0 * fluid.viscosity);
        println!(
            "terminal velocity {v_t:.6} m/s (balance {lo:.6}, CFDEM script 0.13734, error {:.2e}); Stokes {stokes:.5}",
            v_t / 0.13734 - 1.0
        );
        assert!((v_t / lo - 1.0).abs() < 1e-9);
        // 0.1 % asked; 1e-4 holds (the script's figure has 5 digits: +-3.6e-5).
        assert!((v_t / 0.13734 - 1.0).abs() < 1e-4);
        assert!((stokes / 0.16296 - 1.0).abs() < 1e-4);
        assert!(v.x == 0.0 && v.z == 0.0);
    }
}
