//! Contact laws between two spheres, or a sphere and a wall (references.md section 7).
//!
//! One law a file, each with its own parameters next to its formula, combined in
//! [`force`] as LIGGGHTS combines its models (a scene's stepper is instantiated once per
//! combination and picked at construction, scene.rs `Stepper::pick`):
//! - [`hertz`]: [`NormalLaw`] Hertz with Tsuji damping, calibrated from the restitution, or
//!   the adhesive wall's over-damped Hertz (restitution 0 at walls);
//! - [`tangential`]: [`TangentialLaw`] Mindlin spring with history and the Coulomb limit;
//! - [`cohesion`]: [`cohesion::Cohesion`] the seed's eq. 6, `F = chi * A_overlap`, or none;
//! - [`rolling`]: [`rolling::Rolling`] a constant directional rolling torque (LIGGGHTS'
//!   `rolling_friction cdt`), or none.
//!
//! The optional laws are type parameters: a scene without cohesion or rolling resistance runs
//! a kernel in which neither is computed.

pub mod cohesion;
pub mod hertz;
pub mod impact;
pub mod rolling;
pub mod tangential;

use crate::Vec3;
use cohesion::{Cohesion, CohesionEnergy};
use hertz::HertzTsuji;
use rolling::{Rolling, RollingFriction};
use tangential::MindlinCoulomb;

/// Elastic properties of one material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// kg/m^3
    pub density: f64,
    /// Pa
    pub youngs_modulus: f64,
    /// -
    pub poisson_ratio: f64,
}

/// What the user gives for a kind of contact (particle-particle or particle-wall).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interaction {
    pub restitution: f64,
    pub friction: f64,
    /// J/m^3
    pub cohesion_energy_density: f64,
    /// Rolling friction coefficient mu_r (-), 0 for none.
    pub rolling_friction: f64,
}

/// A normal force law over the Hertz-Tsuji parameters ([`hertz::Tsuji`], or the adhesive
/// wall's [`hertz::Adhesive`]); chosen once per scene, the kernel is monomorphised over it.
pub trait NormalLaw: Send + Sync + 'static {
    /// Force on i along the normal (positive pushes apart), N; `approach` is the half-kicked
    /// relative velocity along the normal (negative while closing in), `predicted` what the
    /// rest of the step's start acceleration adds to it by the point (`h/2 a_n . n`), `h` the
    /// step.
    fn force(law: &HertzTsuji, c: &Contact, approach: f64, predicted: f64, h: f64) -> f64;
}

/// A tangential force law.
pub trait TangentialLaw {
    /// Tangential force on i, N, for the normal load `normal_force` (>= 0) and the tangential
    /// slip `tangential_velocity`; advances the contact's spring `shear` over the step `h`.
    fn force(
        &self,
        c: &Contact,
        normal_force: f64,
        tangential_velocity: &Vec3,
        shear: &mut Vec3,
        h: f64,
    ) -> Vec3;
}

/// Every law's parameters for a contact of two materials, computed once at start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairLaw {
    pub normal: HertzTsuji,
    pub tangential: MindlinCoulomb,
    pub cohesion: CohesionEnergy,
    pub rolling: RollingFriction,
}

impl PairLaw {
    pub fn new(a: &Material, b: &Material, interaction: &Interaction) -> Self {
        let compliance =
            |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
        let shear_compliance = |m: &Material| {
            2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus
        };
        let alpha = hertz::damping_from_restitution(interaction.restitution);
        Self {
            normal: HertzTsuji {
                e_star: 1.0 / (compliance(a) + compliance(b)),
                alpha,
            },
            tangential: MindlinCoulomb {
                g_star: 1.0 / (shear_compliance(a) + shear_compliance(b)),
                alpha,
                friction: interaction.friction,
            },
            cohesion: CohesionEnergy {
                chi: interaction.cohesion_energy_density,
            },
            rolling: RollingFriction {
                mu_r: interaction.rolling_friction,
            },
        }
    }
}

/// The geometry and kinematics of one contact, seen from body i.
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// Unit normal from j (or the wall) towards i.
    pub normal: Vec3,
    /// Overlap delta > 0, m.
    pub overlap: f64,
    /// R* = r_i r_j / (r_i + r_j) (r_i for a wall), m.
    pub radius: f64,
    /// m* = m_i m_j / (m_i + m_j) (m_i for a wall), kg.
    pub mass: f64,
    /// Velocity of i's surface relative to j's at the contact point, m/s.
    pub velocity: Vec3,
    /// omega_i - omega_j (omega_i for a wall), rad/s: read by the rolling law only.
    pub spin: Vec3,
    /// Overlap area for cohesion, m^2 (0 when the scene has no cohesion).
    pub area: f64,
}

/// What one contact exerts on i (j gets the opposite).
#[derive(Clone, Copy, Debug)]
pub struct ContactForce {
    /// Total force, N.
    pub force: Vec3,
    /// Its tangential part, N, for the torques `-(n x F_t) arm`.
    pub tangential: Vec3,
    /// The rolling-resistance torque, N m (`None` without a rolling law).
    pub rolling: Option<Vec3>,
}

/// Force on i of one contact with Hertz-Tsuji, combining the scene's optional laws; `shear` is
/// the contact's tangential spring, updated over the step `h`.
#[inline(always)]
pub fn force<C: Cohesion, R: Rolling>(
    law: &PairLaw,
    c: &Contact,
    shear: &mut Vec3,
    h: f64,
) -> ContactForce {
    force_with::<hertz::Tsuji, C, R>(law, c, 0.0, shear, h)
}

/// The same with the normal law `N`; the normal law sees the normal velocity predicted at
/// the point, `c.velocity . n + predicted` (`predicted` = `h/2` times the normal part of the
/// relative acceleration at the step's start: second order in the dashpot).
#[inline(always)]
pub fn force_with<N: NormalLaw, C: Cohesion, R: Rolling>(
    law: &PairLaw,
    c: &Contact,
    predicted: f64,
    shear: &mut Vec3,
    h: f64,
) -> ContactForce {
    let approach = c.velocity.dot(&c.normal);
    let normal_force = N::force(&law.normal, c, approach, predicted, h);
    if c.overlap <= 0.0 {
        // A step whose window reaches into a contact from outside: the dashpot's share only.
        return ContactForce {
            force: c.normal * normal_force,
            tangential: Vec3::zeros(),
            rolling: R::torque(&law.rolling, 0.0, c.radius, &c.normal, &c.spin),
        };
    }
    let load = normal_force.max(0.0);
    let tangential_velocity = c.velocity - c.normal * approach;
    let tangential = law
        .tangential
        .force(c, load, &tangential_velocity, shear, h);
    let normal_total = normal_force - C::pull(&law.cohesion, c.area);
    ContactForce {
        force: c.normal * normal_total + tangential,
        tangential,
        rolling: R::torque(&law.rolling, load, c.radius, &c.normal, &c.spin),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    //! Head-on collisions integrated as the scene does (velocity Verlet with half kicks, the
    //! force evaluated after the drift with the half-kicked velocity), through [`force`].

    use super::cohesion::{NoCohesion, WithCohesion};
    use super::impact::effective;
    pub(crate) use super::impact::{collide, Body, Impact};
    use super::rolling::NoRolling;
    use super::*;

    /// [`force`] without cohesion or rolling resistance: (force, tangential part).
    pub(crate) fn dry(law: &PairLaw, c: &Contact, shear: &mut Vec3, h: f64) -> (Vec3, Vec3) {
        let f = force::<NoCohesion, NoRolling>(law, c, shear, h);
        assert!(f.rolling.is_none());
        (f.force, f.tangential)
    }

    /// [`force`] with cohesion, without rolling resistance: (force, tangential part).
    pub(crate) fn cohesive(law: &PairLaw, c: &Contact, shear: &mut Vec3, h: f64) -> (Vec3, Vec3) {
        let f = force::<WithCohesion, NoRolling>(law, c, shear, h);
        (f.force, f.tangential)
    }

    pub(crate) const SOFT: Material = Material {
        density: 2000.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };
    pub(crate) const GLASS: Material = Material {
        density: 2500.0,
        youngs_modulus: 70e9,
        poisson_ratio: 0.22,
    };
    pub(crate) const TEFLON: Material = Material {
        density: 2150.0,
        youngs_modulus: 0.5e9,
        poisson_ratio: 0.46,
    };

    pub(crate) fn interaction(restitution: f64, friction: f64) -> Interaction {
        Interaction {
            restitution,
            friction,
            cohesion_energy_density: 0.0,
            rolling_friction: 0.0,
        }
    }

    /// The three kinds of contact of the tests: (name, law for `e`, i, j).
    pub(crate) fn cases(e: f64) -> Vec<(&'static str, PairLaw, Body, Option<Body>)> {
        let dry = interaction(e, 0.0);
        vec![
            (
                "equal soft spheres 1 mm",
                PairLaw::new(&SOFT, &SOFT, &dry),
                Body::new(&SOFT, 1e-3),
                Some(Body::new(&SOFT, 1e-3)),
            ),
            (
                "glass 6 mm on teflon 2 mm",
                PairLaw::new(&GLASS, &TEFLON, &dry),
                Body::new(&GLASS, 6e-3),
                Some(Body::new(&TEFLON, 2e-3)),
            ),
            (
                "teflon 6 mm on a glass wall",
                PairLaw::new(&TEFLON, &GLASS, &dry),
                Body::new(&TEFLON, 6e-3),
                None,
            ),
        ]
    }

    pub(crate) fn contact_time(law: &PairLaw, i: Body, j: Option<Body>, v_in: f64) -> f64 {
        let (radius, mass) = effective(i, j);
        hertz::contact_time(law.normal.e_star, radius, mass, v_in)
    }

    const SPEEDS: [f64; 4] = [0.01, 0.1, 1.0, 5.0];

    #[test]
    fn effective_moduli_of_one_and_of_two_materials() {
        // One material: OpenFOAM's Estar = E / (2 (1 - nu^2)), Gstar = G / (2 (2 - nu)).
        let law = PairLaw::new(&SOFT, &SOFT, &interaction(0.5, 0.3));
        let (e, nu) = (SOFT.youngs_modulus, SOFT.poisson_ratio);
        let g = e / (2.0 * (1.0 + nu));
        assert!((law.normal.e_star / (e / (2.0 * (1.0 - nu * nu))) - 1.0).abs() < 1e-14);
        assert!((law.tangential.g_star / (g / (2.0 * (2.0 - nu))) - 1.0).abs() < 1e-14);
        assert_eq!(law.tangential.friction, 0.3);
        assert_eq!(law.normal.alpha, hertz::damping_from_restitution(0.5));
        assert_eq!(law.tangential.alpha, law.normal.alpha);
        // Two materials, by hand (glass 70 GPa / 0.22, teflon 0.5 GPa / 0.46).
        let law = PairLaw::new(&GLASS, &TEFLON, &interaction(0.5, 0.3));
        let e_star = 1.0 / ((1.0 - 0.22 * 0.22) / 70e9 + (1.0 - 0.46 * 0.46) / 0.5e9);
        let g_star = 1.0 / (2.0 * 1.78 * 1.22 / 70e9 + 2.0 * 1.54 * 1.46 / 0.5e9);
        assert!((law.normal.e_star / e_star - 1.0).abs() < 1e-14);
        assert!((law.tangential.g_star / g_star - 1.0).abs() < 1e-14);
        assert_eq!(law, PairLaw::new(&TEFLON, &GLASS, &interaction(0.5, 0.3)));
    }

    /// The largest relative restitution error over 8 entry phases, for every case and speed,
    /// at `n` steps a contact; asserts that the discrete collision does not depend on the
    /// speed or pair (h scaled with t_contact(v)).
    fn restitution_error(e: f64, n: f64) -> f64 {
        let mut worst: f64 = 0.0;
        for b in 0..8 {
            let mut measured = Vec::new();
            for (name, law, i, j) in cases(e) {
                for v_in in SPEEDS {
                    let h = contact_time(&law, i, j, v_in) / n;
                    let impact = collide(&law, i, j, v_in, h, b as f64 / 8.0);
                    worst = worst.max((impact.restitution - e).abs() / e);
                    assert!(impact.restitution > 0.0, "{name}, e = {e}: {impact:?}");
                    measured.push(impact.restitution);
                }
            }
            // Hertz with Tsuji damping (delta^1/4), h scaled with t_contact(v): the discrete
            // collision is the same in every case up to round-off. A dashpot of another
            // exponent, or a v-dependence in contact_time that is not Hertz's, breaks this.
            let spread = measured
                .iter()
                .fold(0.0f64, |s, m| s.max((m - measured[0]).abs()));
            assert!(
                spread < 1e-9,
                "e = {e}: restitution depends on speed or pair, {measured:?}"
            );
        }
        worst
    }

    #[test]
    fn restitution_is_recovered_at_every_speed_pair_and_entry_phase() {
        // h = t_contact(v) / 60 (the default), 8 entry phases. Measured (largest over phases,
        // speeds and pairs): e = 0.05 3.1e-4, 0.1 1.2e-4, 0.3 5.0e-5, 0.5 5.4e-5, 0.8 3.2e-5,
        // 0.95 1.1e-5, 1.0 2.8e-5 (before the dashpot's implicit velocity and step mean, issue
        // 12: 4.7 % at 0.1, 0.7 % at 0.5).
        println!("   e   worst relative error at 60 steps a contact");
        for (e, bound) in [
            (0.05, 8e-4),
            (0.1, 3e-4),
            (0.3, 1.5e-4),
            (0.5, 1.5e-4),
            (0.8, 1e-4),
            (0.95, 3e-5),
            (1.0, 6e-5),
        ] {
            let worst = restitution_error(e, 60.0);
            println!("{e:5.2} {worst:10.2e}");
            assert!(worst < bound, "e = {e}: {worst}");
        }
    }

    #[test]
    fn damped_restitution_converges_at_second_order() {
        // Largest error over 8 entry phases (speeds and pairs) at 15...480 steps a contact:
        // the table of README's convergence plot (`cargo test --release --lib converges --
        // --nocapture`).
        let steps = [15.0, 30.0, 60.0, 120.0, 240.0, 480.0];
        println!(
            "    N  {}",
            [0.05, 0.1, 0.3, 0.5, 0.8, 0.95]
                .map(|e| format!("e={e:<8}"))
                .join(" ")
        );
        let mut rows = vec![Vec::new(); steps.len()];
        let mut orders = Vec::new();
        for e in [0.05, 0.1, 0.3, 0.5, 0.8, 0.95] {
            let errors: Vec<f64> = steps.iter().map(|&n| restitution_error(e, n)).collect();
            for (row, err) in rows.iter_mut().zip(&errors) {
                row.push(*err);
            }
            orders.push((e, fitted_order(&steps[1..5], &errors[1..5])));
        }
        for (n, row) in steps.iter().zip(&rows) {
            println!(
                "{n:5} {}",
                row.iter()
                    .map(|v| format!("{v:10.3e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        println!("least-squares orders (N 30-240): {orders:?}");
        for (e, order) in orders {
            assert!((1.8..=2.8).contains(&order), "e = {e}: order {order}");
        }
    }

    /// Least-squares slope of -log(y) against log(x).
    fn fitted_order(x: &[f64], y: &[f64]) -> f64 {
        let n = x.len() as f64;
        let (lx, ly): (Vec<f64>, Vec<f64>) = (
            x.iter().map(|v| v.log2()).collect(),
            y.iter().map(|v| v.log2()).collect(),
        );
        let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
        let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
        let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
        -sxy / sxx
    }

    #[test]
    fn energy_error_falls_at_the_integrators_order() {
        // e = 1, mu = 0, h = t_contact / N. Velocity Verlet is second order: the energy error
        // during the contact falls as h^2. After separation the h^2 term of its shadow
        // energy vanishes with the force, and what is left comes from the contact's ends,
        // where the Hertz force is not smooth (V'' ~ delta^1/2): h^2.5, with a factor that
        // depends on where the ends fall between steps. One collision's pairwise order
        // therefore wanders (it is printed); the RMS over where the ends fall is asserted.
        let (law, i, j) = (
            PairLaw::new(&SOFT, &SOFT, &interaction(1.0, 0.0)),
            Body::new(&SOFT, 1e-3),
            Some(Body::new(&SOFT, 1e-3)),
        );
        let v_in = 1.0;
        let t_c = contact_time(&law, i, j, v_in);
        let steps = [10.0, 20.0, 40.0, 80.0, 160.0];
        // 8 x 8 collisions a row: N + a/8 steps per t_contact (the exit's place between
        // steps) and the entry b/8 of a step after a step; RMS of the errors.
        let (mut single, mut after, mut during) = (Vec::new(), Vec::new(), Vec::new());
        for n in steps {
            let mut impacts = Vec::new();
            for a in 0..8 {
                for b in 0..8 {
                    let h = t_c / (n + a as f64 / 8.0);
                    impacts.push(collide(&law, i, j, v_in, h, b as f64 / 8.0));
                }
            }
            let rms = |e: &dyn Fn(&Impact) -> f64| {
                (impacts.iter().map(|c| e(c) * e(c)).sum::<f64>() / impacts.len() as f64).sqrt()
            };
            single.push((impacts[0].energy_ratio - 1.0).abs());
            after.push(rms(&|c| c.energy_ratio - 1.0));
            during.push(rms(&|c| c.energy_drift));
        }
        let order = |e: &[f64], k: usize| (e[k - 1] / e[k]).log2();
        println!("    N | after separation: one collision  order | RMS of 64  order | during contact (RMS)  order");
        for k in 0..steps.len() {
            let o = |e: &[f64]| {
                if k == 0 {
                    String::new()
                } else {
                    format!("{:6.2}", order(e, k))
                }
            };
            println!(
                "{:5} | {:28.3e} {:>6} | {:10.3e} {:>6} | {:20.3e} {:>6}",
                steps[k],
                single[k],
                o(&single),
                after[k],
                o(&after),
                during[k],
                o(&during)
            );
        }
        let fits = [
            fitted_order(&steps, &single),
            fitted_order(&steps[1..], &after[1..]),
            fitted_order(&steps[1..], &during[1..]),
        ];
        println!(
            "least-squares orders: one collision {:.3}, RMS after separation (N >= 20) {:.3}, during contact (N >= 20) {:.3}",
            fits[0], fits[1], fits[2]
        );
        for (k, n) in steps.iter().enumerate().skip(1) {
            let (a, d) = (order(&after, k), order(&during, k));
            assert!((2.3..=2.7).contains(&a), "after separation, N = {n}: {a}");
            assert!((1.9..=2.1).contains(&d), "during contact, N = {n}: {d}");
        }
        assert!((2.3..=2.7).contains(&fits[1]) && (1.9..=2.1).contains(&fits[2]));
        assert!(single[4] < 1e-5 && after[4] < 1e-5, "{single:?} {after:?}");
    }

    #[test]
    fn measured_duration_and_overlap_of_an_elastic_impact() {
        // Undamped Hertz: duration 2.868 (m*^2/(R* E*^2 v))^(1/5) (contact_time uses 2.87) and
        // largest overlap (5 m* v^2 / (4 k))^(2/5).
        let mut worst: f64 = 0.0;
        for (name, law, i, j) in cases(1.0) {
            for v_in in SPEEDS {
                let t_c = contact_time(&law, i, j, v_in);
                let impact = collide(&law, i, j, v_in, t_c / 400.0, 0.0);
                let (radius, mass) = effective(i, j);
                let k = hertz::stiffness(law.normal.e_star, radius);
                let overlap = (1.25 * mass * v_in * v_in / k).powf(0.4);
                let duration_error = impact.duration / t_c - 1.0;
                assert!(
                    duration_error.abs() < 1e-3,
                    "{name}, v = {v_in}: {impact:?}, t_c {t_c}"
                );
                assert!(
                    (impact.max_overlap / overlap - 1.0).abs() < 1e-4,
                    "{name}, v = {v_in}: {impact:?}, delta_max {overlap}"
                );
                worst = worst.max(duration_error.abs());
            }
        }
        println!("measured duration against contact_time: worst {worst:.2e}");
    }
}
