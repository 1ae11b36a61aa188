//! `cargo bench --bench settlingBed`: the peers' DEM-only settling bed (shared/peers/README.md)
//! built in our library, settled, then timed. A plain `main` that prints figures; see
//! benches/README.md for what each one means.
//!
//! Scene: d = 1 mm (poly: uniform 0.5-1.5 mm), 2500 kg/m^3, E = 5e6 Pa, nu = 0.45, e = 0.5,
//! mu = 0.5, Hertz + tangential history, gravity, box of triangles (bottom and four sides,
//! two triangles a face, open top), jittered simple-cubic lattice (spacing 1.2 d_max,
//! +-0.075 a) of nx ny nz particles falling at 0.05 m/s, DEM step 1e-5 s.
//!
//! Environment (all optional):
//! - `BENCH_SCENE` = mono | poly | cohesive (pair cohesionEnergyDensity 1e5 J/m^3, walls
//!   none, as LIGGGHTS' `cohesion sjkr` on the pair style only); default mono;
//! - `BENCH_N` = 1e4 (20x20x25, default) | 1e5 (80x50x25) | any count (nz = 25, nx = ny);
//!   or `BENCH_NX`, `BENCH_NY`, `BENCH_NZ`;
//! - `BENCH_SETTLE` (12000 steps), `BENCH_BLOCK` (2000 steps), `BENCH_BLOCKS` (3);
//! - `BENCH_SKIN` (0.5): Verlet skin over d (the peers use 0.5 d);
//! - `BENCH_K` (10): DEM steps per `Scene::advance` call (dt = k * 1e-5 s);
//! - `BENCH_SEED` (15485863);
//! - `BENCH_SHUFFLE` (0): 1 shuffles the particles' memory order (lattice order otherwise);
//! - `BENCH_STATE` = file: if it exists, start from the bed saved there (and settle 1000
//!   steps by default, to rebuild the tangential springs); if not, save the settled bed there;
//! - `RAYON_NUM_THREADS`: passed to rayon (the library may or may not use it).

use dem::contact::{Interaction, Material};
use dem::report::StepReport;
use dem::settings::{Config, ParticleInit};
use dem::{FluidSample, Scene, Vec3};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The peers' fixed DEM step, s.
const STEP: f64 = 1e-5;
/// Floor of the approach speed in `Scene::substep`, m/s: above twice the fastest particle of
/// the falling bed (about 0.5 m/s), so the sub-step stays 1e-5 s all through the run.
const IMPACT_SPEED: f64 = 1.5;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(s) => s
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name} = {s}: cannot parse")),
        Err(_) => default,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Mono,
    Poly,
    Cohesive,
}

struct Bed {
    kind: Kind,
    dims: [usize; 3],
    d: f64,
    d_max: f64,
    /// Box (0,0,0)-(lx,ly,lz).
    size: Vec3,
    /// Verlet skin over d (the peers: 0.5).
    skin: f64,
}

impl Bed {
    fn from_env() -> Bed {
        let scene: String = env_or("BENCH_SCENE", "mono".to_string());
        let kind = match scene.as_str() {
            "mono" => Kind::Mono,
            "poly" => Kind::Poly,
            "cohesive" => Kind::Cohesive,
            other => panic!("BENCH_SCENE = {other}: must be mono, poly or cohesive"),
        };
        let n: f64 = env_or("BENCH_N", 1e4);
        let default_dims = if n == 1e4 {
            [20, 20, 25]
        } else if n == 1e5 {
            [80, 50, 25]
        } else {
            let side = (n / 25.0).sqrt().round().max(1.0) as usize;
            [side, side, 25]
        };
        let dims = [
            env_or("BENCH_NX", default_dims[0]),
            env_or("BENCH_NY", default_dims[1]),
            env_or("BENCH_NZ", default_dims[2]),
        ];
        let d = 1e-3;
        let d_max = if kind == Kind::Poly { 1.5 * d } else { d };
        let a = 1.2 * d_max;
        let size = Vec3::new(
            dims[0] as f64 * a,
            dims[1] as f64 * a,
            1.25 * dims[2] as f64 * a,
        );
        Bed {
            kind,
            dims,
            d,
            d_max,
            size,
            skin: env_or("BENCH_SKIN", 0.5),
        }
    }

    fn name(&self) -> &'static str {
        match self.kind {
            Kind::Mono => "mono",
            Kind::Poly => "poly",
            Kind::Cohesive => "cohesive",
        }
    }

    fn count(&self) -> usize {
        self.dims.iter().product()
    }

    fn config(&self, collision_resolution_steps: f64) -> Config {
        let glass = Material {
            density: 2500.0,
            youngs_modulus: 5e6,
            poisson_ratio: 0.45,
        };
        let chi = if self.kind == Kind::Cohesive {
            1e5
        } else {
            0.0
        };
        let pair = Interaction {
            restitution: 0.5,
            friction: 0.5,
            cohesion_energy_density: chi,
            rolling_friction: 0.0,
        };
        let wall = Interaction {
            cohesion_energy_density: 0.0,
            ..pair
        };
        Config {
            material_names: vec!["glass".into()],
            materials: vec![glass],
            wall_material: glass,
            pair,
            wall,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            coupling: None,
            collision_resolution_steps,
            min_impact_velocity: IMPACT_SPEED,
            neighbour_skin: self.skin * self.d / self.d_max,
            stepping: Default::default(),
            plane: None,
        }
    }

    /// The jittered simple-cubic lattice, lower 80 % of the box, falling at 0.05 m/s.
    fn particles(&self, seed: u64) -> Vec<ParticleInit> {
        let a = 1.2 * self.d_max;
        let jitter = 0.075 * a;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::with_capacity(self.count());
        for k in 0..self.dims[2] {
            for j in 0..self.dims[1] {
                for i in 0..self.dims[0] {
                    let mut x = Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * a;
                    for c in x.iter_mut() {
                        *c += rng.gen_range(-jitter..jitter);
                    }
                    let diameter = if self.kind == Kind::Poly {
                        self.d * rng.gen_range(0.5..1.5)
                    } else {
                        self.d
                    };
                    out.push(ParticleInit {
                        position: x,
                        velocity: Vec3::new(0.0, 0.0, -0.05),
                        angular_velocity: Vec3::zeros(),
                        diameter,
                        material: 0,
                    });
                }
            }
        }
        out
    }

    /// Bottom and four sides, two triangles a face, normals into the box; open top.
    fn walls(&self) -> (Vec<f64>, Vec<u32>) {
        let s = self.size;
        let corners = [
            [0.0, 0.0, 0.0],
            [s.x, 0.0, 0.0],
            [s.x, s.y, 0.0],
            [0.0, s.y, 0.0],
            [0.0, 0.0, s.z],
            [s.x, 0.0, s.z],
            [s.x, s.y, s.z],
            [0.0, s.y, s.z],
        ];
        let points: Vec<f64> = corners.iter().flatten().cloned().collect();
        let p = |k: u32| Vec3::from(corners[k as usize]);
        let centre = s * 0.5;
        // Quads in cyclic order: bottom, y = 0, x = lx, y = ly, x = 0.
        let faces = [
            [0, 1, 2, 3],
            [0, 1, 5, 4],
            [1, 2, 6, 5],
            [2, 3, 7, 6],
            [3, 0, 4, 7],
        ];
        let mut triangles = Vec::new();
        for q in faces {
            for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                let n = (p(t[1]) - p(t[0])).cross(&(p(t[2]) - p(t[0])));
                if n.dot(&(centre - p(t[0]))) < 0.0 {
                    triangles.extend([t[0], t[2], t[1]]);
                } else {
                    triangles.extend(t);
                }
            }
        }
        (points, triangles)
    }

    fn build(&self, collision_resolution_steps: f64, initial: &[ParticleInit]) -> Scene {
        let mut scene = Scene::from_config(self.config(collision_resolution_steps), initial);
        let (points, triangles) = self.walls();
        scene
            .set_walls(&points, &triangles)
            .expect("box walls are valid");
        scene
    }
}

/// A saved bed: one particle a line, `x y z vx vy vz wx wy wz d` (shortest round-trip
/// decimals, so a reload is exact; the tangential springs are not saved).
fn save_state(path: &str, scene: &Scene) -> std::io::Result<()> {
    use std::fmt::Write;
    let mut text = String::new();
    let (x, v, w, d) = (
        scene.positions(),
        scene.velocities(),
        scene.angular_velocities(),
        scene.diameters(),
    );
    for (i, &diameter) in d.iter().enumerate() {
        let k = 3 * i;
        let values = [
            x[k],
            x[k + 1],
            x[k + 2],
            v[k],
            v[k + 1],
            v[k + 2],
            w[k],
            w[k + 1],
            w[k + 2],
            diameter,
        ];
        let line: Vec<String> = values.iter().map(|c| format!("{c:e}")).collect();
        writeln!(text, "{}", line.join(" ")).unwrap();
    }
    std::fs::write(path, text)
}

fn load_state(path: &str) -> Option<Vec<ParticleInit>> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let c: Vec<f64> = line
            .split_whitespace()
            .map(|w| {
                w.parse()
                    .unwrap_or_else(|_| panic!("{path}:{}: not a number: {w}", n + 1))
            })
            .collect();
        assert_eq!(c.len(), 10, "{path}:{}: 10 numbers a line", n + 1);
        out.push(ParticleInit {
            position: Vec3::new(c[0], c[1], c[2]),
            velocity: Vec3::new(c[3], c[4], c[5]),
            angular_velocity: Vec3::new(c[6], c[7], c[8]),
            diameter: c[9],
            material: 0,
        });
    }
    Some(out)
}

/// CPU time of all this process's threads so far, s (from /proc/self/task/*/schedstat, ns;
/// 0 where unavailable). Beside the wall time it shows whether a block was descheduled by
/// other work on the machine.
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .sum::<f64>()
        * 1e-9
}

/// Peak resident set of this process (VmHWM), KiB.
fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn highest(scene: &Scene) -> f64 {
    scene
        .positions()
        .chunks_exact(3)
        .map(|x| x[2])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Runs `steps` DEM steps, `k` per advance; returns the last report and the sub-steps taken.
fn run(scene: &mut Scene, steps: usize, k: usize) -> (StepReport, usize) {
    let mut last = Default::default();
    let mut substeps = 0;
    let mut done = 0;
    while done < steps {
        let now = k.min(steps - done);
        last = scene
            .advance(now as f64 * STEP, &FluidSample::default())
            .expect("advance");
        substeps += last.substeps;
        done += now;
    }
    (last, substeps)
}

fn main() {
    let bed = Bed::from_env();
    let state: Option<String> = std::env::var("BENCH_STATE").ok();
    let loaded = state.as_deref().and_then(load_state);
    // A reloaded bed is settled already: a short run rebuilds its tangential springs.
    let settle: usize = env_or("BENCH_SETTLE", if loaded.is_some() { 1000 } else { 12000 });
    let block: usize = env_or("BENCH_BLOCK", 2000);
    let blocks: usize = env_or("BENCH_BLOCKS", 3);
    let k: usize = env_or("BENCH_K", 10).max(1);
    let seed: u64 = env_or("BENCH_SEED", 15485863);
    let n = bed.count();
    println!(
        "settlingBed: scene {} N = {} ({}x{}x{}), box {:.4} x {:.4} x {:.4} m, d_max {} mm, skin {} d",
        bed.name(),
        n,
        bed.dims[0],
        bed.dims[1],
        bed.dims[2],
        bed.size.x,
        bed.size.y,
        bed.size.z,
        bed.d_max * 1e3,
        bed.skin
    );
    println!(
        "threads: RAYON_NUM_THREADS = {} (rayon's pool would use {}; whether src uses rayon is up to src)",
        std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "unset".into()),
        rayon::current_num_threads()
    );

    // The sub-step is the Hertz contact time at IMPACT_SPEED over collisionResolutionSteps:
    // probe it with 1 step per contact, then pick the steps per contact that give 1e-5 s
    // (a hair above, so that ceil(dt / substep) = k and each sub-step is dt / k = 1e-5 s).
    let initial = match &loaded {
        Some(particles) => {
            assert_eq!(
                particles.len(),
                n,
                "BENCH_STATE holds {} particles, the scene {n}",
                particles.len()
            );
            println!(
                "state: loaded {} (settled bed; tangential springs start at zero)",
                state.as_deref().unwrap()
            );
            particles.clone()
        }
        None => bed.particles(seed),
    };
    let mut initial = initial;
    if env_or("BENCH_SHUFFLE", 0) != 0 {
        // Memory order unrelated to space, as particles injected over time would have: what
        // sorting by cell (design.md 5a) is for.
        initial.shuffle(&mut ChaCha8Rng::seed_from_u64(seed ^ 0x5EED));
        println!("order: shuffled (BENCH_SHUFFLE)");
    }
    // The probe holds only the smallest particle (substep() takes the smallest of each
    // material and the walls' law), so that it costs nothing at N = 1e5.
    let smallest = initial
        .iter()
        .min_by(|a, b| a.diameter.total_cmp(&b.diameter))
        .expect("at least one particle");
    let contact_time = bed.build(1.0, std::slice::from_ref(smallest)).substep();
    let resolution = contact_time / (STEP * (1.0 + 1e-9));
    let built = Instant::now();
    let mut scene = bed.build(resolution, &initial);
    let build_time = built.elapsed().as_secs_f64();
    let h = scene.substep();
    println!(
        "sub-step: Hertz contact time at {IMPACT_SPEED} m/s = {contact_time:.4e} s, collisionResolutionSteps = {resolution:.4} -> substep() = {h:.6e} s; dt = {k} x 1e-5 s per advance -> {} sub-steps of {:.6e} s",
        (k as f64 * STEP / h).ceil(),
        k as f64 * STEP / (k as f64 * STEP / h).ceil()
    );
    println!("build: {build_time:.3} s (Scene::from_config + set_walls)");
    for line in scene.describe().lines() {
        println!("  {line}");
    }

    // Settle, reporting every 1000 steps.
    println!("settling {settle} steps:");
    println!(
        "  {:>6} {:>11} {:>8} {:>6} {:>6} {:>10} {:>9}",
        "step", "KE [J]", "contacts", "Z", "walls", "maxOvl/d", "zmax [m]"
    );
    let settle_start = Instant::now();
    let mut done = 0;
    let mut ke_peak: f64 = 0.0;
    let mut substeps = 0;
    let mut last = Default::default();
    while done < settle {
        let now = 1000.min(settle - done);
        let (report, taken) = run(&mut scene, now, k);
        substeps += taken;
        done += now;
        ke_peak = ke_peak.max(report.kinetic_energy);
        println!(
            "  {:>6} {:>11.3e} {:>8} {:>6.3} {:>6} {:>10.2e} {:>9.5}",
            done,
            report.kinetic_energy,
            report.contacts,
            2.0 * report.contacts as f64 / n as f64,
            report.wall_contacts,
            report.max_overlap_by_diameter,
            highest(&scene)
        );
        last = report;
    }
    let settle_time = settle_start.elapsed().as_secs_f64();
    let ke = last.kinetic_energy;
    let z = 2.0 * last.contacts as f64 / n as f64;
    println!(
        "settled: {settle} steps ({substeps} sub-steps{}) in {settle_time:.2} s; KE {ke:.3e} J (peak of the 1000-step samples {ke_peak:.3e} J, ratio {:.1e}: {}); coordination number 2*contacts/N = {z:.3} (with walls {:.3})",
        if substeps == settle { ", all 1e-5 s" } else { ": some shorter than 1e-5 s, the fastest particle exceeded IMPACT_SPEED / 2" },
        ke / ke_peak,
        if loaded.is_some() {
            "started from a settled bed"
        } else if ke < 1e-3 * ke_peak {
            "decayed"
        } else {
            "NOT decayed: settle longer"
        },
        (2 * last.contacts + last.wall_contacts) as f64 / n as f64
    );

    if let (Some(path), None) = (&state, &loaded) {
        save_state(path, &scene).unwrap_or_else(|e| panic!("BENCH_STATE {path}: {e}"));
        println!("state: saved the settled bed to {path}");
    }

    // Timed blocks.
    let mut rates = Vec::new();
    let mut cpu_rates = Vec::new();
    let mut end = last;
    for b in 0..blocks {
        let (start, cpu_start) = (Instant::now(), cpu_seconds());
        let (report, taken) = run(&mut scene, block, k);
        let seconds = start.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - cpu_start;
        let rate = (n * taken) as f64 / seconds;
        rates.push(rate);
        cpu_rates.push((n * taken) as f64 / cpu);
        end = report;
        println!(
            "block {}: {block} steps ({taken} sub-steps) in {seconds:.3} s = {rate:.4e} particle-steps/s ({:.3} us per particle-step); CPU {cpu:.3} s ({:.4e} particle-steps per CPU second); KE {:.3e} J, Z = {:.3}",
            b + 1,
            1e6 / rate,
            (n * taken) as f64 / cpu,
            report.kinetic_energy,
            2.0 * report.contacts as f64 / n as f64
        );
    }
    let rss = peak_rss_kib();
    let median_rate = median(&rates);
    println!(
        "peak RSS (VmHWM): {} KiB = {:.1} MiB ({:.0} bytes per particle)",
        rss.unwrap_or(0),
        rss.unwrap_or(0) as f64 / 1024.0,
        rss.unwrap_or(0) as f64 * 1024.0 / n as f64
    );
    // One line for scripts (benches/peers/run reads it).
    println!(
        "RESULT code=dem scene={} N={} particle_steps_per_s={:.4e} us_per_particle_step={:.4} per_cpu_second={:.4e} coordination={:.3} ke={:.3e} peak_rss_mib={:.1}",
        bed.name(),
        n,
        median_rate,
        1e6 / median_rate,
        median(&cpu_rates),
        2.0 * end.contacts as f64 / n as f64,
        end.kinetic_energy,
        rss.unwrap_or(0) as f64 / 1024.0
    );
}
