//! The OpenFOAM cases, run end to end through demPimpleFoam: each case's Allrun checks its
//! figures against the reference and exits non-zero when they are off; these tests run a
//! fresh copy of each case (so a user's results in cases/ are left alone) and also check
//! the figures they print.
//!
//! They need the solver: `./Alltest` (or `openfoam-lib/Allwmake`) builds it first.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Copies cases/<name> (without results) to target/case-runs/<name>.<script> and runs
/// `script` there.
fn run_case(name: &str, script: &str, args: &[&str]) -> (bool, String) {
    run_case_in(name, script, script, args)
}

/// [`run_case`] in target/case-runs/<name>.<folder>: a second test of the same script.
fn run_case_in(name: &str, script: &str, folder: &str, args: &[&str]) -> (bool, String) {
    let root = root();
    let solver = root.join("build/bin/demPimpleFoam");
    assert!(
        solver.exists(),
        "{} is missing: run ./Alltest (or openfoam-lib/Allwmake) to build the solver first",
        solver.display()
    );
    // One folder per case and script: the tests run in parallel.
    let run = root
        .join("target/case-runs")
        .join(format!("{name}.{folder}"));
    let _ = std::fs::remove_dir_all(&run);
    std::fs::create_dir_all(&run).unwrap();
    let source = root.join("cases").join(name);
    for entry in std::fs::read_dir(&source).unwrap() {
        let entry = entry.unwrap();
        let file = entry.file_name().into_string().unwrap();
        let is_result = file.starts_with("log.")
            || file.starts_with("run.")
            || file.ends_with(".png")
            || ["VTK", "postProcessing"].contains(&file.as_str())
            || (file != "0" && file.parse::<f64>().is_ok());
        if !is_result {
            copy(&entry.path(), &run.join(&file));
        }
    }
    let output = Command::new(run.join(script))
        .args(args)
        .current_dir(&run)
        .env("DEM_ROOT", &root)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {script} of {name}: {e}"));
    let text = String::from_utf8_lossy(&output.stdout).to_string()
        + &String::from_utf8_lossy(&output.stderr);
    println!("{text}");
    (output.status.success(), text)
}

fn copy(from: &Path, to: &Path) {
    if from.is_dir() {
        std::fs::create_dir_all(to).unwrap();
        for entry in std::fs::read_dir(from).unwrap() {
            let entry = entry.unwrap();
            if entry.file_name() != "polyMesh" {
                copy(&entry.path(), &to.join(entry.file_name()));
            }
        }
    } else {
        std::fs::copy(from, to).unwrap();
    }
}

/// The number after `key` on the first line containing it.
fn figure(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("no line with '{key}'"));
    let rest = &line[line.find(key).unwrap() + key.len()..];
    let number: String = rest
        .trim_start_matches([' ', '=', ':'])
        .chars()
        .take_while(|c| c.is_ascii_digit() || "+-.eE".contains(*c))
        .collect();
    number
        .parse()
        .unwrap_or_else(|_| panic!("no number after '{key}' in '{line}'"))
}

/// The signed number just before `key` (after a blank or a parenthesis) on the first line
/// containing it.
fn percent_before(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("no line with '{key}'"));
    let head = line[..line.find(key).unwrap()].trim_end();
    let number = head.rsplit([' ', '(']).next().unwrap();
    number
        .parse()
        .unwrap_or_else(|_| panic!("no number before '{key}' in '{line}'"))
}

/// The first line that starts with `start` and contains `key`.
fn line_with<'a>(text: &'a str, start: &str, key: &str) -> &'a str {
    text.lines()
        .find(|l| l.starts_with(start) && l.contains(key))
        .unwrap_or_else(|| panic!("no line '{start} ... {key}'"))
}

/// The number after `key` on the first line that starts with `start` and contains `key`.
fn figure_of(text: &str, start: &str, key: &str) -> f64 {
    figure(line_with(text, start, key), key)
}

/// Asserts |figure| < limit; `what` says what the figure is (units included).
fn within(figure: f64, limit: f64, what: &str) {
    assert!(
        figure.abs() < limit,
        "{what}: {figure}, limit {limit} in magnitude"
    );
}

// Each limit sits at about 2-3 times the figure measured when it was set (in the comment
// beside it), the same limit as the case script's own exit code; where it is wider, the
// comment says why.

#[test]
fn settling_sphere_reaches_schiller_naumann_terminal_velocity() {
    let (ok, text) = run_case("settlingSphere", "Allrun", &[]);
    assert!(ok, "settlingSphere failed");
    let points = percent_before(&text, "point(s)");
    assert_eq!(points, 1.0, "foamToVTK did not write the one particle");
    // +0.125 %
    let error = percent_before(&text, "% from Schiller-Naumann");
    within(error, 0.3, "terminal velocity from Schiller-Naumann, %");
    // 0.125 % (the terminal velocity's bias, at the end)
    let deviation = percent_before(&text, "% of v_t) at t");
    within(deviation, 0.3, "v(t) from the one-particle ODE, % of v_t");
}

#[test]
fn bad_dem_properties_stop_with_the_keyword() {
    let (ok, text) = run_case("settlingSphere", "checkErrors", &[]);
    assert!(ok, "a broken demProperties did not stop as it should");
    let checks = [
        "missing keyword",
        "diameter -1",
        "restitution 1.5",
        "poissonRatio 0.5",
        "outside the mesh",
        "dragModel foo",
        "couplingInterval 0",
        "track id 1",
        "unknown keyword",
        "unknown particle keyword",
        "unknown coupling keyword",
        "unknown material keyword",
        "unknown interaction keyword",
        "unknown output keyword",
        "wrong type",
        "diameter 1e-30",
        "larger than the domain",
        "into a wall",
        "two at one position",
        "startOverlapTolerance -1",
        "restitutionTolerance 2",
        "steps and tolerance",
        "multiRate maybe",
        "centre on a wall",
        "200 in one cell",
        "fast soft particle",
        "kernel: correction by default",
        "kernel, undisturbedVelocity none",
        "no kernel: no correction",
    ];
    for check in checks {
        let passed = format!("PASS  {check}: ");
        assert!(
            text.lines().any(|l| l.starts_with(&passed)),
            "checkErrors: '{check}' did not stop with its keyword"
        );
    }
    // Every keyword misspelt names the keyword meant; every required one left out is named
    let count = |start: &str| text.lines().filter(|l| l.starts_with(start)).count();
    assert_eq!(count("PASS  typo "), 22, "checkErrors: typos");
    assert_eq!(
        count("PASS  missing "),
        12,
        "checkErrors: missing keywords (and wallMaterial once more)"
    );
    let failed: Vec<&str> = text.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert!(failed.is_empty(), "checkErrors: {failed:?}");
}

#[test]
fn without_particles_dem_pimple_foam_is_pimple_foam() {
    let (ok, text) = run_case("singlePhase", "Allrun", &[]);
    assert!(ok, "singlePhase failed");
    for run in ["demPimpleFoam", "demPimpleFoam.noDemProperties"] {
        let start = format!("Allrun: {run}: ");
        let solves = figure_of(&text, &start, "residual history of");
        let files = percent_before(line_with(&text, &start, "field files of"), "field files of");
        assert!(solves > 0.0 && files > 0.0, "{run}: nothing compared");
        let figures = [
            (
                "pressure drop minus pimpleFoam's:",
                "pressure drop difference, m2/s2",
            ),
            (
                "lines differing from pimpleFoam's:",
                "residual history lines differing",
            ),
            ("differing:", "field files differing"),
        ];
        for (key, what) in figures {
            assert_eq!(figure_of(&text, &start, key), 0.0, "{run}: {what}");
        }
    }
}

#[test]
fn cylinder_array_matches_sangani_acrivos() {
    let (ok, text) = run_case("cylinderArray", "Allrun", &[]);
    assert!(ok, "cylinderArray failed");
    // +0.289 % (medium mesh)
    let error = percent_before(&text, "% (tolerance");
    within(error, 0.75, "pressure gradient from Sangani & Acrivos, %");
    let lines = percent_before(&text, "pressure gradient lines,");
    assert!(lines > 0.0, "no pressure gradient lines compared");
    let differing = figure(&text, "differing from pimpleFoam's:");
    assert_eq!(
        differing, 0.0,
        "pressure gradient lines differing from pimpleFoam's"
    );
}

#[test]
fn bouncing_ball_rebounds_with_the_seed_restitution() {
    let (ok, text) = run_case("bouncingBall", "Allrun", &[]);
    assert!(ok, "bouncingBall failed");
    // -0.411 %
    let restitution = figure(&text, "worst bounce restitution error:");
    within(restitution, 1.0, "a bounce's restitution from 0.8, %");
    // -0.496 %
    let height = figure(&text, "worst rebound height error:");
    within(
        height,
        1.25,
        "a rebound height from the reference with air, %",
    );
    // -0.168 %
    let flight = figure(&text, "worst impact time error:");
    within(
        flight,
        0.5,
        "a flight's duration from the reference with air, %",
    );
}

#[test]
fn settling_velocity_across_regimes() {
    let (ok, text) = run_case("settlingSphere", "regimes", &["--quick"]);
    assert!(ok, "settlingSphere regimes failed");
    // +0.373 % (Re = 0.1)
    let error = figure(&text, "worst Schiller-Naumann error:");
    within(error, 1.0, "terminal velocity from Schiller-Naumann, %");
    // 0.377 % (Re = 0.1)
    let deviation = figure(&text, "largest deviation from the ODE:");
    within(deviation, 1.0, "v(t) from the one-particle ODE, % of v_t");
    // -2.630 %: the measured velocity follows Schiller-Naumann, so it is as far from Stokes
    // as Schiller-Naumann is (the gap, -2.992 %), give or take the limit above
    let stokes = percent_before(&text, "% from Stokes");
    let gap = figure(&text, "Schiller-Naumann - Stokes gap");
    within(
        stokes,
        gap.abs() + 1.0,
        "at Re = 0.1, terminal velocity from Stokes, %",
    );
}

#[test]
fn coupling_interval_keeps_the_terminal_velocity() {
    let (ok, text) = run_case("settlingSphere", "sweep", &["5e-3:5"]);
    assert!(ok, "settlingSphere sweep failed");
    // 0.179 %
    let error = figure(&text, "worst terminal velocity error");
    within(
        error,
        0.45,
        "couplingInterval 5: terminal velocity error, %",
    );
    // 0.200 %
    let deviation = figure(&text, "worst deviation from the ODE");
    within(
        deviation,
        0.5,
        "couplingInterval 5: v(t) from the ODE, % of v_t",
    );
}

#[test]
fn ergun_bed_follows_ergun_then_carries_its_weight() {
    let (ok, text) = run_case("ergunBed", "Allrun", &["-test"]);
    assert!(ok, "ergunBed -test failed");
    // 9.35 % (11.0 % before issue 12's multi-rate steps, 7.56 % before its second-order
    // dashpot: each settles another packing of about the same voidage; the wall ring's looser
    // packing explains about 2 points; the rest is open, README "Next"): 13 %, not 2-3x: the
    // error is the model's (cell-centre voidage on cells of about 3 d), much the same at
    // every resolution setting of ergunBed/sweep.dat from 10 steps a contact (9.2-11.6 %),
    // and Ergun's correlation is itself good to about 10 % (check.py)
    let below = figure(&text, "below U_mf: largest error");
    within(below, 13.0, "below U_mf, pressure drop from Ergun, %");
    // Against Ergun on the core and the ring columns as parallel channels: 7.7 % (7.5-9.7 %
    // over ./sweep): the channelling along the wall is under 2 points of the error
    let channels = figure(&text, "parallel channels: largest error");
    within(
        channels,
        12.0,
        "below U_mf, from Ergun on core and ring columns, %",
    );
    assert!(
        channels < below,
        "the looser ring carries more flow: {channels} vs {below}"
    );
    // The cause, isolated: between two probes inside the bed (the second and the
    // last-but-one cell layer below the surface band), against Ergun on that slab's own
    // voidage, 2.34 % (-1.0 % at the other step): the drag and the pressure coupling hold
    // Ergun within 5 %; the bed's surface layer (README: its pressure drop lost to the
    // face interpolation) and the wall ring make the bed-wide figure low
    let interior = figure(&text, "Ergun on their slab: largest error");
    within(
        interior,
        5.0,
        "below U_mf, the bed's interior from Ergun, %",
    );
    // 1.9 % (0.03 % before): 3 %, not 2-3x: the resolution settings give 0.03-2.2 % and the
    // full bed 1.5 % (the noise of the fluidised bed averaged over the step)
    let above = figure(&text, "above U_mf: largest error");
    within(
        above,
        3.0,
        "above U_mf, pressure drop from the bed weight, %",
    );
}

#[test]
fn through_the_solver_the_voidage_field_holds_all_the_particle_volume() {
    let (ok, text) = run_case("ergunBed", "volumeCheck", &[]);
    assert!(ok, "volumeCheck failed");
    // 3.4e-15: rounding alone (a particle lost or counted twice would be 4e-4)
    let error = figure(&text, "relative error");
    within(
        error,
        1e-14,
        "solver voidage: particle volume, relative error",
    );
}

#[test]
fn fouling_cell_pressure_drop_on_the_seed_grid() {
    let (ok, text) = run_case("foamFouling", "Allrun", &["-test"]);
    assert!(ok, "foamFouling -test failed");
    // +0.0683 %: the ligament's arcs are 32 straight faces on grid 272 (+0.035 % on 744)
    let porosity = percent_before(&text, "% of the 2D value");
    assert!(
        porosity > 0.0,
        "the mesh's porosity is not above the 2D cell's: {porosity} %"
    );
    within(porosity, 0.15, "mesh porosity from the 2D cell's, %");
    // The drops of grid 272 to 5 ms, measured 0.0969485 and 1.797372 Pa. The solver is
    // deterministic; the step that reached the steady state moves them by up to 0.066 %
    // (0.1 m/s, without the viscous step cap) and 0.049 % (1 m/s, maxCo 0.25): limits
    // 2.3 and 2.5 times those (cases/foamFouling/check.py has the same)
    for (speed, measured, limit) in [("0.1", 0.0969485, 0.15), ("1", 1.797372, 0.12)] {
        let start = format!("grid 272 at {speed} m/s:");
        let dp = figure_of(&text, &start, "dp =");
        within(
            100.0 * (dp / measured - 1.0),
            limit,
            &format!("pressure drop at {speed} m/s from the measured {measured} Pa, %"),
        );
    }
    // dp/U at 1 m/s over dp/U at 0.1 m/s, measured 1.85394 (Stokes flow 1): the step moves
    // it by up to 0.066 %, the limit is 2.3 times that
    let ratio = figure(&text, "ratio =");
    within(
        100.0 * (ratio / 1.85394 - 1.0),
        0.15,
        "dp/U ratio from the measured 1.85394, %",
    );
}

#[test]
fn fouling_cell_with_particles_keeps_the_books_and_deposits() {
    // The seed's case 3A, short: 30 particles (1000/s over 0.1-0.13 s) to 0.16 s, 2D.
    // check.py --dem asserts the bookkeeping at every step, lost = 0, exits by open patches
    // only, the mid-plane, foamToVTK's point count and a deposit; here the figures too.
    let (ok, text) = run_case("foamFouling", "shortDem", &[]);
    assert!(ok, "foamFouling -shortDem failed");
    let start = "t = 0.16 s:";
    assert_eq!(figure_of(&text, start, "injected"), 30.0);
    assert_eq!(figure_of(&text, start, "lost"), 0.0);
    let in_system = figure_of(&text, start, "in the system");
    let left = figure_of(&text, start, "left");
    assert_eq!(in_system + left, 30.0, "injected = in the system + left");
    // Measured: 7 on the ligament, 6 aggregates of up to 4 at 0.16 s
    let deposits = figure_of(&text, "  aggregates", "ligament");
    assert!(
        (3.0..=15.0).contains(&deposits),
        "{deposits} on the ligament"
    );
    assert_eq!(
        figure_of(&text, "  t = 0.16:", "foamToVTK points"),
        in_system,
        "foamToVTK's points"
    );
}

#[test]
fn fouling_cell_particles_leave_by_open_patches_never_through_a_wall() {
    // cases/foamFouling/exits: sideways injection leaves by the right symmetry plane, counted
    // there (measured: 10 of 12 by 0.106 s); a 1 Pa foulant shot at the ligament stops the
    // run with the wall's FatalError, naming the particle and the keywords; a bad injection
    // entry stops with a FatalIOError naming demProperties and the keyword.
    let (ok, text) = run_case("foamFouling", "exits", &[]);
    assert!(ok, "foamFouling exits failed");
    let right = figure_of(&text, "PASS  sideways:", "left right");
    assert!(
        (5.0..=12.0).contains(&right),
        "{right} left by the right plane"
    );
    assert!(text.contains("PASS  throughWall: t = ") && text.contains("s: particle 0 (diameter"));
    assert!(text.contains("PASS  badInjection: injection/top/rate = -1"));
}

/// The error, swing and volume error of one cellSize run, from its `cellSize: run` line.
fn cell_size_run(text: &str, run: &str) -> (f64, f64, f64, f64) {
    let line = line_with(text, &format!("cellSize: run {run}:"), "error");
    (
        figure(line, "error"),
        figure(line, "swing"),
        figure(line, "volume error"),
        figure(line, "lowest voidage"),
    )
}

#[test]
fn cell_size_kernel_and_undisturbed_velocity_hold_the_settling_velocity() {
    // Issue 13 items 2-3: settlingSphere/cellSize --quick (Re 1, dx/d = 4 and 1, 3D and
    // 2D) with the point particle (the default), the Wendland kernel of max(4 d, 2 dx)
    // alone, and the kernel with the undisturbed velocity (the regularised Oseenlet: the
    // default with the kernel in 3D, named here for 2D).
    let kernel = "voidageKernel Wendland; undisturbedVelocity none";
    let both = "voidageKernel Wendland; undisturbedVelocity EsmailyHorwitz";
    let (ok, text) = run_case(
        "settlingSphere",
        "cellSize",
        &["--quick", "--option", kernel, "--option", both],
    );
    assert!(ok, "settlingSphere cellSize --quick failed");
    assert!(
        text.contains("cellSize: 12 runs, 0 unstable"),
        "not 12 stable runs"
    );
    let (kernel, corrected) = (
        "voidageKernel-Wendland-undisturbedVelocity-none",
        "voidageKernel-Wendland-undisturbedVelocity-EsmailyHorwitz",
    );
    // The column at Re 1: 160 d, eight times that in 2D (the return flow, cellSize.py)
    let run = |dim: &str, dx: &str, option: &str| {
        let width = if dim == "3D" { 160 } else { 1280 };
        cell_size_run(&text, &format!("{dim}-Re1-dx{dx}-w{width}-{option}"))
    };
    for dx in ["4", "1"] {
        // Item 3's volume check on the coarse and the fine mesh, 3D and 2D: rounding
        // alone (measured 0 - 6.6e-14 with the kernel; a particle lost is 1); and no
        // cell below minVoidage (0.3) from one particle (lowest 0.938, 2D dx/d 1)
        for option in ["none", kernel, corrected] {
            for dim in ["3D", "2D"] {
                let (_, _, volume, lowest) = run(dim, dx, option);
                let name = format!("{dim} dx/d {dx} {option}");
                within(
                    volume,
                    1e-12,
                    &format!("{name}: solid volume in the cells, relative"),
                );
                if option != "none" {
                    assert!(lowest > 0.8, "{name}: a cell at voidage {lowest}");
                }
            }
        }
    }
    // Item 2's target, 0.5 % of Schiller-Naumann at dx/d >= 1, in 3D, after the settled
    // fall (cellSize.py DEVELOP): measured -0.055 % at dx/d 4 and +0.020 % at 1; the
    // swing of the sphere crossing cells 0.119 % and 0.0015 % (the point particle's: 17.4 %
    // and 47.5 %)
    let (err4, swing4, _, _) = run("3D", "4", corrected);
    let (err1, swing1, _, _) = run("3D", "1", corrected);
    // The target, and a limit near the figure that catches a regression well inside it
    for (err, dx, limit) in [(err4, 4, 0.15), (err1, 1, 0.06)] {
        let name = format!("3D Re 1 dx/d {dx}, kernel + undisturbed velocity: error, %");
        within(err, 0.5, &name);
        within(err, limit, &name);
    }
    within(swing4, 0.3, "3D Re 1 dx/d 4, kernel: swing, % of v_SN");
    within(swing1, 0.005, "3D Re 1 dx/d 1, kernel: swing, % of v_SN");
    // The kernel alone is +5.54 % and +16.17 %, the point particle +14.01 % and +66.35 %:
    // the correction must beat both by far
    for dx in ["4", "1"] {
        let (fixed, _, _, _) = run("3D", dx, corrected);
        for option in ["none", kernel] {
            let (plain, _, _, _) = run("3D", dx, option);
            assert!(
                fixed.abs() < 0.1 * plain.abs(),
                "dx/d {dx}: corrected {fixed} % does not beat {option} {plain} %"
            );
        }
    }
    // 2D (one cell of depth dx), the line force's disturbance over the depth, after eight
    // times the 3D fall: measured +0.053 % at dx/d 4 (the kernel alone +13.1 %, the point
    // +19.6 %; +0.98 % before the planar model's excess, 2026-12-24 late) and -0.132 % at 1
    // (+72.2 %, +44.2 %; the sphere as thick as the mesh: +25.1 % with lambda capped at
    // 0.8 and the linear d / depth, before the thick factor, 2026-12-24 night), with the
    // 2D relaxation 8 times slower (2026-12-25; -0.018 and +0.089 % before)
    for (dx, limit, share) in [("4", 0.1, 0.02), ("1", 0.25, 0.005)] {
        let (fixed, _, _, _) = run("2D", dx, corrected);
        let (alone, _, _, _) = run("2D", dx, kernel);
        within(
            fixed,
            limit,
            &format!("2D Re 1 dx/d {dx}, kernel + undisturbed: error, %"),
        );
        assert!(
            fixed.abs() < share * alone.abs(),
            "2D dx/d {dx}: corrected {fixed} % against the kernel alone {alone} %"
        );
    }
}

#[test]
fn cell_size_a_sphere_thicker_than_the_2d_mesh_counts_as_a_row_of_touching_spheres() {
    // Issue 13: with the correction a sphere twice the 2D mesh's depth (depth d / 2,
    // dx = 2 d, Re 1) puts half its volume and force into the fluid: a row of touching
    // spheres, so its fall is the one on a mesh of depth d (2D is uniform along the depth)
    // to the solvers' tolerances (measured: -1.5056 % both), with the volume check exact
    // on the half it holds. The solver says so in its log; the kernel keeps its 4 d. The
    // error is the sweep's fall's, still climbing 0.044 % a cell (swing 1.2 %): a
    // regression figure; settled, the 2D sphere as thick as its mesh is fast (a fall four
    // times as long: +2.6 % at dx/d 1, the sphere's frame; cases/settlingSphere README).
    let both = "voidageKernel Wendland; undisturbedVelocity EsmailyHorwitz";
    let mut errors = Vec::new();
    for (depth, folder) in [("0.5", "cellSize-thick"), ("1", "cellSize-deep")] {
        let (ok, text) = run_case_in(
            "settlingSphere",
            "cellSize",
            folder,
            &[
                "--re",
                "1",
                "--dx",
                "2",
                "--dim",
                "2D",
                "--depth",
                depth,
                "--no-baseline",
                "--option",
                both,
            ],
        );
        assert!(ok, "settlingSphere cellSize (depth {depth} d) failed");
        assert!(text.contains("cellSize: 1 runs, 0 unstable"), "not stable");
        let run = format!(
            "2D-Re1-dx2-w1280-z{depth}-voidageKernel-Wendland-undisturbedVelocity-EsmailyHorwitz"
        );
        let log = std::fs::read_to_string(root().join(format!(
            "target/case-runs/settlingSphere.{folder}/run.cellSize/{run}/log.demPimpleFoam"
        )))
        .unwrap();
        assert!(
            log.contains("DEM: kernel radius R/d 4 "),
            "depth {depth} d: kernel radius"
        );
        assert_eq!(
            log.contains("the fluid holds depth/d of each"),
            depth == "0.5",
            "depth {depth} d: the thin mesh's log line"
        );
        let (err, _, volume, lowest) = cell_size_run(&text, &run);
        within(volume, 1e-12, "solid volume in the cells, relative");
        assert!(lowest > 0.95, "depth {depth} d: a cell at voidage {lowest}");
        errors.push(err);
    }
    within(
        errors[0] - errors[1],
        1e-3,
        "depth d/2 against depth d: error difference, points",
    );
    within(
        errors[1] + 1.51,
        1.0,
        "depth d, Re 1, dx/d 2: error less -1.51 %, points",
    );
}

#[test]
fn a_run_killed_after_a_write_resumes_to_the_uninterrupted_end_bit_for_bit() {
    // cases/foamFouling/restartCheck: the short particle run (injection, cohesion, the
    // adhesive wall, 2D) to 0.15 s uninterrupted, and killed with kill -9 in the step after
    // the 0.12 s write, then resumed with startFrom latestTime: at 0.15 s the DEM state
    // (particles, forces, springs, the injector's stream), the cloud and U, p, phi are the
    // same bytes.
    let (ok, text) = run_case("foamFouling", "restartCheck", &[]);
    assert!(ok, "foamFouling restartCheck failed");
    assert!(text.contains("restartCheck: killed (kill -9) at t = 0.1201, after the 0.12 write"));
    assert!(text.contains("DEM: resumed from \"0.12/uniform/dem/state\": 20 particles"));
    assert!(text.contains("particles at the end: uninterrupted 30, killed and resumed 30"));
    for line in [
        "largest position difference 0.000e+00",
        "largest velocity difference 0.000e+00",
        "largest spin difference 0.000e+00",
        "uniform/dem/state (all but the time): identical",
        "U: identical",
        "lagrangian/dem/positions: identical",
        "bitwise identical: yes",
    ] {
        assert!(text.contains(line), "restartCheck: no '{line}'");
    }
}
