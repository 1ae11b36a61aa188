//! The fluid seen by the particles, and the particles seen by the fluid (seed eq. 3;
//! design.md 4.2, 4.4): per-cell solid volume -> voidage, exchange coefficient and momentum.

use crate::drag::{DragLaw, Fluid};
use crate::integrate::kick;
use crate::particles::{retain_flagged, Particles};
use crate::settings::{Coupling, Formulation};
use crate::Vec3;
use std::f64::consts::PI;
use std::marker::PhantomData;

pub mod oseen;

/// Fluid values at each particle, held over one fluid step.
#[derive(Clone, Debug, Default)]
pub struct FluidAtParticles {
    pub u: Vec<Vec3>,
    pub half_vorticity: Vec<Vec3>,
    pub grad_p: Vec<Vec3>,
    pub voidage: Vec<f64>,
    /// voidage^-2.65 (Wen & Yu), once per step rather than once per sub-step.
    pub voidage_pow: Vec<f64>,
    /// Radius R_i of the kernel the particle's volume and force are spread over (m; the
    /// host cell's size without a kernel), with undisturbedVelocity.
    pub kernel_radius: Vec<f64>,
    /// Size dx_i of the host cell (m), with undisturbedVelocity.
    pub cell_size: Vec<f64>,
    /// With undisturbedVelocity: each particle's own disturbance of the fluid it sees,
    /// u_self (m/s), kept from step to step; `u` is then the undisturbed velocity
    /// `u_seen - u_self` and the fluid receives `K (v + u_self)` as K Up.
    pub disturbance: Vec<Vec3>,
}

/// The fluid at each particle for one step, as the solver hands it over (empty slices when
/// the scene is not coupled, or for what the scene does not use).
#[derive(Clone, Copy, Debug, Default)]
pub struct FluidSample<'a> {
    /// Fluid velocity, m/s.
    pub velocity: &'a [Vec3],
    /// curl(u) / 2, rad/s (needed with fluidTorque).
    pub half_vorticity: &'a [Vec3],
    /// Kinematic pressure gradient grad(p / rho_f), m/s^2 (needed with pressureGradientForce).
    pub pressure_gradient: &'a [Vec3],
    /// Fluid volume fraction eps of the particle's cell (its kernel average with a kernel).
    pub voidage: &'a [f64],
    /// Kernel radius R_i per particle, m (needed with undisturbedVelocity).
    pub kernel_radius: &'a [f64],
    /// Host cell size dx_i per particle, m (needed with undisturbedVelocity).
    pub cell_size: &'a [f64],
}

/// Each particle's share of its cells (voidageKernel): particle `i` puts the fraction
/// `weights[k]` of its volume and exchange into `cells[k]` for `k` in
/// `offsets[i]..offsets[i + 1]`; the weights of a particle sum to 1.
#[derive(Clone, Copy, Debug)]
pub struct Spread<'a> {
    pub offsets: &'a [u32],
    pub cells: &'a [i32],
    pub weights: &'a [f64],
}

/// The per-cell fields the fluid gets back (`exchange`), over the solver's own storage.
#[derive(Debug)]
pub struct CellFields<'a> {
    /// m^3
    pub volumes: &'a [f64],
    /// eps, clipped below at minVoidage.
    pub voidage: &'a mut [f64],
    /// K / rho_f, 1/s.
    pub exchange_coefficient: &'a mut [f64],
    /// K Up / rho_f, m/s^2.
    pub exchange_momentum: &'a mut [Vec3],
    /// The particles' cells and weights with a kernel; `None`: each particle in its own cell.
    pub spread: Option<Spread<'a>>,
}

/// Esmaily & Horwitz's self-induced velocity as a fraction of the slip,
/// `lambda = u_self / (v - u_und)`, for a sphere of diameter `d` whose force is spread
/// over a Wendland C2 kernel of radius `r` on cells of size `dx`, at the particle Reynolds
/// number `re` of the undisturbed slip.
///
/// The Stokes limit is the kernel average of the regularised Stokeslet,
/// `u_self = F / (3 pi^2 mu) int_0^inf |k^(q)|^2 dq` with `F = 3 pi mu d slip`:
/// `lambda_0 = C_W d / r` with `C_W = 768 / 715` for the Wendland C2 kernel (derived here;
/// checked against quadrature in the tests; a Gaussian of width sigma gives Maxey &
/// Patel's `d / (2 sqrt(pi) sigma)`). Inertia screens the disturbance: the same average of
/// the regularised Oseenlet, [`oseen::oseen_factor`], at the kernel Reynolds number
/// `x = Re_R / f(Re)` (`Re_R = re r / d`; the drag's `f(Re) = 1 + 0.15 Re^0.687` is fitted).
/// The near wake of Re >~ 10 holds its momentum longer than Oseen's linear wake:
/// `w = 1 / (1 + Re / RE_WAKE)`. The mesh, `a`, two factors:
/// - a kernel the mesh does not resolve (`dx > r / 2`, kernelCellSizes < 2) is seen a
///   little wider than it is: `1 + A (2 dx / r - 1)`;
/// - cells finer than `D = 4` particle diameters keep more of the disturbance where the
///   kernel is about an Oseen length wide (viscosity and inertia both at work: the weight
///   `(oseen (1 - oseen))^2`, 0.056 at Re 1 and below 0.005 at Re 0.1 and 100 with
///   R = 4 d): `1 + M (oseen(x) (1 - oseen(x)))^2 (1 - dx / D d)` for `dx < D d`. D is
///   the particle's scale, not the kernel's: with `kernelDiameters 6` a D of 6 d left
///   Re 1 -0.24 % at dx = 4 d and -0.21 % at 2 d, against -0.055 and -0.060 % with
///   D = 4 (cases/settlingSphere README) (with the former
///   `1 + 0.15 (1 - oseen) (3/4 - dx / r)`, set on runs that had not settled, the settled
///   error at Re 1 was +0.53 % at dx = 2 d and +0.63 % at d).
///
/// `lambda = lambda_0 a oseen(x) w`; A, M and RE_WAKE are set on the rows of
/// cases/settlingSphere/cellSize. On a 2D mesh of depth `depth` (> 0) the fluid sees a
/// line force over a planar kernel: `lambda = (d / depth) planar_oseen(x) (1 + E) (1 + T) a w`,
/// `E = (P_d d + P_dx dx) / r (1 - exp(-(x / X_E)^n)) / (1 + (Re / RE_P)^2)`
/// ([`oseen::planar_oseen`]),
/// `T = G (d / depth - 1/4)^p' e^q / (1 + (Re / RE_P)^2)`, `e` the excess's grow-in and
/// `p' = p_0 + (p - p_0) e`, without the fine-mesh factor (in 2D
/// finer cells at a set kernel keep slightly less, not more: Re 1, depth 4 d, R = 4 d,
/// +1.50 % at dx = 2 d to +0.28 % at d / 2 with the 3D factor). The resolved 2D fluid
/// keeps 9-13 % more than the line force's model at r = 4 d, and more on coarser cells
/// (fitted on the settled Re 1 runs of depth 4 d, dx = 2 d ... d / 2). The excess is the
/// viscous regime's: it fades with RE_P = 10 (at Re 100 the full excess left
/// the sphere of depth dx up to 0.85 % slow, against 0.52 % without), and it grows in with
/// x (at Re 0.1, where the Oseen length is longer than the kernel, the runs of depth 4 d
/// wanted about 0.07 of it at R = 4 d and 8 d alike, not the 1/r of Re 1). E was set at
/// d / depth = 1/4; a thicker particle keeps more than the linear model's d / depth (T:
/// at Re 1, lambda 9.4 % above it at d / depth = 1/2 and 40 % at 1, where the sphere is as
/// thick as the mesh), the disturbance being no longer small against the slip. T fades
/// and grows in as E does (at Re 100, T at its Re 1 value left dx = d 1.8 % slow; at
/// Re 0.1, dx = 2 d of depth dx, T in full left the sphere -3.98 % slow, grown in -0.48 %).
/// A particle thicker than the mesh counts as on a mesh of depth d ([`fluid_share`]).
pub fn self_induced_fraction(d: f64, r: f64, dx: f64, re: f64, depth: f64) -> f64 {
    const C_W: f64 = 768.0 / 715.0;
    // A particle thicker than the mesh stands for depth / d of a sphere (cell_fields): the
    // fluid sees a row of touching spheres, as on a mesh of depth d
    let depth = if depth > 0.0 { depth.max(d) } else { 0.0 };
    let x = kernel_reynolds(d, r, re);
    let coarse = 1.0 + SELF_INDUCED_COARSE * (2.0 * dx / r - 1.0).clamp(0.0, 1.0);
    let wake = 1.0 / (1.0 + re / SELF_INDUCED_WAKE_RE);
    let stokes_oseen = if depth > 0.0 {
        let (x_e, n_e) = SELF_INDUCED_PLANAR_X;
        let grown = -(-(x / x_e).powf(n_e)).exp_m1();
        let viscous = 1.0 / (1.0 + (re / SELF_INDUCED_PLANAR_RE).powi(2));
        let excess = (SELF_INDUCED_PLANAR.0 * d + SELF_INDUCED_PLANAR.1 * dx) / r * grown;
        let (g, p) = SELF_INDUCED_THICK;
        let (q, p_0) = SELF_INDUCED_THICK_GROWN;
        let thick = g
            * (d / depth - SELF_INDUCED_PLANAR_SET_AT)
                .max(0.0)
                .powf(p_0 + (p - p_0) * grown)
            * grown.powf(q);
        d / depth * oseen::planar_oseen(x) * (1.0 + excess * viscous) * (1.0 + thick * viscous)
    } else {
        let oseen = oseen::oseen_factor(x);
        let fine = 1.0
            + SELF_INDUCED_FINE
                * (oseen * (1.0 - oseen)).powi(2)
                * (1.0 - dx / (SELF_INDUCED_FINE_CELLS * d)).max(0.0);
        C_W * d / r * oseen * fine
    };
    // Above SELF_INDUCED_MAX only in 2D and where inertia screens the disturbance within
    // a few kernel radii (x >= 0.3): with a longer Oseen length it reaches the domain's
    // walls, which the unbounded model does not see
    let cap = if depth > 0.0 {
        let (lo, hi) = SELF_INDUCED_PLANAR_CAP_X;
        SELF_INDUCED_MAX
            + (SELF_INDUCED_MAX_PLANAR - SELF_INDUCED_MAX) * ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        SELF_INDUCED_MAX
    };
    (stokes_oseen * coarse * wake).min(cap)
}

/// The kernel Reynolds number x of [`self_induced_fraction`], `Re_R / f(Re)`.
fn kernel_reynolds(d: f64, r: f64, re: f64) -> f64 {
    re * r / d / (1.0 + 0.15 * re.powf(0.687))
}

/// In 2D, the part of the slip across the particle's established disturbance (the
/// direction of u_self, the stream its wake was set up in) is seen with this fraction of
/// [`self_induced_fraction`]: the planar Oseen tensor's average across the stream over its
/// average along it ([`oseen::planar_oseen_transverse`]; 0.69 at x = 0.39, 0.36 at 3.5,
/// 0.17 at 10), so lambda > 1 along the stream does not make the model's sideways drag
/// negative. It was not what made a sphere twice the mesh's depth wander at Re 1 on the
/// widened kernel of 12 d (before [`fluid_share`]): its offset doubled every 0.25 s
/// without it (lambda 1.82 across) and every 0.23 s with it (0.34 across), from 1e-6 d at
/// 0.5 s to a diameter by 5 s: most likely the resolved planar flow's own instability (the
/// fluid in the kernel moved at about twice the slip over 24 d, a Reynolds number of ~50).
pub fn self_induced_across(d: f64, r: f64, re: f64) -> f64 {
    let x = kernel_reynolds(d, r, re);
    oseen::planar_oseen_transverse(x) / oseen::planar_oseen(x)
}

/// A of [`self_induced_fraction`]: the excess of an unresolved kernel (dx = r).
pub const SELF_INDUCED_COARSE: f64 = 0.1;
/// M of [`self_induced_fraction`]: what cells of 4 d lose over ever finer ones, at the
/// weight's peak (fitted on the settled runs of cases/settlingSphere/cellSize, 3D, Re 1).
pub const SELF_INDUCED_FINE: f64 = 1.65;
/// D of [`self_induced_fraction`]: the cell size, in particle diameters, below which the
/// fine-mesh factor acts (whatever kernelDiameters is).
pub const SELF_INDUCED_FINE_CELLS: f64 = 4.0;
/// (P_d, P_dx) of [`self_induced_fraction`]: what the planar (2D) model lacks, times r,
/// per particle diameter and per cell size.
pub const SELF_INDUCED_PLANAR: (f64, f64) = (0.33, 0.085);
/// (G, p) of [`self_induced_fraction`]: what a particle thicker than a quarter of the 2D
/// mesh's depth keeps beyond the line force's linear model, `G (d / depth - 1/4)^p`
/// (fitted on the settled Re 1 runs of depth dx at d / depth = 1/2 and 1).
pub const SELF_INDUCED_THICK: (f64, f64) = (0.59, 1.35);
/// (q, p_0): the thick factor grows in with x as the excess's grow-in to the power q, and
/// its power of `d / depth - 1/4` runs from p_0 (x -> 0) to p (grown in): at Re 0.1 of
/// depth dx (x = 0.39, grown in to 0.56) the settled runs wanted T = 0.044, 0.077 and
/// about 0.147 at d / depth = 1/2, 2/3 and 1, a power of 1.10 there, flatter than Re 1's
/// 1.35 (with q = 1.45 and p alone: +0.43, -0.17 and about -3.6 %; the error answering
/// lambda with slopes of 0.71, 0.62 and about 0.55 per unit there).
pub const SELF_INDUCED_THICK_GROWN: (f64, f64) = (1.85, 0.79);
/// The particle diameter over the 2D mesh's depth that the planar excess was set at
/// (depth 4 d): the thick factor is 0 up to it.
pub const SELF_INDUCED_PLANAR_SET_AT: f64 = 0.25;
/// (X_E, n) of [`self_induced_fraction`]: the planar excess grows in with the kernel
/// Reynolds number as `1 - exp(-(x / X_E)^n)` (at Re 0.1 the settled runs of depth 4 d
/// wanted 56 % of E at R = 4 d, x = 0.39, and 92 % at R = 8 d, x = 0.78: Oseen's screening
/// within the kernel is what the line force's model misses; at Re 1, x >= 3.5, it is 1).
pub const SELF_INDUCED_PLANAR_X: (f64, f64) = (0.438, 1.62);
/// The particle Reynolds number at which the planar excess and the thick factor halve.
pub const SELF_INDUCED_PLANAR_RE: f64 = 10.0;
/// RE_WAKE of [`self_induced_fraction`]: the particle Reynolds number at which the near
/// wake halves the Oseen disturbance.
pub const SELF_INDUCED_WAKE_RE: f64 = 200.0;
/// The correction fades out between these particle voidages (dense beds keep their own
/// closures: below 0.8 ErgunWenYu is Ergun's, a bed's drag and not an isolated sphere's).
pub const UNDISTURBED_VOIDAGE: (f64, f64) = (0.7, 0.8);
/// The largest fraction corrected in 3D (the slip is enlarged by at most 1 / (1 - 0.8)).
pub const SELF_INDUCED_MAX: f64 = 0.8;
/// The largest fraction corrected in 2D where the kernel Reynolds number x is 0.3 or more
/// (SELF_INDUCED_MAX below x = 0.1, linear between: SELF_INDUCED_PLANAR_CAP_X): a sphere
/// as thick as the mesh's depth needs lambda 1.36 at Re 1 (x = 3.5 with R = 4 d), one a
/// third thicker 2.13, and at Re 0.1 (x = 0.39) about 2.8. Above 1 the seen slip is
/// reversed, so the model must be right to (lambda - 1) / lambda: at the seed's Re ~ 1e-3,
/// whose Oseen length is longer than its domain, a cap of 1.4 sent case 3A's particles up
/// and out of the top, and a sphere twice the depth (lambda 4.3 at Re 1) does not settle
/// (held at 3.0: +28.4 %, wandering 0.32 d sideways; at 2.2: +48.4 %; cases/settlingSphere
/// README).
pub const SELF_INDUCED_MAX_PLANAR: f64 = 3.0;
/// How many times slower than `R^2 / (nu (1 + Re_R))` u_self relaxes in 2D: the resolved
/// planar fluid builds its disturbance more slowly (a line force's grows as ln t), and a
/// u_self that runs ahead of it does not settle once lambda > 1 (Re 1, a sphere a third
/// thicker than the mesh, lambda 2.13: +41.4 % at 1, +1.58 % at 4, +1.31 % at 16).
pub const SELF_INDUCED_PLANAR_SLOW: f64 = 8.0;
/// The kernel Reynolds numbers between which the 2D cap rises from SELF_INDUCED_MAX to
/// SELF_INDUCED_MAX_PLANAR: Re 0.1 with R = 4 d (x = 0.39) wants lambda 1.9 on a mesh of
/// depth 2 d / 3; the seed's x ~ 1e-3 keeps the 3D cap.
pub const SELF_INDUCED_PLANAR_CAP_X: (f64, f64) = (0.1, 0.3);
/// In 2D u_self relaxes no faster than over this many Oseen times `nu / slip^2`: a line
/// force's disturbance grows as ln t until the wake screens it, after about an Oseen time,
/// and a u_self that runs ahead of it does not settle (Re 0.1, dx = 1.5 d of depth dx,
/// lambda 1.86: still drifting at +57.9 % with SELF_INDUCED_PLANAR_SLOW alone, 0.9 Oseen
/// times there).
pub const SELF_INDUCED_PLANAR_OSEEN_TIMES: f64 = 6.0;

fn copy_vectors(
    name: &str,
    n: usize,
    values: &[Vec3],
    needed: bool,
    into: &mut Vec<Vec3>,
) -> Result<(), String> {
    into.clear();
    if values.is_empty() && !needed {
        into.resize(n, Vec3::zeros());
        return Ok(());
    }
    if values.len() != n {
        return Err(format!(
            "advance: {name} has {} vectors for {n} particles",
            values.len()
        ));
    }
    into.extend_from_slice(values);
    Ok(())
}

fn copy_scalars(
    name: &str,
    n: usize,
    values: &[f64],
    needed: bool,
    into: &mut Vec<f64>,
) -> Result<(), String> {
    into.clear();
    if values.is_empty() && !needed {
        return Ok(());
    }
    if values.len() != n {
        return Err(format!(
            "advance: {name} has {} values for {n} particles",
            values.len()
        ));
    }
    if let Some(bad) = values.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(format!(
            "advance: {name} {bad} at a particle is not positive"
        ));
    }
    into.extend_from_slice(values);
    Ok(())
}

impl FluidAtParticles {
    /// Takes the fluid fields at the particles for the coming step (checked lengths).
    pub fn set(
        &mut self,
        n: usize,
        c: &Coupling,
        fluid: &FluidSample,
        dt: f64,
        v: &[Vec3],
        d: &[f64],
    ) -> Result<(), String> {
        copy_vectors("fluid velocity", n, fluid.velocity, true, &mut self.u)?;
        copy_vectors(
            "fluid half vorticity",
            n,
            fluid.half_vorticity,
            c.fluid_torque,
            &mut self.half_vorticity,
        )?;
        copy_vectors(
            "pressure gradient",
            n,
            fluid.pressure_gradient,
            c.pressure_gradient_force,
            &mut self.grad_p,
        )?;
        let voidage = fluid.voidage;
        if voidage.len() != n {
            return Err(format!(
                "advance: voidage has {} values for {n} particles",
                voidage.len()
            ));
        }
        if let Some(bad) = voidage.iter().find(|e| !(**e > 0.0 && **e <= 1.0)) {
            return Err(format!(
                "advance: voidage {bad} at a particle is outside (0, 1]"
            ));
        }
        self.voidage.clear();
        self.voidage.extend_from_slice(voidage);
        self.voidage_pow.clear();
        self.voidage_pow
            .extend(voidage.iter().map(|e| e.powf(-2.65)));
        copy_scalars(
            "kernel radius",
            n,
            fluid.kernel_radius,
            c.undisturbed_velocity,
            &mut self.kernel_radius,
        )?;
        copy_scalars(
            "cell size",
            n,
            fluid.cell_size,
            c.undisturbed_velocity,
            &mut self.cell_size,
        )?;
        if c.undisturbed_velocity {
            self.relax_disturbance(c, dt, v, d);
        } else {
            self.disturbance.clear();
        }
        Ok(())
    }

    /// Esmaily & Horwitz's disturbance as an object dragged by the coupling force: each
    /// particle's u_self relaxes towards its steady value `lambda (v - u_und)`
    /// ([`self_induced_fraction`]) over the time the kernel takes to take up momentum,
    /// `tau = R^2 / (nu (1 + Re_R))` (viscous, shortened by inertia), in 2D
    /// SELF_INDUCED_PLANAR_SLOW times that and at least SELF_INDUCED_PLANAR_OSEEN_TIMES
    /// Oseen times `nu / slip^2`, exactly over the step `dt` with the target held.
    /// With the fluid held this converges for any dt as lambda < 1. Above 1 (2D only) it
    /// settles only because the fluid's own disturbance follows the force too, and only
    /// if u_self does not run ahead of it.
    /// Then `u` becomes the undisturbed velocity the drag sees.
    fn relax_disturbance(&mut self, c: &Coupling, dt: f64, v: &[Vec3], d: &[f64]) {
        let n = self.u.len();
        // New particles (injected, appended) start undisturbed
        self.disturbance.resize(n, Vec3::zeros());
        let nu = c.fluid.viscosity / c.fluid.density;
        let (lo, hi) = UNDISTURBED_VOIDAGE;
        let slow = if c.depth > 0.0 {
            SELF_INDUCED_PLANAR_SLOW
        } else {
            1.0
        };
        for i in 0..n {
            let (r, dx) = (self.kernel_radius[i], self.cell_size[i]);
            let slip = v[i] - (self.u[i] - self.disturbance[i]);
            let re = slip.norm() * d[i] / nu;
            let fade = ((self.voidage[i] - lo) / (hi - lo)).clamp(0.0, 1.0);
            let lambda = fade * self_induced_fraction(d[i], r, dx, re, c.depth);
            let mut target = slip * lambda;
            let along = self.disturbance[i].try_normalize(0.0);
            if let (true, Some(along)) = (c.depth > 0.0, along) {
                let across = slip - along * along.dot(&slip);
                target -= across * (lambda * (1.0 - self_induced_across(d[i], r, re)));
            }
            let mut tau = r * r / (nu * (1.0 + re * r / d[i])) * slow;
            if c.depth > 0.0 {
                tau = tau.max(SELF_INDUCED_PLANAR_OSEEN_TIMES * nu / slip.norm_squared());
            }
            let keep = (-dt / tau).exp();
            self.disturbance[i] = target + (self.disturbance[i] - target) * keep;
            self.u[i] -= self.disturbance[i];
        }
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
        filter(&mut self.kernel_radius, keep);
        filter(&mut self.cell_size, keep);
        filter(&mut self.disturbance, keep);
    }

    /// K_i of particle `i` (kg/s) slipping at `slip` through the fluid, with the scene's
    /// drag law and formulation `K`.
    #[inline(always)]
    pub fn coefficient_of<K: ExchangeLaw>(&self, c: &Coupling, i: usize, d: f64, slip: f64) -> f64 {
        K::coefficient(&c.fluid, d, self.voidage[i], self.voidage_pow[i], slip)
    }

    /// The same, choosing the law from `c` (for one-off use; loops use `coefficient_of`).
    pub fn coefficient(&self, c: &Coupling, i: usize, d: f64, slip: f64) -> f64 {
        use crate::drag::{DragModel, ErgunWenYu, SchillerNaumann};
        match (c.drag, c.formulation) {
            (DragModel::SchillerNaumann, Formulation::A) => {
                self.coefficient_of::<Exchange<SchillerNaumann, FormulationA>>(c, i, d, slip)
            }
            (DragModel::SchillerNaumann, Formulation::B) => {
                self.coefficient_of::<Exchange<SchillerNaumann, FormulationB>>(c, i, d, slip)
            }
            (DragModel::ErgunWenYu, Formulation::A) => {
                self.coefficient_of::<Exchange<ErgunWenYu, FormulationA>>(c, i, d, slip)
            }
            (DragModel::ErgunWenYu, Formulation::B) => {
                self.coefficient_of::<Exchange<ErgunWenYu, FormulationB>>(c, i, d, slip)
            }
        }
    }
}

/// How the formulation scales the drag law's `K_i` (design.md 4.1, 4.3).
pub trait FormulationLaw: Send + Sync + 'static {
    fn scale(k: f64, eps: f64) -> f64;
}

/// Formulation A (the seed): `K_i = V_i beta / (1 - eps)`, the drag law's own.
pub struct FormulationA;

/// Formulation B (DPMFoam): `K_i / eps`.
pub struct FormulationB;

impl FormulationLaw for FormulationA {
    #[inline(always)]
    fn scale(k: f64, _eps: f64) -> f64 {
        k
    }
}

impl FormulationLaw for FormulationB {
    #[inline(always)]
    fn scale(k: f64, eps: f64) -> f64 {
        k / eps
    }
}

/// The exchange coefficient `K_i` of a scene: a drag law under a formulation.
pub trait ExchangeLaw: Send + Sync + 'static {
    fn coefficient(fluid: &Fluid, d: f64, eps: f64, eps_pow: f64, slip: f64) -> f64;
}

/// [`ExchangeLaw`] of the drag law `D` in the formulation `F`.
pub struct Exchange<D, F>(PhantomData<(D, F)>);

impl<D: DragLaw, F: FormulationLaw> ExchangeLaw for Exchange<D, F> {
    #[inline(always)]
    fn coefficient(fluid: &Fluid, d: f64, eps: f64, eps_pow: f64, slip: f64) -> f64 {
        F::scale(D::coefficient(fluid, d, eps, eps_pow, slip), eps)
    }
}

/// No fluid: the exchange computes the voidage alone.
pub struct NoExchange;

impl ExchangeLaw for NoExchange {
    #[inline(always)]
    fn coefficient(_: &Fluid, _: f64, _: f64, _: f64, _: f64) -> f64 {
        0.0
    }
}

/// The pressure-gradient force on a particle, as an acceleration.
pub trait PressureForce: Send + Sync + 'static {
    /// Adds to `a` the acceleration of a particle of diameter `d` and mass `mass` under the
    /// kinematic pressure gradient `grad_p` (gravity `g`, fluid density `rho_f`).
    fn add(a: &mut Vec3, grad_p: Vec3, g: Vec3, rho_f: f64, d: f64, mass: f64);
}

/// Buoyancy plus the dynamic pressure gradient, `-V grad(p_real) / m` with
/// `p_real / rho_f = p + g.x` (the fluid's `p` has no gravity).
pub struct Buoyancy;

/// pressureGradientForce off (air, as the seed).
pub struct NoPressureForce;

impl PressureForce for Buoyancy {
    #[inline(always)]
    fn add(a: &mut Vec3, grad_p: Vec3, g: Vec3, rho_f: f64, d: f64, mass: f64) {
        let volume = PI / 6.0 * d * d * d;
        *a -= (grad_p + g) * (rho_f * volume / mass);
    }
}

impl PressureForce for NoPressureForce {
    #[inline(always)]
    fn add(_: &mut Vec3, _: Vec3, _: Vec3, _: f64, _: f64, _: f64) {}
}

/// The fluid's torque on a particle, integrated over a half kick.
pub trait FluidTorque: Send + Sync + 'static {
    /// The angular velocity after a kick `h` from `omega` under the contact angular
    /// acceleration `alpha` (rad/s^2), for a sphere of diameter `d` and inertia `inertia`
    /// in fluid of viscosity `mu` turning at `half_vorticity`.
    fn kick(
        omega: Vec3,
        alpha: Vec3,
        half_vorticity: Vec3,
        mu: f64,
        d: f64,
        inertia: f64,
        h: f64,
    ) -> Vec3;
}

/// Stokes rotational drag `T = pi mu d^3 (curl(u)/2 - omega)`, relaxed exactly (integrate.rs).
pub struct StokesTorque;

/// fluidTorque off: contacts alone turn the particle.
pub struct NoFluidTorque;

impl FluidTorque for StokesTorque {
    #[inline(always)]
    fn kick(omega: Vec3, alpha: Vec3, w: Vec3, mu: f64, d: f64, inertia: f64, h: f64) -> Vec3 {
        let rate = PI * mu * d * d * d / inertia;
        kick(omega, alpha, w, rate, h)
    }
}

impl FluidTorque for NoFluidTorque {
    #[inline(always)]
    fn kick(omega: Vec3, alpha: Vec3, _: Vec3, _: f64, _: f64, _: f64, h: f64) -> Vec3 {
        omega + alpha * h
    }
}

/// Per cell: voidage `1 - Vs / Vcell` (clipped below at `min_voidage`), `K / rho_f` (1/s) and
/// `K Up / rho_f` (m/s^2) with `K = sum K_i / Vcell`, each particle counted in its own cell
/// (`Particles::cell`, set by the solver's locate step). Returns the number of clipped cells.
pub fn cell_fields<K: ExchangeLaw>(
    p: &Particles,
    coupling: Option<&Coupling>,
    fluid: &FluidAtParticles,
    out: CellFields,
) -> Result<usize, String> {
    let CellFields {
        volumes: cell_volumes,
        voidage,
        exchange_coefficient,
        exchange_momentum,
        spread,
    } = out;
    let n_cells = cell_volumes.len();
    if voidage.len() != n_cells
        || exchange_coefficient.len() != n_cells
        || exchange_momentum.len() != n_cells
    {
        return Err(format!(
            "exchange: output fields do not match the {n_cells} cells"
        ));
    }
    voidage.fill(0.0);
    exchange_coefficient.fill(0.0);
    exchange_momentum.fill(Vec3::zeros());
    // Each particle's cells and weights: its own cell with weight 1, or the kernel's.
    let shares = |i: usize| -> (&[i32], &[f64]) {
        match &spread {
            Some(s) => {
                let (a, b) = (s.offsets[i] as usize, s.offsets[i + 1] as usize);
                (&s.cells[a..b], &s.weights[a..b])
            }
            None => (std::slice::from_ref(&p.cell[i]), &[1.0]),
        }
    };
    if let Some(s) = &spread {
        check_spread(s, p.len(), n_cells)?;
    }
    for (i, &cell) in p.cell.iter().enumerate() {
        if cell < 0 || cell as usize >= n_cells {
            return Err(format!(
                "exchange: particle {} is in cell {cell}, not in the mesh",
                p.id[i]
            ));
        }
        let d = p.diameter[i];
        let volume = PI / 6.0 * d * d * d * fluid_share(coupling, d);
        let (cells, weights) = shares(i);
        for (&c, &w) in cells.iter().zip(weights) {
            voidage[c as usize] += w * volume;
        }
    }
    // Before the first step the scene has no fluid values yet: voidage alone.
    if let (Some(c), true) = (coupling, fluid.u.len() == p.len()) {
        for i in 0..p.len() {
            let d = p.diameter[i];
            let k = fluid.coefficient_of::<K>(c, i, d, (fluid.u[i] - p.v[i]).norm())
                * fluid_share(Some(c), d);
            // The particle feels K (u_und - v) = K (u_seen - (v + u_self)): the fluid gets
            // the same through K Up with Up = v + u_self, so momentum balances
            let up = p.v[i] + fluid.disturbance.get(i).copied().unwrap_or_default();
            let (cells, weights) = shares(i);
            for (&cell, &w) in cells.iter().zip(weights) {
                exchange_coefficient[cell as usize] += w * k;
                exchange_momentum[cell as usize] += up * (w * k);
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
        exchange_momentum[cell] /= volume * rho;
    }
    Ok(clipped)
}

/// The part of a sphere a particle of diameter `d` stands for in the fluid: 1, except on a
/// 2D mesh with the undisturbed velocity on, where a particle thicker than the mesh's depth
/// h stands for h / d of one: the fluid sees a row of touching spheres d apart (as on a mesh
/// of depth d, where the correction holds: [`self_induced_fraction`]), not overlapping ones
/// h apart. The particle moves as a whole sphere; the fluid's momentum balances that of
/// the h / d of it the mesh holds.
pub fn fluid_share(coupling: Option<&Coupling>, d: f64) -> f64 {
    match coupling {
        Some(c) if c.undisturbed_velocity && c.depth > 0.0 && d > c.depth => c.depth / d,
        _ => 1.0,
    }
}

/// The spread's lists must match the particles and the mesh, and each particle's weights
/// sum to 1 (to 1e-12): then the solid volume in the cells is the particles' to rounding.
fn check_spread(s: &Spread, n: usize, n_cells: usize) -> Result<(), String> {
    if s.offsets.len() != n + 1 || s.cells.len() != s.weights.len() {
        return Err(format!(
            "exchange: kernel lists of {} offsets, {} cells and {} weights for {n} particles",
            s.offsets.len(),
            s.cells.len(),
            s.weights.len()
        ));
    }
    if s.offsets[0] != 0 || s.offsets[n] as usize != s.cells.len() {
        return Err("exchange: kernel offsets do not span the cell list".into());
    }
    for i in 0..n {
        let (a, b) = (s.offsets[i] as usize, s.offsets[i + 1] as usize);
        if a >= b {
            return Err(format!("exchange: particle {i} has no kernel cells"));
        }
        if let Some(c) = s.cells[a..b]
            .iter()
            .find(|c| **c < 0 || **c as usize >= n_cells)
        {
            return Err(format!(
                "exchange: particle {i}'s kernel reaches cell {c}, not in the mesh"
            ));
        }
        let sum: f64 = s.weights[a..b].iter().sum();
        if (sum - 1.0).abs() > 1e-12 || s.weights[a..b].iter().any(|w| w.is_nan() || *w < 0.0) {
            return Err(format!(
                "exchange: particle {i}'s kernel weights sum to {sum}, not 1"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drag::{DragModel, SchillerNaumann};
    use crate::settings::ParticleInit;

    const WATER: Fluid = Fluid {
        density: 1000.0,
        viscosity: 1e-3,
    };

    fn coupling(undisturbed_velocity: bool) -> Coupling {
        Coupling {
            drag: DragModel::SchillerNaumann,
            formulation: Formulation::A,
            fluid: WATER,
            pressure_gradient_force: false,
            fluid_torque: false,
            min_voidage: 0.01,
            undisturbed_velocity,
            depth: 0.0,
        }
    }

    /// A small deterministic generator (no dependency): uniform in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn unit(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn vector(&mut self) -> Vec3 {
            Vec3::new(self.unit() - 0.5, self.unit() - 0.5, self.unit() - 0.5)
        }
    }

    /// Wendland C2 kernel of support 1 (3D).
    fn wendland(r: f64) -> f64 {
        if r >= 1.0 {
            0.0
        } else {
            21.0 / (2.0 * PI) * (1.0 - r).powi(4) * (1.0 + 4.0 * r)
        }
    }

    /// Composite Simpson rule of f over [a, b] with n (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let inner: f64 = (1..n)
            .map(|k| f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(a) + f(b) + inner) * h / 3.0
    }

    #[test]
    fn the_wendland_stokeslet_constant_is_its_fourier_integral() {
        // lambda_0 R / d = (1/pi) int_0^inf |k^(q)|^2 dq, k^(q) = 4 pi/q int r k(r) sin(qr) dr
        let k_hat = |q: f64| {
            if q == 0.0 {
                1.0
            } else {
                simpson(
                    |r| 4.0 * PI * r * wendland(r) * (q * r).sin() / q,
                    0.0,
                    1.0,
                    400,
                )
            }
        };
        // |k^|^2 falls as q^-8: the tail beyond q = 400 is below 1e-12
        let integral = simpson(|q| k_hat(q).powi(2), 0.0, 400.0, 40_000);
        let c_w = integral / PI;
        assert!((c_w - 768.0 / 715.0).abs() < 1e-7, "C_W = {c_w}");
        // ... and the code's Stokes limit on a mesh of two or more cells a radius
        let lambda = self_induced_fraction(1.0, 4.0, 1e-9, 0.0, 0.0);
        assert!((lambda - c_w / 4.0).abs() < 1e-7, "lambda = {lambda}");
    }

    #[test]
    fn the_self_induced_fraction_falls_with_the_kernel_reynolds_number() {
        let mut last = f64::INFINITY;
        for re in [0.0, 0.1, 1.0, 10.0, 100.0, 1000.0] {
            let lambda = self_induced_fraction(1.0, 2.0, 1.0, re, 0.0);
            assert!(lambda > 0.0 && lambda < last, "Re {re}: lambda {lambda}");
            last = lambda;
        }
        // Finer cells keep more where the kernel is about an Oseen length wide: 2.2 % more
        // at Re 1 from cells of 2 d to d (the fit's figure), nothing at Re 0 (no inertia),
        // 0.11 % at Re 100 (inertia alone)
        let ratio = |re: f64| {
            self_induced_fraction(1.0, 4.0, 1.0, re, 0.0)
                / self_induced_fraction(1.0, 4.0, 2.0, re, 0.0)
        };
        assert!((ratio(1.0) - 1.0223).abs() < 1e-3, "Re 1: {}", ratio(1.0));
        assert_eq!(ratio(0.0), 1.0);
        assert!(ratio(100.0) - 1.0 < 2e-3, "Re 100: {}", ratio(100.0));
        // 2D (depth 4 d): the line force's model with its two terms, no fine-mesh factor
        let planar = |dx: f64| self_induced_fraction(1.0, 4.0, dx, 1.0, 4.0);
        let x = 4.0 / (1.0 + 0.15);
        let wake = 1.0 / (1.0 + 1.0 / SELF_INDUCED_WAKE_RE);
        let (p_d, p_dx) = SELF_INDUCED_PLANAR;
        let viscous = 1.0 / (1.0 + 0.01);
        let expected = |dx: f64| {
            0.25 * oseen::planar_oseen(x) * (1.0 + (p_d + p_dx * dx) / 4.0 * viscous) * wake
        };
        for dx in [2.0, 1.0, 0.5] {
            assert!((planar(dx) / expected(dx) - 1.0).abs() < 1e-12, "dx {dx}");
        }
        // The excess grows in with x: at Re 0.1 56 % of it at R = 4 d (x = 0.39) and 92 %
        // at R = 8 d (x = 0.78), what the settled runs of depth 4 d wanted
        let (x_e, n_e) = SELF_INDUCED_PLANAR_X;
        let grown = |x: f64| -(-(x / x_e).powf(n_e)).exp_m1();
        let x_01 = |r: f64| 0.1 * r / (1.0 + 0.15 * 0.1f64.powf(0.687));
        assert!(
            (grown(x_01(4.0)) - 0.56).abs() < 0.005,
            "{}",
            grown(x_01(4.0))
        );
        assert!(
            (grown(x_01(8.0)) - 0.92).abs() < 0.005,
            "{}",
            grown(x_01(8.0))
        );
        let expected_01 = 0.25
            * oseen::planar_oseen(x_01(4.0))
            * (1.0 + (p_d + p_dx * 2.0) / 4.0 * grown(x_01(4.0)) / (1.0 + 1e-4))
            / (1.0 + 0.1 / SELF_INDUCED_WAKE_RE);
        let at_01 = self_induced_fraction(1.0, 4.0, 2.0, 0.1, 4.0);
        assert!(
            (at_01 / expected_01 - 1.0).abs() < 1e-12,
            "{at_01} {expected_01}"
        );
        // Thicker than a quarter of the depth: T on top, the same at any dx; nothing at 1/4
        let (g, p) = SELF_INDUCED_THICK;
        for (depth, dx) in [(2.0, 2.0), (1.0, 1.0), (2.0, 1.0)] {
            let thick = 1.0 + g * (1.0 / depth - 0.25f64).powf(p) * viscous;
            let lambda = self_induced_fraction(1.0, 4.0, dx, 1.0, depth);
            assert!((lambda / (4.0 / depth * expected(dx) * thick) - 1.0).abs() < 1e-12);
        }
        assert!((self_induced_fraction(1.0, 4.0, 1.0, 1.0, 1.0) / planar(1.0) - 5.58).abs() < 0.01);
        // The excess fades above Re ~ 10: at Re 100 a hundredth of it
        let x = 400.0 / (1.0 + 0.15 * 100f64.powf(0.687));
        let wake = 1.0 / (1.0 + 100.0 / SELF_INDUCED_WAKE_RE);
        let expected = 0.25 * oseen::planar_oseen(x) * (1.0 + (p_d + p_dx * 2.0) / 4.0 / 101.0);
        let at_100 = self_induced_fraction(1.0, 4.0, 2.0, 100.0, 4.0);
        assert!((at_100 / (expected * wake) - 1.0).abs() < 1e-12);
        // Capped: the drag is never scaled by more than 1 / (1 - SELF_INDUCED_MAX)
        assert_eq!(
            self_induced_fraction(1.0, 0.1, 0.1, 0.0, 0.0),
            SELF_INDUCED_MAX
        );
        // In 2D SELF_INDUCED_MAX_PLANAR where inertia screens within a few kernel radii
        // (a kernel of one d at Re 1, x = 0.87), SELF_INDUCED_MAX at the seed's Re 1e-3
        // (x = 0.004 at R = 4 d), half way at x = 0.2
        assert_eq!(
            self_induced_fraction(1.0, 1.0, 0.5, 1.0, 1.0),
            SELF_INDUCED_MAX_PLANAR
        );
        assert_eq!(
            self_induced_fraction(1.0, 4.0, 0.5, 1e-3, 1.0),
            SELF_INDUCED_MAX
        );
        let re_half = 0.2 / 4.0 * (1.0 + 0.15 * 0.05f64.powf(0.687)); // x = 0.1999
        let half = 0.5 * (SELF_INDUCED_MAX + SELF_INDUCED_MAX_PLANAR);
        assert!((self_induced_fraction(1.0, 4.0, 0.5, re_half, 0.5) - half).abs() < 0.01);
        // The thick factor grows in with x as the excess does, to the power 1.85, and its
        // power of d / depth is flatter there: at Re 0.1 (x = 0.39) of depth dx the lambda
        // the settled runs wanted, 1.332, 1.822 and about 2.895 at dx = 2, 1.5 and 1 d
        // (1.392 at 2 d with T in full)
        for (dx, wanted) in [(2.0, 1.332), (1.5, 1.822), (1.0, 2.895)] {
            let lambda = self_induced_fraction(1.0, 4.0, dx, 0.1, dx);
            assert!((lambda - wanted).abs() < 1e-3, "{dx} {lambda}");
        }
        // Thicker than the mesh: the fluid sees a row of touching spheres, as on a mesh of
        // depth d (fluid_share)
        for (dx, re) in [(0.75, 1.0), (0.5, 1.0), (0.5, 0.1), (0.5, 100.0)] {
            let thin = self_induced_fraction(1.0, 4.0, dx, re, dx);
            assert_eq!(
                thin,
                self_induced_fraction(1.0, 4.0, dx, re, 1.0),
                "{dx} {re}"
            );
        }
    }

    /// Particles and fluid over random cells, each particle spread over 1-12 of them.
    struct Case {
        particles: Particles,
        fluid: FluidAtParticles,
        volumes: Vec<f64>,
        offsets: Vec<u32>,
        cells: Vec<i32>,
        weights: Vec<f64>,
        cell_u: Vec<Vec3>,
    }

    fn random_case(seed: u64, n: usize, n_cells: usize) -> Case {
        let mut rng = Lcg(seed);
        let volumes: Vec<f64> = (0..n_cells)
            .map(|_| 1e-9 * (1.0 + 99.0 * rng.unit()))
            .collect();
        let cell_u: Vec<Vec3> = (0..n_cells).map(|_| rng.vector() * 0.2).collect();
        let mut particles = Particles::default();
        let (mut offsets, mut cells, mut weights) = (vec![0u32], vec![], vec![]);
        let mut fluid = FluidAtParticles::default();
        for i in 0..n {
            let init = ParticleInit {
                position: rng.vector(),
                velocity: rng.vector() * 0.1,
                angular_velocity: Vec3::zeros(),
                diameter: 1e-4 * (0.5 + rng.unit()),
                material: 0,
            };
            particles.push(&init, 2500.0, i as u64);
            let m = 1 + (rng.unit() * 12.0) as usize;
            let raw: Vec<f64> = (0..m).map(|_| rng.unit() + 1e-3).collect();
            let sum: f64 = raw.iter().sum();
            let mut u = Vec3::zeros();
            for w in raw {
                let c = (rng.unit() * n_cells as f64) as usize;
                cells.push(c as i32);
                weights.push(w / sum);
                u += cell_u[c] * (w / sum);
            }
            particles.cell[i] = cells[offsets[i] as usize];
            offsets.push(cells.len() as u32);
            // The fluid the particle sees: the kernel average, as interpolateFluid; the
            // drag sees it less the particle's own disturbance
            let disturbance = rng.vector() * 0.01;
            fluid.u.push(u - disturbance);
            fluid.disturbance.push(disturbance);
            fluid.voidage.push(0.9);
            fluid.voidage_pow.push(0.9f64.powf(-2.65));
            fluid.kernel_radius.push(2.0 * init.diameter);
            fluid.cell_size.push(1e-3 * rng.unit() + 1e-5);
        }
        Case {
            particles,
            fluid,
            volumes,
            offsets,
            cells,
            weights,
            cell_u,
        }
    }

    /// Voidage, K / rho_f and K Up / rho_f per cell.
    type Fields = (Vec<f64>, Vec<f64>, Vec<Vec3>);

    fn spread_fields(case: &Case, c: &Coupling) -> Result<Fields, String> {
        let n_cells = case.volumes.len();
        let (mut eps, mut k, mut kup) = (
            vec![0.0; n_cells],
            vec![0.0; n_cells],
            vec![Vec3::zeros(); n_cells],
        );
        cell_fields::<Exchange<SchillerNaumann, FormulationA>>(
            &case.particles,
            Some(c),
            &case.fluid,
            CellFields {
                volumes: &case.volumes,
                voidage: &mut eps,
                exchange_coefficient: &mut k,
                exchange_momentum: &mut kup,
                spread: Some(Spread {
                    offsets: &case.offsets,
                    cells: &case.cells,
                    weights: &case.weights,
                }),
            },
        )?;
        Ok((eps, k, kup))
    }

    #[test]
    fn the_spread_keeps_the_volume_and_balances_the_momentum() {
        // 3D, and 2D of a depth that half the particles (d in 0.5e-4 ... 1.5e-4) exceed
        for (undisturbed, depth) in [(false, 0.0), (true, 0.0), (false, 1e-4), (true, 1e-4)] {
            for seed in 1..=20 {
                let case = random_case(seed, 200, 150);
                let c = Coupling {
                    depth,
                    ..coupling(undisturbed)
                };
                let (eps, k, kup) = spread_fields(&case, &c).unwrap();
                let p = &case.particles;
                // Volume: sum (1 - eps) Vcell = sum pi d^3 / 6 (of the part of each sphere
                // the fluid holds: h / d of one thicker than a 2D mesh's depth h)
                let share = |d: f64| {
                    if undisturbed && depth > 0.0 {
                        (depth / d).min(1.0)
                    } else {
                        1.0
                    }
                };
                assert!(undisturbed || p.diameter.iter().all(|d| share(*d) == 1.0));
                assert!(!undisturbed || depth == 0.0 || p.diameter.iter().any(|d| share(*d) < 0.9));
                let solid: f64 = p
                    .diameter
                    .iter()
                    .map(|d| PI / 6.0 * d.powi(3) * share(*d))
                    .sum();
                let in_cells: f64 = eps
                    .iter()
                    .zip(&case.volumes)
                    .map(|(e, v)| (1.0 - e) * v)
                    .sum();
                assert!(
                    ((in_cells - solid) / solid).abs() < 1e-12,
                    "volume {in_cells} {solid}"
                );
                // Momentum: what the fluid receives, sum_c rho Vc (K_c u_c - (K Up)_c),
                // is minus the drag on the particles, sum_i K_i (u_i - v_i)
                let mut to_fluid = Vec3::zeros();
                for cell in 0..eps.len() {
                    to_fluid += (case.cell_u[cell] * k[cell] - kup[cell])
                        * (WATER.density * case.volumes[cell]);
                }
                let mut on_particles = Vec3::zeros();
                let mut scale = 0.0;
                for i in 0..p.len() {
                    let slip = case.fluid.u[i] - p.v[i];
                    let ki = case.fluid.coefficient(&c, i, p.diameter[i], slip.norm())
                        * share(p.diameter[i]);
                    on_particles += slip * ki;
                    scale += (slip * ki).norm();
                }
                assert!(
                    (to_fluid - on_particles).norm() < 1e-12 * scale,
                    "seed {seed}: {to_fluid} vs {on_particles}"
                );
            }
        }
    }

    #[test]
    fn the_spread_rejects_weights_that_do_not_sum_to_one() {
        let mut case = random_case(7, 10, 20);
        case.weights[0] += 1e-9;
        let error = spread_fields(&case, &coupling(false)).unwrap_err();
        assert!(error.contains("kernel weights sum to"), "{error}");
        let mut case = random_case(7, 10, 20);
        case.cells[3] = 20;
        let error = spread_fields(&case, &coupling(false)).unwrap_err();
        assert!(error.contains("not in the mesh"), "{error}");
    }

    #[test]
    fn the_disturbance_relaxes_to_the_steady_fraction_of_the_slip() {
        // Fluid seen at rest, the particle falling at 1 cm/s: the fixed point of the
        // relaxation is u_self = lambda (v - u_und), i.e. u_und - v = (u_seen - v) / (1 - lambda)
        let c = coupling(true);
        let d = 1e-4;
        let v = [Vec3::new(0.0, -0.01, 0.0)];
        let (u_seen, eps, radius, size) = ([Vec3::zeros()], [1.0], [4e-4], [1e-4]);
        let sample = FluidSample {
            velocity: &u_seen,
            voidage: &eps,
            kernel_radius: &radius,
            cell_size: &size,
            ..FluidSample::default()
        };
        let mut at = FluidAtParticles::default();
        let tau = 16e-2 / (1.0 + 4.0); // R^2 / (nu (1 + Re_R)) at the start (Re 1), s
        at.set(1, &c, &sample, 0.1 * tau, &v, &[d]).unwrap();
        let first = at.disturbance[0];
        assert!(
            first.y < 0.0,
            "the disturbance follows the particle: {first}"
        );
        for _ in 0..2000 {
            at.set(1, &c, &sample, 0.1 * tau, &v, &[d]).unwrap();
        }
        let slip = v[0] - at.u[0];
        let re = slip.norm() * d * WATER.density / WATER.viscosity;
        let lambda = self_induced_fraction(d, radius[0], size[0], re, 0.0);
        let expected = (v[0] - u_seen[0]) / (1.0 - lambda);
        assert!((slip - expected).norm() < 1e-12, "{slip} vs {expected}");
        assert!(first.norm() < 0.2 * at.disturbance[0].norm());
        // Off: the fluid seen is the fluid the drag uses
        at.set(1, &coupling(false), &sample, 0.1, &v, &[d]).unwrap();
        assert_eq!(at.u[0], u_seen[0]);
        assert!(at.disturbance.is_empty());
        // In a dense bed (eps <= 0.7) nothing is corrected
        let dense = [0.6];
        let sample = FluidSample {
            voidage: &dense,
            ..sample
        };
        at.set(1, &c, &sample, 0.1, &v, &[d]).unwrap();
        assert_eq!(at.u[0], u_seen[0]);
        // 2D, one cell deep, at Re 0.1: over six Oseen times nu / slip^2 = 6 s, not
        // SELF_INDUCED_PLANAR_SLOW R^2 / (nu (1 + Re_R)) = 0.91 s
        let planar = Coupling {
            depth: 1e-4,
            ..coupling(true)
        };
        let v = [Vec3::new(0.0, -1e-3, 0.0)];
        let sample = FluidSample {
            voidage: &eps,
            ..sample
        };
        let mut at = FluidAtParticles::default();
        at.set(1, &planar, &sample, 0.01, &v, &[d]).unwrap();
        let lambda = self_induced_fraction(d, radius[0], size[0], 0.1, 1e-4);
        let expected = v[0] * lambda * -(-0.01f64 / 6.0).exp_m1();
        assert!((at.disturbance[0] - expected).norm() < 1e-9 * expected.norm());
        // The slip turned sideways from the disturbance set up along y: the part across it
        // relaxes to the transverse fraction (0.69 of lambda at x = 0.39), not to lambda
        let turned = [Vec3::new(2e-4, -1e-3, 0.0)];
        let (s0, u0) = (turned[0] - at.u[0], at.disturbance[0]);
        at.set(1, &planar, &sample, 0.01, &turned, &[d]).unwrap();
        let re = s0.norm() * d * WATER.density / WATER.viscosity;
        let keep = (-0.01 * s0.norm_squared() / (6.0 * 1e-6)).exp();
        let lambda = self_induced_fraction(d, radius[0], size[0], re, 1e-4);
        let across = self_induced_across(d, radius[0], re);
        assert!((across - 0.69).abs() < 0.01, "{across}");
        let target = Vec3::new(lambda * across * s0.x, lambda * s0.y, 0.0);
        let expected = target + (u0 - target) * keep;
        assert!((at.disturbance[0] - expected).norm() < 1e-9 * expected.norm());
    }
}
