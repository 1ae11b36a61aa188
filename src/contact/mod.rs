//! Contact laws between two spheres, or a sphere and a wall (references.md section 7).
//!
//! One law a file, combined in the scene's pair loop:
//! - [`hertz`]: Hertz normal force with Tsuji damping, calibrated from the restitution;
//! - [`tangential`]: Mindlin spring with history and the Coulomb limit;
//! - [`cohesion`]: the seed's eq. 6, `F = chi * A_overlap`, compiled in only when used.

pub mod cohesion;
pub mod hertz;
pub mod tangential;

use crate::Vec3;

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
}

/// Everything a contact of two materials needs, computed once at start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairLaw {
    /// Effective Young's modulus E*, Pa: 1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b.
    pub e_star: f64,
    /// Effective shear modulus G*, Pa: 1/G* = 2(2-nu_a)(1+nu_a)/E_a + 2(2-nu_b)(1+nu_b)/E_b.
    pub g_star: f64,
    /// Tsuji damping coefficient alpha, from the restitution ([`hertz::damping_from_restitution`]).
    pub alpha: f64,
    pub friction: f64,
    /// J/m^3
    pub cohesion: f64,
}

impl PairLaw {
    pub fn new(a: &Material, b: &Material, interaction: &Interaction) -> Self {
        let compliance =
            |m: &Material| (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
        let shear_compliance = |m: &Material| {
            2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus
        };
        Self {
            e_star: 1.0 / (compliance(a) + compliance(b)),
            g_star: 1.0 / (shear_compliance(a) + shear_compliance(b)),
            alpha: hertz::damping_from_restitution(interaction.restitution),
            friction: interaction.friction,
            cohesion: interaction.cohesion_energy_density,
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
    /// Overlap area for cohesion, m^2 (0 when the scene has no cohesion).
    pub area: f64,
}

/// Force on i of one contact (j gets the opposite); `tangential` is its tangential part, for
/// the torques. `shear` is the contact's tangential spring, updated over the step `h`.
#[inline(always)]
pub fn force<C: cohesion::Cohesion>(
    law: &PairLaw,
    c: &Contact,
    shear: &mut Vec3,
    h: f64,
) -> (Vec3, Vec3) {
    let k = hertz::stiffness(law.e_star, c.radius);
    let approach = c.velocity.dot(&c.normal);
    let normal_force = hertz::normal_force(k, law.alpha, c.mass, c.overlap, approach);
    let tangential_velocity = c.velocity - c.normal * approach;
    let tangential = tangential::force(
        law,
        c,
        normal_force.max(0.0),
        &tangential_velocity,
        shear,
        h,
    );
    let mut normal_total = normal_force;
    if C::ACTIVE {
        normal_total -= law.cohesion * c.area;
    }
    (c.normal * normal_total + tangential, tangential)
}
