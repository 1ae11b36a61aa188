//! The self-induced velocity of a sphere whose force is spread over a Wendland C2 kernel,
//! in Oseen flow (issue 13): the kernel average of the regularised Oseenlet, by quadrature
//! in Fourier space, tabulated once per process.
//!
//! A force F spread by the kernel k moves the fluid it sees (kernel average) by
//! `u_self = F / (4 pi^2 mu) int_0^inf |k^(q)|^2 h(U / (nu q)) dq`, where
//! `h(s) = int_-1^1 (1 - c^2) / (1 + s^2 c^2) dc` is the angular average of the Oseen
//! tensor `(I - q q / q^2) / (mu q^2 + i rho U.q)` along the stream (its real part; Stokes:
//! s = 0, h = 4/3). In units of the kernel radius the ratio to the Stokes value is a
//! function of `Re_R = U R / nu` alone: [`oseen_factor`].
//!
//! On a 2D mesh of depth `h` the fluid sees the line force `F / h` spread by the kernel in
//! the plane, `u_self = F / (4 pi^2 mu h) int_0^inf |k^(q)|^2 phi(U / (nu q)) dq / q` with
//! `phi(s) = int_0^2pi sin^2 t / (1 + s^2 cos^2 t) dt = 2 pi (sqrt(1 + s^2) - 1) / s^2`:
//! finite at any Re_R > 0 (Oseen's answer to Stokes' paradox, growing as ln(1 / Re_R)),
//! [`planar_oseen`].

use std::f64::consts::PI;
use std::sync::OnceLock;

/// Wendland C2 kernel of support 1 in 3D, `21/(2 pi) (1 - r)^4 (1 + 4 r)`.
fn wendland(r: f64) -> f64 {
    if r >= 1.0 {
        0.0
    } else {
        21.0 / (2.0 * PI) * (1.0 - r).powi(4) * (1.0 + 4.0 * r)
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1], 8 points.
const GAUSS8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// The integral of f over [a, b] by the 8-point Gauss rule on `panels` equal panels.
fn gauss(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let h = (b - a) / panels as f64;
    (0..panels)
        .map(|p| {
            let mid = a + (p as f64 + 0.5) * h;
            GAUSS8
                .iter()
                .map(|&(x, w)| w * (f(mid - 0.5 * h * x) + f(mid + 0.5 * h * x)))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

/// The kernel's Fourier transform `k^(q) = 4 pi / q int_0^1 r k(r) sin(q r) dr` (k^(0) = 1).
fn kernel_transform(q: f64) -> f64 {
    if q < 1e-3 {
        // sin(qr)/q = r - q^2 r^3 / 6: the second moment of the kernel
        return 1.0 - q * q / 6.0 * gauss(|r| 4.0 * PI * r.powi(4) * wendland(r), 0.0, 1.0, 4);
    }
    gauss(
        |r| 4.0 * PI * r * wendland(r) * (q * r).sin() / q,
        0.0,
        1.0,
        48,
    )
}

/// The 2D Wendland C2 kernel of support 1 in the plane, `7/pi (1 - r)^4 (1 + 4 r)`.
fn wendland_planar(r: f64) -> f64 {
    if r >= 1.0 {
        0.0
    } else {
        7.0 / PI * (1.0 - r).powi(4) * (1.0 + 4.0 * r)
    }
}

/// The Bessel function J0 (Abramowitz & Stegun 9.4.1 and 9.4.3, within 5e-8).
fn bessel_j0(x: f64) -> f64 {
    let x = x.abs();
    if x <= 3.0 {
        let y = (x / 3.0).powi(2);
        1.0 + y
            * (-2.249_999_7
                + y * (1.265_620_8
                    + y * (-0.316_386_6
                        + y * (0.044_447_9 + y * (-0.003_944_4 + y * 0.000_210_0)))))
    } else {
        let y = 3.0 / x;
        let f0 = 0.797_884_56
            + y * (-0.000_000_77
                + y * (-0.005_527_40
                    + y * (-0.000_095_12
                        + y * (0.001_372_37 + y * (-0.000_728_05 + y * 0.000_144_76)))));
        let theta0 = x - std::f64::consts::FRAC_PI_4
            + y * (-0.041_663_97
                + y * (-0.000_039_54
                    + y * (0.002_625_73
                        + y * (-0.000_541_25 + y * (-0.000_293_33 + y * 0.000_135_58)))));
        f0 * theta0.cos() / x.sqrt()
    }
}

/// The planar kernel's transform `k^(q) = 2 pi int_0^1 r k(r) J0(q r) dr` (k^(0) = 1).
fn kernel_transform_planar(q: f64) -> f64 {
    gauss(
        |r| 2.0 * PI * r * wendland_planar(r) * bessel_j0(q * r),
        0.0,
        1.0,
        48,
    )
}

/// `phi(s) = 2 pi (sqrt(1 + s^2) - 1) / s^2`.
pub fn oseen_angular_planar(s: f64) -> f64 {
    if s < 1e-4 {
        PI * (1.0 - 0.25 * s * s)
    } else {
        2.0 * PI / ((1.0 + s * s).sqrt() + 1.0)
    }
}

/// The same for a force across the stream, `int_0^2pi cos^2 t / (1 + s^2 cos^2 t) dt =
/// 2 pi / (sqrt(1 + s^2) (sqrt(1 + s^2) + 1))`.
pub fn oseen_angular_planar_transverse(s: f64) -> f64 {
    let a = (1.0 + s * s).sqrt();
    2.0 * PI / (a * (a + 1.0))
}

/// `h(s) = int_-1^1 (1 - c^2) / (1 + s^2 c^2) dc = (1 + 1/s^2) 2 atan(s) / s - 2 / s^2`.
pub fn oseen_angular(s: f64) -> f64 {
    if s < 0.05 {
        let s2 = s * s;
        4.0 / 3.0 - s2 * (4.0 / 15.0 - s2 * (4.0 / 35.0 - s2 * 4.0 / 63.0))
    } else {
        (1.0 + 1.0 / (s * s)) * 2.0 * s.atan() / s - 2.0 / (s * s)
    }
}

/// The quadrature in ln q: |k^(q)|^2 q at `POINTS` nodes from e^LN_Q.0 to e^LN_Q.1 (|k^|^2
/// falls as q^-8: nothing is left beyond q = 200; below 1e-7 the integrand is below 1e-7 x).
const LN_Q: (f64, f64) = (-16.1, 5.3);
const POINTS: usize = 2401;

/// The table of the factor over ln Re_R, from e^LN_X.0 to e^LN_X.1 at 80 a decade.
const LN_X: (f64, f64) = (-6.907_755_278_982_137, 11.512_925_464_970_229);
const TABLE: usize = 641;

struct Table {
    /// ln `oseen_factor` at the nodes.
    ln_factor: Vec<f64>,
    /// ln `planar_oseen` at the nodes.
    ln_planar: Vec<f64>,
    /// ln `planar_oseen_transverse` at the nodes.
    ln_planar_transverse: Vec<f64>,
}

/// Nodes q and weights of the quadrature in ln q for `|k^(q)|^2 q^power dq`.
fn nodes(transform: impl Fn(f64) -> f64, power: i32) -> (Vec<f64>, Vec<f64>) {
    let h = (LN_Q.1 - LN_Q.0) / (POINTS - 1) as f64;
    let q: Vec<f64> = (0..POINTS).map(|i| (LN_Q.0 + i as f64 * h).exp()).collect();
    // Simpson weights in ln q times the Jacobian q
    let w: Vec<f64> = q
        .iter()
        .enumerate()
        .map(|(i, &q)| {
            let simpson = if i == 0 || i == POINTS - 1 {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            simpson * h / 3.0 * q.powi(power + 1) * transform(q).powi(2)
        })
        .collect();
    (q, w)
}

fn quadrature() -> (Vec<f64>, Vec<f64>) {
    nodes(kernel_transform, 0)
}

fn quadrature_planar() -> (Vec<f64>, Vec<f64>) {
    nodes(kernel_transform_planar, -1)
}

/// `planar_oseen` (with `angular` = [`oseen_angular_planar`]) by quadrature at `re_r`.
fn integrate_planar(q: &[f64], w: &[f64], re_r: f64, angular: fn(f64) -> f64) -> f64 {
    let sum: f64 = q.iter().zip(w).map(|(&q, &w)| w * angular(re_r / q)).sum();
    3.0 / (4.0 * PI) * sum
}

/// The Oseen factor by quadrature at `re_r` (the table's nodes; the tests' reference).
fn integrate(q: &[f64], w: &[f64], re_r: f64) -> f64 {
    let stokes: f64 = w.iter().sum::<f64>() * 4.0 / 3.0;
    let oseen: f64 = q
        .iter()
        .zip(w)
        .map(|(&q, &w)| w * oseen_angular(re_r / q))
        .sum();
    oseen / stokes
}

fn table() -> &'static Table {
    static TABLE_CELL: OnceLock<Table> = OnceLock::new();
    TABLE_CELL.get_or_init(|| {
        let (q, w) = quadrature();
        let h = (LN_X.1 - LN_X.0) / (TABLE - 1) as f64;
        let ln_factor = (0..TABLE)
            .map(|i| integrate(&q, &w, (LN_X.0 + i as f64 * h).exp()).ln())
            .collect();
        let (q, w) = quadrature_planar();
        let planar = |angular: fn(f64) -> f64| -> Vec<f64> {
            (0..TABLE)
                .map(|i| integrate_planar(&q, &w, (LN_X.0 + i as f64 * h).exp(), angular).ln())
                .collect()
        };
        Table {
            ln_factor,
            ln_planar: planar(oseen_angular_planar),
            ln_planar_transverse: planar(oseen_angular_planar_transverse),
        }
    })
}

/// Oseen's slope at Re_R -> 0: `1 - factor = 3 / (16 C_W) Re_R`, the kernel-free
/// `3/16 Re` of Oseen's drag on a sphere, `3 pi mu d U (1 + 3/16 Re)`.
pub const OSEEN_SLOPE: f64 = 3.0 / 16.0 / (768.0 / 715.0);

/// The self-induced velocity of the kernel in Oseen flow over its Stokes value (1 at
/// Re_R = 0, falling as 1 - [`OSEEN_SLOPE`] Re_R, then as 5.0 / Re_R), at the kernel
/// Reynolds number `re_r = U R / nu`. ln factor linear in ln Re_R between the table's
/// nodes (80 a decade: within 1e-4 of the quadrature).
pub fn oseen_factor(re_r: f64) -> f64 {
    if re_r <= LN_X.0.exp() {
        return 1.0 - OSEEN_SLOPE * re_r.max(0.0);
    }
    interpolate(&table().ln_factor, re_r)
}

/// The planar self-induced fraction over d / h: `lambda = (d / h) planar_oseen(Re_R)` for a
/// sphere of diameter d with the force F = 3 pi mu d U on a 2D mesh of depth h, spread over
/// a planar Wendland C2 kernel, at `re_r = U R / nu`. Grows as `3/4 ln(1 / Re_R)` below the
/// table, falls as 1 / Re_R above it.
pub fn planar_oseen(re_r: f64) -> f64 {
    planar_below_or_interpolate(&table().ln_planar, re_r)
}

/// [`planar_oseen`] for a force across the stream: the same logarithm as Re_R -> 0, 3/4
/// below it, and screened sooner (0.69 of the streamwise value at Re_R = 0.39, 0.36 at
/// 3.5, 0.10 at 20).
pub fn planar_oseen_transverse(re_r: f64) -> f64 {
    planar_below_or_interpolate(&table().ln_planar_transverse, re_r)
}

fn planar_below_or_interpolate(ln_values: &[f64], re_r: f64) -> f64 {
    let x_min = LN_X.0.exp();
    if re_r <= x_min {
        return ln_values[0].exp() + 0.75 * (x_min / re_r.max(1e-300)).ln();
    }
    interpolate(ln_values, re_r)
}

/// The tabulated `ln_values` at `re_r` (above the first node): linear in ln Re_R, and as
/// 1 / Re_R beyond the last node.
fn interpolate(ln_values: &[f64], re_r: f64) -> f64 {
    let h = (LN_X.1 - LN_X.0) / (TABLE - 1) as f64;
    let u = (re_r.ln() - LN_X.0) / h;
    if u >= (TABLE - 1) as f64 {
        return ln_values[TABLE - 1].exp() * LN_X.1.exp() / re_r;
    }
    let i = u as usize;
    let f = u - i as f64;
    (ln_values[i] * (1.0 - f) + ln_values[i + 1] * f).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stokes_limit_is_the_wendland_constant() {
        // (1/pi) int |k^|^2 dq = C_W = 768/715 (coupling.rs's constant)
        let (_, w) = quadrature();
        let c_w = w.iter().sum::<f64>() / PI;
        assert!((c_w - 768.0 / 715.0).abs() < 1e-7, "C_W = {c_w}");
        assert_eq!(oseen_factor(0.0), 1.0);
    }

    #[test]
    fn the_factor_starts_with_oseens_drag_correction() {
        let (q, w) = quadrature();
        for re_r in [1e-3, 3e-3] {
            let slope = (1.0 - integrate(&q, &w, re_r)) / re_r;
            assert!(
                (slope / OSEEN_SLOPE - 1.0).abs() < 5e-3,
                "Re_R {re_r}: slope {slope} against {OSEEN_SLOPE}"
            );
        }
    }

    #[test]
    fn the_factor_falls_as_one_over_the_kernel_reynolds_number() {
        let tail: Vec<f64> = [1e3, 1e4, 1e5, 1e6]
            .iter()
            .map(|&x| oseen_factor(x) * x)
            .collect();
        for x_f in &tail {
            assert!((x_f / 5.0 - 1.0).abs() < 3e-3, "Re_R factor {x_f}");
        }
    }

    #[test]
    fn the_table_follows_the_quadrature_and_falls() {
        let (q, w) = quadrature();
        let mut last = 1.0;
        for k in 0..200 {
            // between the nodes, over 1e-3 ... 1e5
            let re_r = 10f64.powf(-3.0 + 8.0 * (k as f64 + 0.37) / 200.0);
            let (table, exact) = (oseen_factor(re_r), integrate(&q, &w, re_r));
            assert!(
                (table / exact - 1.0).abs() < 1e-4,
                "Re_R {re_r}: {table} vs {exact}"
            );
            assert!(table < last, "Re_R {re_r}: {table} after {last}");
            last = table;
        }
        // the Python check of the settlingSphere README: 0.6114 at 3.48, 0.0674 at 70
        assert!((oseen_factor(3.48) - 0.6114).abs() < 2e-4);
        assert!((oseen_factor(70.0) - 0.0674).abs() < 2e-4);
    }

    #[test]
    fn the_planar_angular_averages_are_their_integrals() {
        for s in [0.0, 0.3, 1.0, 4.0, 50.0] {
            let along = gauss(
                |t: f64| t.sin().powi(2) / (1.0 + (s * t.cos()).powi(2)),
                0.0,
                2.0 * PI,
                512,
            );
            let across = gauss(
                |t: f64| t.cos().powi(2) / (1.0 + (s * t.cos()).powi(2)),
                0.0,
                2.0 * PI,
                512,
            );
            assert!((oseen_angular_planar(s) / along - 1.0).abs() < 1e-9, "{s}");
            assert!(
                (oseen_angular_planar_transverse(s) / across - 1.0).abs() < 1e-9,
                "{s}"
            );
        }
    }

    #[test]
    fn the_planar_kernel_is_normalised_and_its_transform_is_hankels() {
        assert!((kernel_transform_planar(0.0) - 1.0).abs() < 1e-9);
        // J0 against its values at 1, 2.4048 (first zero) and 10
        assert!((bessel_j0(1.0) - 0.765_197_686_6).abs() < 1e-7);
        assert!(bessel_j0(2.404_825_557_7).abs() < 1e-7);
        assert!((bessel_j0(10.0) + 0.245_935_764_5).abs() < 1e-7);
    }

    #[test]
    fn the_planar_disturbance_follows_oseens_logarithm_and_the_table() {
        let (q, w) = quadrature_planar();
        // Stokes' paradox resolved: d/d ln Re_R -> -3/4 (the line force's ln)
        for angular in [oseen_angular_planar, oseen_angular_planar_transverse] {
            let slope = (integrate_planar(&q, &w, 1e-3, angular)
                - integrate_planar(&q, &w, 1e-2, angular))
                / 10f64.ln();
            assert!((slope - 0.75).abs() < 5e-3, "slope {slope}");
        }
        let mut last = f64::INFINITY;
        for k in 0..200 {
            let re_r = 10f64.powf(-3.0 + 8.0 * (k as f64 + 0.37) / 200.0);
            let (table, exact) = (
                planar_oseen(re_r),
                integrate_planar(&q, &w, re_r, oseen_angular_planar),
            );
            assert!(
                (table / exact - 1.0).abs() < 1e-4,
                "Re_R {re_r}: {table} vs {exact}"
            );
            assert!(table < last);
            last = table;
            let (table, exact) = (
                planar_oseen_transverse(re_r),
                integrate_planar(&q, &w, re_r, oseen_angular_planar_transverse),
            );
            assert!((table / exact - 1.0).abs() < 1e-4, "across, Re_R {re_r}");
            assert!(table < planar_oseen(re_r));
        }
        // Across the stream: 0.36 of the streamwise value at 3.5 (the twice-depth
        // sphere's x at Re 1; quadrature of the planar Oseen tensor, cases/settlingSphere
        // README)
        // (below it the difference tends to 3/4: the same logarithm)
        assert!((planar_oseen(1e-4) - planar_oseen_transverse(1e-4) - 0.75).abs() < 2e-3);
        let ratio = planar_oseen_transverse(3.5) / planar_oseen(3.5);
        assert!((ratio - 0.36).abs() < 0.01, "ratio {ratio}");
        // the Python check of the settlingSphere README (3/(4 pi) x 3.7166 at 3.48)
        assert!((planar_oseen(3.48) - 0.75 / PI * 3.7166).abs() < 1e-3);
    }
}
