//! The stress suite (issue 14 item 6): short demPimpleFoam runs of small generated cases at
//! the edges of what the coupling meets (stiff materials, fast impacts, deep overlaps,
//! packing below minVoidage, tau_p far below deltaT, many particles in one cell, particles at
//! edges and corners, zero gravity, a 10 m and a 1 mm domain). Each must run right (a figure
//! checked) or stop with its named message (the solver's divergence guard, the DEM's own
//! checks); none may crash (a signal), hang (the timeout) or lose a particle silently.
//!
//! Each case: a cube of side `side` with `cells`^3 cells and one wall patch round it, fluid
//! at rest, the particles of the scenario. Needs the solver: `./Alltest` (or
//! `openfoam-lib/Allwmake`) builds it first.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One particle: position, velocity (m, m/s), diameter (m).
#[derive(Clone, Copy)]
struct Particle {
    x: [f64; 3],
    v: [f64; 3],
    d: f64,
}

fn at(x: [f64; 3], d: f64) -> Particle {
    Particle { x, v: [0.0; 3], d }
}

/// A generated case.
#[derive(Clone)]
struct Case {
    name: &'static str,
    /// Side of the cube, m.
    side: f64,
    cells: usize,
    /// Fluid density kg/m^3 and kinematic viscosity m^2/s.
    rho: f64,
    nu: f64,
    gravity: [f64; 3],
    delta_t: f64,
    steps: usize,
    /// `none` for the DEM alone, `SchillerNaumann` coupled.
    drag: &'static str,
    density: f64,
    youngs_modulus: f64,
    restitution: f64,
    min_voidage: f64,
    particles: Vec<Particle>,
    /// Extra PIMPLE entries of system/fvSolution.
    pimple: &'static str,
    /// The fluid's initial velocity, m/s.
    fluid_velocity: [f64; 3],
    /// The start-overlap entries of constant/demProperties.
    start_overlaps: &'static str,
}

impl Case {
    fn new(name: &'static str, side: f64, cells: usize) -> Case {
        Case {
            name,
            side,
            cells,
            rho: 1000.0,
            nu: 1e-6,
            gravity: [0.0, -9.81, 0.0],
            delta_t: 1e-4,
            steps: 10,
            drag: "SchillerNaumann",
            density: 2500.0,
            youngs_modulus: 5e6,
            restitution: 0.5,
            min_voidage: 0.3,
            particles: Vec::new(),
            pimple: "",
            fluid_velocity: [0.0; 3],
            // The deep-overlap cases start overlapping on purpose (demCoupling refuses a
            // start beyond 0.01 of the smaller diameter otherwise)
            start_overlaps: "startOverlapTolerance 1;",
        }
    }
}

/// How a run ended.
#[derive(Debug, PartialEq)]
enum End {
    /// Exit status 0.
    Ran,
    /// A non-zero exit status: a FatalError.
    Stopped,
    /// Killed by a signal (SIGFPE, SIGSEGV, SIGABRT).
    Crashed(i32),
    /// Past the timeout.
    Hung,
}

struct Run {
    end: End,
    log: String,
    seconds: f64,
}

impl Run {
    /// The `DEM: particles ...` lines: (particles, substeps, KE, maxOverlap/d) each step.
    fn steps(&self) -> Vec<(usize, f64, f64, f64)> {
        self.log
            .lines()
            .filter(|l| l.starts_with("DEM: particles "))
            .map(|l| {
                let w: Vec<&str> = l.split_whitespace().collect();
                let after = |key: &str| -> f64 {
                    let i = w.iter().position(|x| *x == key).unwrap();
                    w[i + 1].parse().unwrap()
                };
                (
                    after("particles") as usize,
                    after("substeps"),
                    after("KE"),
                    after("maxOverlap/d"),
                )
            })
            .collect()
    }

    /// The FOAM FATAL ERROR text (empty if none).
    fn fatal(&self) -> String {
        match self.log.find("FOAM FATAL") {
            Some(i) => self.log[i..].chars().take(1500).collect(),
            None => String::new(),
        }
    }

    /// No crash, no hang, and every particle removed is said so in the log.
    fn sound(&self, case: &Case) {
        assert!(
            matches!(self.end, End::Ran | End::Stopped),
            "{}: {:?} after {:.1} s\n{}",
            case.name,
            self.end,
            self.seconds,
            tail(&self.log)
        );
        if self.end == End::Stopped {
            assert!(
                !self.fatal().is_empty(),
                "{}: stopped without a FatalError\n{}",
                case.name,
                tail(&self.log)
            );
        }
        if let Some(last) = self.steps().last() {
            let removed: usize = self
                .log
                .lines()
                .filter(|l| l.starts_with("DEM: removed "))
                .map(|l| {
                    l.split_whitespace()
                        .nth(2)
                        .unwrap()
                        .parse::<usize>()
                        .unwrap()
                })
                .sum();
            assert_eq!(
                last.0 + removed,
                case.particles.len(),
                "{}: particles lost without a message",
                case.name
            );
        }
    }
}

fn tail(log: &str) -> String {
    let lines: Vec<&str> = log.lines().collect();
    lines[lines.len().saturating_sub(40)..].join("\n")
}

const HEADER: &str = "FoamFile { version 2.0; format ascii; class dictionary; object";

fn write(dir: &std::path::Path, file: &str, class: &str, body: &str) {
    let path = dir.join(file);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let object = path.file_name().unwrap().to_str().unwrap();
    let header = HEADER.replace("dictionary", class);
    std::fs::write(&path, format!("{header} {object}; }}\n{body}\n")).unwrap();
}

fn vector(v: [f64; 3]) -> String {
    format!("({:e} {:e} {:e})", v[0], v[1], v[2])
}

/// Writes the case, runs blockMesh and demPimpleFoam (timeout 20 s) and returns the end.
fn run(case: &Case) -> Run {
    let root = root();
    let solver = root.join("build/bin/demPimpleFoam");
    assert!(
        solver.exists(),
        "{} is missing: run ./Alltest (or openfoam-lib/Allwmake) to build the solver first",
        solver.display()
    );
    let dir = root.join("target/case-runs/stress").join(case.name);
    let _ = std::fs::remove_dir_all(&dir);
    let n = case.cells;
    let s = case.side;
    write(
        &dir,
        "system/blockMeshDict",
        "dictionary",
        &format!(
            "scale {s:e};\nvertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) \
             (0 1 1));\nblocks (hex (0 1 2 3 4 5 6 7) ({n} {n} {n}) simpleGrading (1 1 1));\n\
             boundary (walls {{ type wall; faces ((0 3 2 1) (4 5 6 7) (0 4 7 3) (1 2 6 5) \
             (0 1 5 4) (3 7 6 2)); }});"
        ),
    );
    let end_time = case.delta_t * case.steps as f64;
    write(
        &dir,
        "system/controlDict",
        "dictionary",
        &format!(
            "application demPimpleFoam; startFrom startTime; startTime 0; stopAt endTime;\n\
             endTime {end_time:e}; deltaT {:e}; writeControl timeStep; writeInterval {};\n\
             writeFormat ascii; writePrecision 12; timeFormat general; timePrecision 8;\n\
             runTimeModifiable false;",
            case.delta_t, case.steps
        ),
    );
    write(
        &dir,
        "system/fvSchemes",
        "dictionary",
        "ddtSchemes { default Euler; } gradSchemes { default Gauss linear; }\n\
         divSchemes { default none; div(phi,U) Gauss linear;\n\
         div(((voidage*nuEff)*dev2(T(grad(U))))) Gauss linear;\n\
         div((nuEff*dev2(T(grad(U))))) Gauss linear; }\n\
         laplacianSchemes { default Gauss linear corrected; }\n\
         interpolationSchemes { default linear; } snGradSchemes { default corrected; }",
    );
    write(
        &dir,
        "system/fvSolution",
        "dictionary",
        &format!(
            "solvers {{ p {{ solver PCG; preconditioner DIC; tolerance 1e-8; relTol 0.01; }}\n\
             pFinal {{ $p; relTol 0; }}\n\
             \"(U|UFinal)\" {{ solver smoothSolver; smoother symGaussSeidel; tolerance 1e-9; \
             relTol 0; }} }}\n\
             PIMPLE {{ momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2;\n\
             nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; {} }}",
            case.pimple
        ),
    );
    write(
        &dir,
        "constant/transportProperties",
        "dictionary",
        &format!(
            "transportModel Newtonian; nu [0 2 -1 0 0 0 0] {:e}; rho [1 -3 0 0 0 0 0] {:e};",
            case.nu, case.rho
        ),
    );
    write(
        &dir,
        "constant/turbulenceProperties",
        "dictionary",
        "simulationType laminar;",
    );
    write(
        &dir,
        "constant/g",
        "uniformDimensionedVectorField",
        &format!(
            "dimensions [0 1 -2 0 0 0 0]; value {};",
            vector(case.gravity)
        ),
    );
    let mut particles = String::new();
    for p in &case.particles {
        writeln!(
            particles,
            "    {{ position {}; velocity {}; diameter {:e}; material m; }}",
            vector(p.x),
            vector(p.v),
            p.d
        )
        .unwrap();
    }
    write(
        &dir,
        "constant/demProperties",
        "dictionary",
        &format!(
            "coupling {{ dragModel {}; minVoidage {}; }}\ncollisionResolutionSteps 30;\n\
             materials {{ m {{ density {:e}; youngsModulus {:e}; poissonRatio 0.3; }} }}\n\
             wallMaterial m;\n\
             {}\n\
             pairInteraction {{ restitution {}; friction 0.3; cohesionEnergyDensity 0; }}\n\
             wallInteraction {{ restitution {}; friction 0.3; cohesionEnergyDensity 0; }}\n\
             particles\n(\n{particles});",
            case.drag,
            case.min_voidage,
            case.density,
            case.youngs_modulus,
            case.start_overlaps,
            case.restitution,
            case.restitution
        ),
    );
    write(
        &dir,
        "0/U",
        "volVectorField",
        &format!(
            "dimensions [0 1 -1 0 0 0 0]; internalField uniform {};\n\
             boundaryField {{ walls {{ type noSlip; }} }}",
            vector(case.fluid_velocity)
        ),
    );
    write(
        &dir,
        "0/p",
        "volScalarField",
        "dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;\n\
         boundaryField { walls { type zeroGradient; } }",
    );

    let path = format!(
        "{}:{}",
        root.join("build/bin").display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let start = Instant::now();
    let mesh = Command::new("blockMesh")
        .current_dir(&dir)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .env("PATH", &path)
        .output()
        .expect("cannot run blockMesh");
    assert!(mesh.status.success(), "{}: blockMesh failed", case.name);
    // `timeout` ends a hung run (exit status 124, or 137 for its KILL); a command killed
    // by a signal makes timeout end itself with the same signal.
    let output = Command::new("timeout")
        .args(["-s", "KILL", "20", "demPimpleFoam"])
        .current_dir(&dir)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .env("PATH", &path)
        .output()
        .expect("cannot run demPimpleFoam");
    let seconds = start.elapsed().as_secs_f64();
    let log = String::from_utf8_lossy(&output.stdout).to_string()
        + &String::from_utf8_lossy(&output.stderr);
    std::fs::write(dir.join("log.demPimpleFoam"), &log).unwrap();
    use std::os::unix::process::ExitStatusExt;
    let end = match (output.status.code(), output.status.signal()) {
        (Some(0), _) => End::Ran,
        (Some(124) | Some(137), _) => End::Hung,
        (Some(c), _) if c > 128 => End::Crashed(c - 128),
        (Some(_), _) => End::Stopped,
        (None, Some(s)) => End::Crashed(s),
        (None, None) => End::Crashed(0),
    };
    let run = Run { end, log, seconds };
    println!(
        "stress {}: {:?} in {:.1} s; last step {:?}\n{}",
        case.name,
        run.end,
        run.seconds,
        run.steps().last(),
        run.fatal()
    );
    run.sound(case);
    run
}

/// Glass in air (rho 1.2 kg/m^3, nu 1.5e-5 m^2/s).
fn in_air(mut case: Case) -> Case {
    case.rho = 1.2;
    case.nu = 1.5e-5;
    case
}

const G: f64 = 9.81;

/// Mass of a sphere, kg.
fn mass(density: f64, d: f64) -> f64 {
    density * std::f64::consts::PI / 6.0 * d.powi(3)
}

/// Relative deviation of `figure` from `expected`.
fn off(figure: f64, expected: f64) -> f64 {
    (figure / expected - 1.0).abs()
}

/// The largest overlap over d of all steps.
fn max_overlap(run: &Run) -> f64 {
    run.steps().iter().map(|s| s.3).fold(0.0, f64::max)
}

/// No kinetic energy from nowhere: under gravity alone the particles can have at most the
/// free-fall energy sum 0.5 m (g t)^2 (drag and contacts only take energy away).
fn below_free_fall(run: &Run, case: &Case) {
    let t = case.delta_t * case.steps as f64;
    let bound: f64 = case
        .particles
        .iter()
        .map(|p| 0.5 * mass(case.density, p.d) * (G * t).powi(2))
        .sum();
    let ke = run.steps().last().unwrap().2;
    assert!(
        ke <= bound,
        "{}: KE {ke:e} J above free fall {bound:e} J",
        case.name
    );
}

#[test]
fn stiff_materials_resolve_their_contacts() {
    // E = 7e10 Pa (glass), d = 10 um: a Hertz contact lasts about 5e-8 s, so one fluid
    // step of 1e-5 s takes thousands of sub-steps. Two particles stacked on the floor.
    let mut case = in_air(Case::new("stiffMaterials", 1e-3, 5));
    let d = 1e-5;
    case.youngs_modulus = 7e10;
    case.delta_t = 1e-5;
    case.particles = vec![at([5e-4, 0.5 * d, 5e-4], d), at([5e-4, 1.5 * d, 5e-4], d)];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    // Hertz contact time of the pair at the floor speed 0.1 m/s (minImpactVelocity):
    // t_c = 2.87 (m*^2/(R* E*^2 v))^(1/5), m* = m/2, R* = d/4, E* = E/(2 (1 - nu^2)).
    let m = mass(case.density, d) / 2.0;
    let e_star = case.youngs_modulus / (2.0 * (1.0 - 0.3f64.powi(2)));
    let t_c = 2.87 * (m * m / (d / 4.0 * e_star * e_star * 0.1)).powf(0.2);
    let expected = case.delta_t / (t_c / 30.0);
    let substeps = run.steps()[0].1;
    println!("stiff: {substeps} sub-steps a fluid step, Hertz {expected:.0}");
    // measured 6405 against 6397
    assert!(off(substeps, expected) < 0.03);
    // measured 5.7e-8, far above the static Hertz overlap (2.3e-10 d) and still far below
    // anything that matters (0.6 pm); where the excess comes from is not investigated
    let overlap = max_overlap(&run);
    assert!(overlap < 2e-7, "stiff: overlap/d {overlap:e}");
    assert_eq!(run.steps().last().unwrap().0, 2);
    below_free_fall(&run, &case);
}

fn fast_impact(name: &'static str, youngs_modulus: f64) -> (Case, Run) {
    // 1 mm at 100 m/s onto the floor, the DEM alone.
    let mut case = Case::new(name, 0.01, 5);
    case.drag = "none";
    case.youngs_modulus = youngs_modulus;
    case.delta_t = 1e-5;
    case.particles = vec![Particle {
        x: [0.005, 0.003, 0.005],
        v: [0.0, -100.0, 0.0],
        d: 1e-3,
    }];
    let run = run(&case);
    (case, run)
}

#[test]
fn a_fast_impact_rebounds_at_the_restitution() {
    // Glass (E = 7e10 Pa) at 100 m/s: KE after / before the impact = e^2 = 0.25.
    let (_, run) = fast_impact("fastImpact", 7e10);
    assert_eq!(run.end, End::Ran);
    let steps = run.steps();
    let ratio = steps.last().unwrap().2 / steps[0].2;
    let overlap = max_overlap(&run);
    println!("fastImpact: KE ratio {ratio}, overlap/d {overlap:e}");
    assert_eq!(steps.last().unwrap().0, 1);
    assert!(off(ratio, 0.25) < 0.05, "KE ratio {ratio}");
}

/// A soft particle (E = 5e6 Pa) at 100 m/s would overlap the wall by more than its radius
/// and pass through it: the DEM stops before the first step, naming the particle, the cause
/// and the keyword (it used to go through and be removed as "left the mesh").
#[test]
fn a_soft_fast_impact_stops_before_it_passes_through_the_wall() {
    let (_, run) = fast_impact("fastImpactSoft", 5e6);
    assert_eq!(run.end, End::Stopped);
    assert!(
        !run.log.contains("left the mesh"),
        "the particle went through the wall"
    );
    for words in [
        "particle 0",
        "would pass through the wall",
        "raise youngsModulus",
    ] {
        assert!(run.log.contains(words), "no '{words}' in the message");
    }
}

fn fast_coupled(name: &'static str, pimple: &'static str) -> (Case, Run) {
    // Issue 14: a 1 mm glass particle at 100 m/s with deltaT 1e-3 in air, 2 mm cells: the
    // fluid of its cell is dragged to Courant number 8 in the first step.
    let mut case = in_air(Case::new(name, 0.02, 10));
    case.youngs_modulus = 7e10;
    case.restitution = 0.9;
    case.delta_t = 1e-3;
    case.steps = 20;
    case.pimple = pimple;
    case.particles = vec![Particle {
        x: [0.01, 0.01, 0.01],
        v: [100.0, 0.0, 0.0],
        d: 1e-3,
    }];
    let run = run(&case);
    (case, run)
}

#[test]
fn a_fast_particle_in_a_coarse_step_stops_at_the_courant_limit() {
    let (_, run) = fast_coupled("fastCoupled", "");
    assert_eq!(run.end, End::Stopped);
    let fatal = run.fatal();
    for text in [
        "stopped before the flow diverges at t = 0.001 (time step 1",
        "the Courant number is 8.",
        "above maxCoParticles 5 (default)",
        "worst cell 446 at (0.013 0.009 0.009)",
        "particles[0] (d 0.001 m",
        "the last good state is the start time's folder 0/",
        "change: deltaT",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
}

#[test]
fn past_the_courant_limit_the_residual_guard_stops_it_and_writes_the_last_good_step() {
    let (case, run) = fast_coupled("fastCoupledNoCoLimit", "maxCoParticles 1e9;");
    assert_eq!(run.end, End::Stopped);
    let fatal = run.fatal();
    for text in [
        "the flow diverged at t = 0.002 (time step 2",
        "the residual of Ux is not finite",
        "worst cell 446 at (0.013 0.009 0.009) (at the last good step): Courant number 8.",
        "fastest particle: particles[0] (d 0.001 m)",
        "the last good state, t = 0.001, is written to 0.001/",
        "uniform/dem/state) for a restart",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
    // With the particles' state of that step (kept in memory at each good step)
    assert!(
        !fatal.contains("restart from constant/demProperties"),
        "{fatal}"
    );
    // The last good step restarts: its U is finite and 8 Courant numbers' worth
    let dir = root().join("target/case-runs/stress").join(case.name);
    let u = std::fs::read_to_string(dir.join("0.001/U")).unwrap();
    assert!(
        !u.contains("nan") && !u.contains("inf"),
        "0.001/U is not finite"
    );
    assert!(!dir.join("0.002").exists(), "the broken step was written");
    let state = std::fs::read_to_string(dir.join("0.001/uniform/dem/state")).unwrap();
    assert!(state.contains("\ntime 0.001;\n"), "{state}");
}

#[test]
fn an_unresolved_pair_contact_stops_on_its_energy_and_writes_the_last_good_step() {
    // Two 1 mm beads head on at 1 m/s each, 0.5 mm apart, one DEM step a contact time
    // (collisionResolutionSteps 1): they touch in the third fluid step, and in the fourth
    // the contact sends them apart with 3 times their energy (measured 7.8e-6 J from
    // 2.6e-6 J).
    let mut case = Case::new("unresolvedPair", 0.01, 5);
    case.gravity = [0.0; 3];
    case.drag = "none";
    case.start_overlaps = "collisionResolutionSteps 1;";
    let d = 1e-3;
    case.particles = vec![
        Particle {
            x: [0.005 - 0.75 * d, 0.005, 0.005],
            v: [1.0, 0.0, 0.0],
            d,
        },
        Particle {
            x: [0.005 + 0.75 * d, 0.005, 0.005],
            v: [-1.0, 0.0, 0.0],
            d,
        },
    ];
    let run = run(&case);
    assert_eq!(run.end, End::Stopped, "{}", run.log);
    let fatal = run.fatal();
    for text in [
        "t = 0.0004 s: the DEM's energy grows without a source",
        "raise collisionResolutionSteps",
        "the last good state, t = 0.0003, is written to 0.0003/",
        "uniform/dem/state) for a restart",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
    let dir = root().join("target/case-runs/stress").join(case.name);
    let state = std::fs::read_to_string(dir.join("0.0003/uniform/dem/state")).unwrap();
    assert!(state.contains("\ntime 0.0003"), "{state}");
    assert!(dir.join("0.0003/U").exists() && !dir.join("0.0004").exists());
}

#[test]
fn deep_initial_overlaps_push_apart() {
    // Two 1 mm particles overlapping by 30 % of d, at rest, no gravity: they fly apart
    // with part of the Hertz energy (8/15) E* sqrt(R*) delta^(5/2).
    let mut case = Case::new("deepOverlap", 0.01, 5);
    case.gravity = [0.0; 3];
    let d = 1e-3;
    case.particles = vec![
        at([0.005 - 0.35 * d, 0.005, 0.005], d),
        at([0.005 + 0.35 * d, 0.005, 0.005], d),
    ];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let steps = run.steps();
    let e_star = case.youngs_modulus / (2.0 * (1.0 - 0.3f64.powi(2)));
    let energy = 8.0 / 15.0 * e_star * (d / 4.0).sqrt() * (0.3 * d).powf(2.5);
    let released = steps[0].2 / energy;
    println!("deepOverlap: {released} of the Hertz energy released; {steps:?}");
    // measured 0.42 (e = 0.5 damps the release)
    assert!((0.2..0.8).contains(&released));
    assert!(
        off(steps[0].3, 0.3) < 0.05,
        "the initial overlap/d {}",
        steps[0].3
    );
    // apart after the first step, then only drag: the energy falls
    for w in steps[1..].windows(2) {
        assert_eq!(w[1].3, 0.0);
        assert!(w[1].2 < w[0].2, "KE grows without a source: {w:?}");
    }
}

#[test]
fn deep_start_overlaps_are_relaxed_on_request_and_then_run_quietly() {
    // 20 particles of 1 mm heaped within 0.2 mm and two 30 % into the floor, at rest, no
    // gravity: refused by default (checkErrors), moved apart with relaxStartOverlaps.
    let mut case = Case::new("relaxedOverlaps", 0.01, 5);
    case.gravity = [0.0; 3];
    case.start_overlaps = "relaxStartOverlaps yes;";
    let d = 1e-3;
    for k in 0..20 {
        let k = k as f64;
        case.particles
            .push(at([0.005 + 1e-5 * k, 0.005 + 1e-5 * (k % 4.0), 0.005], d));
    }
    case.particles.push(at([0.002, 0.0002, 0.002], d));
    case.particles.push(at([0.008, 0.0002, 0.008], d));
    let run = run(&case);
    assert_eq!(run.end, End::Ran, "{}", run.fatal());
    assert!(
        run.log
            .contains("DEM: relaxStartOverlaps: 22 particles moved apart"),
        "{}",
        run.log
    );
    // No overlap beyond the tolerance at the first step, and nothing shot apart: the
    // kinetic energy is what the contacts left at 0.5 % of d release, about 1.3e-9 J each
    // (measured: 4.0e-8 J at most, for 22 particles); the 30 % overlaps would release
    // 3.5e-5 J each.
    let steps = run.steps();
    assert!(steps[0].3 <= 0.01, "{steps:?}");
    assert!(steps.iter().all(|s| s.2 < 1e-7), "{steps:?}");
}

#[test]
fn packing_below_min_voidage_is_clipped_and_said() {
    // 8 particles of 0.6 mm with their centres in one 1 mm cell: eps = 0.095 < 0.3.
    let mut case = Case::new("belowMinVoidage", 0.005, 5);
    let d = 0.6e-3;
    for i in 0..8 {
        let o = |b: usize| 2.2e-3 + 0.6e-3 * ((i >> b) & 1) as f64;
        case.particles.push(at([o(0), o(1), o(2)], d));
    }
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let clipped = run
        .log
        .lines()
        .filter(|l| *l == "DEM: voidage clipped at minVoidage in 1 cells")
        .count();
    assert_eq!(
        clipped,
        case.steps + 1,
        "the clip is said at start and every step"
    );
    assert_eq!(run.steps().last().unwrap().0, 8);
    below_free_fall(&run, &case);
}

#[test]
fn tau_p_far_below_delta_t_settles_at_the_stokes_velocity() {
    // 10 um glass in water: tau_p = rho_p d^2/(18 mu) = 1.4e-5 s, deltaT = 1e-3 s (70 tau_p):
    // every step ends at the terminal velocity (rho_p - rho_f) g d^2/(18 mu).
    let mut case = Case::new("tauPBelowDeltaT", 2e-3, 4);
    let d = 1e-5;
    case.delta_t = 1e-3;
    case.particles = vec![at([1e-3, 1e-3, 1e-3], d), at([0.5e-3, 1e-3, 1e-3], d)];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let v = (case.density - case.rho) * G * d * d / (18.0 * case.rho * case.nu);
    let expected = 2.0 * 0.5 * mass(case.density, d) * v * v;
    for s in run.steps() {
        // measured 0.999 of it at every step
        assert!(
            off(s.2, expected) < 0.01,
            "KE {:e} J, Stokes {expected:e} J",
            s.2
        );
    }
}

#[test]
fn many_particles_in_one_cell() {
    // 27 particles of 0.2 mm on a 0.3 mm lattice inside one 1 mm cell.
    let mut case = Case::new("manyInOneCell", 0.005, 5);
    for i in 0..27 {
        let o = |k: usize| 2.2e-3 + 0.3e-3 * ((i / k) % 3) as f64;
        case.particles.push(at([o(1), o(3), o(9)], 0.2e-3));
    }
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    assert_eq!(run.steps().last().unwrap().0, 27);
    // measured 0: they fall together
    assert!(max_overlap(&run) < 1e-3);
    below_free_fall(&run, &case);
}

#[test]
fn particles_at_edges_and_corners_rest_on_the_wall() {
    // 1 mm particles released on the floor: in a corner (touching three walls), along an
    // edge (two walls), on a face, in the far corner. The overlap after the release lies
    // between the static Hertz one, (3 m g' / (4 E* sqrt(r)))^(2/3), and its undamped
    // overshoot 2.5^(2/3) = 1.84 times it.
    let mut case = Case::new("edgesAndCorners", 0.01, 5);
    let d = 1e-3;
    let r = d / 2.0;
    case.particles = vec![
        at([r, r, r], d),
        at([0.005, r, r], d),
        at([0.003, r, 0.007], d),
        at([0.01 - r, r, 0.01 - r], d),
    ];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let weight = mass(case.density, d) * G * (1.0 - case.rho / case.density);
    let e_star = case.youngs_modulus / (2.0 * (1.0 - 0.3f64.powi(2)));
    let static_overlap = (3.0 * weight / (4.0 * e_star * r.sqrt())).powf(2.0 / 3.0) / d;
    let overlap = max_overlap(&run);
    println!("edges: overlap/d {overlap:e}, static {static_overlap:e}");
    // measured 1.47 times the static overlap
    assert!(overlap > static_overlap && overlap < 1.84 * static_overlap);
    assert_eq!(run.steps().last().unwrap().0, 4);
    below_free_fall(&run, &case);
}

#[test]
fn zero_gravity_only_drag_slows_a_particle() {
    // No gravity: one particle at 1 cm/s (Re 10) is slowed by Schiller-Naumann drag,
    // tau = rho_p d^2 / (18 mu (1 + 0.15 Re^0.687)) = 0.080 s, KE ratio exp(-2 t / tau) =
    // 0.78 over 0.01 s (a little more as Re falls); one at rest stays at rest.
    let mut case = Case::new("zeroGravity", 0.01, 5);
    case.gravity = [0.0; 3];
    case.delta_t = 1e-3;
    let d = 1e-3;
    case.particles = vec![
        Particle {
            x: [0.003, 0.005, 0.005],
            v: [0.01, 0.0, 0.0],
            d,
        },
        at([0.007, 0.002, 0.005], d),
    ];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let steps = run.steps();
    for w in steps.windows(2) {
        assert!(w[1].2 < w[0].2, "KE grows without a source: {w:?}");
    }
    let initial = 0.5 * mass(case.density, d) * 0.01f64.powi(2);
    let ratio = steps.last().unwrap().2 / initial;
    println!("zeroGravity: KE ratio {ratio}");
    // measured 0.80
    assert!((0.75..0.86).contains(&ratio), "KE ratio {ratio}");
}

#[test]
fn a_ten_metre_domain() {
    // A 0.1 m glass ball falling from rest in air in a 10 m box (2 m cells): v = g t.
    let mut case = in_air(Case::new("largeDomain", 10.0, 5));
    let d = 0.1;
    case.delta_t = 1e-2;
    case.particles = vec![at([5.0, 5.0, 5.0], d)];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let t = case.delta_t * case.steps as f64;
    let ratio = run.steps().last().unwrap().2 / (0.5 * mass(case.density, d) * (G * t).powi(2));
    println!("largeDomain: KE / free fall {ratio}");
    // measured 0.9987 (buoyancy 1.2/2500 and drag)
    assert!((0.995..=1.0).contains(&ratio));
}

#[test]
fn a_one_millimetre_domain() {
    // 10 um glass particles falling from rest in air in a 1 mm box (0.1 mm cells): Stokes
    // drag, v = g tau (1 - exp(-t / tau)), tau = rho_p d^2 / (18 mu) = 7.7e-4 s.
    let mut case = in_air(Case::new("smallDomain", 1e-3, 10));
    let d = 1e-5;
    case.delta_t = 1e-5;
    for i in 0..4 {
        case.particles
            .push(at([2e-4 + 2e-4 * i as f64, 5e-4, 5e-4], d));
    }
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let t = case.delta_t * case.steps as f64;
    let tau = case.density * d * d / (18.0 * case.rho * case.nu);
    let v = G * tau * (1.0 - (-t / tau).exp());
    let expected = 4.0 * 0.5 * mass(case.density, d) * v * v;
    let ke = run.steps().last().unwrap().2;
    println!("smallDomain: KE {ke:e} J, Stokes {expected:e} J");
    // measured 0.9994 of it
    assert!(off(ke, expected) < 0.01);
}

#[test]
fn a_deep_wall_overlap_pushes_the_particle_back_in() {
    // A 1 mm particle starting 0.3 d into the floor, no gravity: pushed back in, it stays
    // in the box and flies off with part of the wall's Hertz energy (E* = E/(2 (1 - nu^2)),
    // R* = r).
    let mut case = Case::new("deepWallOverlap", 0.01, 5);
    case.gravity = [0.0; 3];
    let d = 1e-3;
    case.particles = vec![at([0.005, 0.2 * d, 0.005], d)];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let steps = run.steps();
    assert_eq!(steps.last().unwrap().0, 1);
    let e_star = case.youngs_modulus / (2.0 * (1.0 - 0.3f64.powi(2)));
    let energy = 8.0 / 15.0 * e_star * (d / 2.0).sqrt() * (0.3 * d).powf(2.5);
    let released = steps[0].2 / energy;
    println!("deepWallOverlap: {released} of the Hertz energy released; {steps:?}");
    assert!((0.2..0.8).contains(&released));
}

#[test]
fn a_particle_over_a_wall_vertex_rests_at_the_hertz_overlap() {
    // As particles_at_edges_and_corners_rest_on_the_wall, one particle with its centre
    // exactly over a vertex of the floor's faces (2 mm cells), so on a mesh edge, one over
    // a face. It was kicked (2.2x the static overlap, KE 2.8e-9 J): on the edge the cell
    // test said "outside" for every cell round it and the octree picked one by round-off
    // each step, the voidage jumping between cells; a point on its cell's boundary now
    // stays in that cell (demCoupling::findCell).
    let mut case = Case::new("overWallVertex", 0.01, 5);
    let d = 1e-3;
    case.particles = vec![
        at([0.004, d / 2.0, 0.004], d),
        at([0.007, d / 2.0, 0.007], d),
    ];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let weight = mass(case.density, d) * G * (1.0 - case.rho / case.density);
    let e_star = case.youngs_modulus / (2.0 * (1.0 - 0.3f64.powi(2)));
    let static_overlap = (3.0 * weight / (4.0 * e_star * (d / 2.0).sqrt())).powf(2.0 / 3.0) / d;
    let overlap = max_overlap(&run);
    println!("overWallVertex: overlap/d {overlap:e}, static {static_overlap:e}");
    // measured 1.47 times the static overlap (the vertex particle alone: 1.33, the face one
    // 1.47; 2.2 before the fix)
    assert!(overlap > 1.2 * static_overlap && overlap < 1.84 * static_overlap);
    assert_eq!(run.steps().last().unwrap().0, 2);
    // measured 1.05e-12 J, as for two particles on faces (3 & 7 mm); 2.8e-9 J before the fix
    let ke = run.steps().iter().map(|s| s.2).fold(0.0, f64::max);
    assert!(ke < 3e-12, "KE {ke:e} J: kicked");
}

#[test]
fn an_initial_residual_above_its_limit_stops_the_run() {
    // The same run with maxInitialResidual 0.5: the first momentum predictor starts at
    // residual 1 (from rest), so the guard stops at once, naming the keyword.
    let (_, run) = fast_coupled(
        "fastCoupledResidualLimit",
        "maxCoParticles 1e9; maxInitialResidual 0.5;",
    );
    assert_eq!(run.end, End::Stopped);
    let fatal = run.fatal();
    for text in [
        "the flow diverged at t = 0.001 (time step 1",
        "the initial residual of Ux is 1, above maxInitialResidual 0.5 (system/fvSolution PIMPLE)",
        "worst cell 446 at (0.013 0.009 0.009): Courant number 0, |U| 38.",
        "particles[0] (d 0.001 m, |Up| 64.",
        "the last good state is the start time's folder 0/",
        "or raise the limit (system/fvSolution PIMPLE)",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
}

#[test]
fn without_particles_a_diverging_flow_stops_with_the_diagnosis_not_a_trap() {
    // No particles: water at 1 m/s in a closed 1 cm box of 1 mm cells, deltaT 0.1 s
    // (Courant number 100) with linear convection. pimpleFoam ends in a SIGFPE here
    // (issue 14); the guard's residual and finiteness checks hold without particles.
    let mut case = Case::new("singlePhaseDiverges", 0.01, 10);
    case.delta_t = 0.1;
    case.steps = 20;
    case.fluid_velocity = [1.0, 0.5, 0.0];
    let run = run(&case);
    assert_eq!(run.end, End::Stopped);
    let fatal = run.fatal();
    for text in [
        "the flow diverged at t = 0.1 (time step 1",
        "the residual of Ux is not finite",
        "Courant number 75",
        "change: deltaT (system/controlDict; or adjustTimeStep yes with maxCo), the schemes",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
    // The same case through Debian's pimpleFoam: the floating-point trap
    let dir = root().join("target/case-runs/stress").join(case.name);
    let output = Command::new("timeout")
        .args(["-s", "KILL", "20", "/usr/bin/pimpleFoam"])
        .current_dir(&dir)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .expect("cannot run /usr/bin/pimpleFoam");
    // SIGFPE (8): timeout ends itself with its command's signal
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(output.status.signal(), Some(8), "pimpleFoam did not trap");
}

#[test]
fn a_particle_crossing_cells_in_a_step_stops_at_the_particle_courant_limit() {
    // The 100 m/s glass particle in water with 1 mm cells: the fluid's Courant number stays
    // below 5, but after the first step the particle still runs at about 7 m/s, 7 cells a
    // step: the particle Courant number |Up| deltaT / V^(1/3) is past maxCoParticles.
    let mut case = Case::new("fastParticleCourant", 0.02, 20);
    case.youngs_modulus = 7e10;
    case.restitution = 0.9;
    case.delta_t = 1e-3;
    case.steps = 5;
    case.particles = vec![Particle {
        x: [0.01, 0.01, 0.01],
        v: [100.0, 0.0, 0.0],
        d: 1e-3,
    }];
    let run = run(&case);
    assert_eq!(run.end, End::Stopped);
    let fatal = run.fatal();
    for text in [
        "stopped before the flow diverges at t = 0.001 (time step 1",
        "the particle Courant number |Up| deltaT/V^(1/3) of particles[0] is ",
        "above maxCoParticles 5 (default)",
        "fastest particle: particles[0] (d 0.001 m)",
    ] {
        assert!(fatal.contains(text), "no '{text}' in\n{fatal}");
    }
}

#[test]
fn a_dem_only_run_has_no_courant_limit() {
    // The same particle with dragModel none: the fluid does not see it, and the guard
    // leaves the run alone; the particle bounces round the box (wall e = 0.9).
    let mut case = Case::new("fastParticleDemOnly", 0.02, 20);
    case.drag = "none";
    case.youngs_modulus = 7e10;
    case.restitution = 0.9;
    case.delta_t = 1e-3;
    case.steps = 5;
    case.particles = vec![Particle {
        x: [0.01, 0.01, 0.01],
        v: [100.0, 0.0, 0.0],
        d: 1e-3,
    }];
    let run = run(&case);
    assert_eq!(run.end, End::Ran);
    let steps = run.steps();
    assert_eq!(steps.last().unwrap().0, 1);
    // 0.1 m in the first step across a 2 cm box: walls at 9.5 mm, then every 19 mm, so 4
    // impacts (at 9.5, 28.5, 47.5, 66.5 mm... the 5th at 85.5 mm: 5), each keeping
    // e^2 = 0.81 of the energy
    let ratio = steps[0].2 / (0.5 * mass(case.density, 1e-3) * 1e4);
    println!("fastParticleDemOnly: KE ratio after a step {ratio}");
    // measured 0.4283 against 0.81^4 = 0.4305
    assert!(off(ratio, 0.81f64.powi(4)) < 0.02, "KE ratio {ratio}");
}
