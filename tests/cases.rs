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

/// Copies cases/<name> (without results) to target/case-runs/<name> and runs `script` there.
fn run_case(name: &str, script: &str, args: &[&str]) -> (bool, String) {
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
        .join(format!("{name}.{script}"));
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

/// The signed number just before `key` on the first line containing it.
fn percent_before(text: &str, key: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.contains(key))
        .unwrap_or_else(|| panic!("no line with '{key}'"));
    let head = line[..line.find(key).unwrap()].trim_end();
    let number = head.rsplit(' ').next().unwrap();
    number
        .parse()
        .unwrap_or_else(|_| panic!("no number before '{key}' in '{line}'"))
}

#[test]
fn settling_sphere_reaches_schiller_naumann_terminal_velocity() {
    let (ok, text) = run_case("settlingSphere", "Allrun", &[]);
    assert!(ok, "settlingSphere failed");
    assert!(
        text.contains("has 1 point(s)"),
        "foamToVTK did not write the one particle"
    );
    let error = percent_before(&text, "% from Schiller-Naumann");
    assert!(
        error.abs() < 2.0,
        "terminal velocity {error}% from Schiller-Naumann"
    );
    let deviation = figure(&text, "largest deviation from the ODE");
    assert!(
        deviation < 0.005,
        "v(t) deviates {deviation} m/s from the one-particle ODE"
    );
}

#[test]
fn bad_dem_properties_stop_with_the_keyword() {
    let (ok, text) = run_case("settlingSphere", "checkErrors", &[]);
    assert!(ok, "a broken demProperties did not stop as it should");
    assert_eq!(text.matches("PASS ").count(), 8, "eight checks expected");
}

#[test]
fn without_particles_dem_pimple_foam_is_pimple_foam() {
    let (ok, text) = run_case("singlePhase", "Allrun", &[]);
    assert!(ok, "singlePhase failed");
    assert_eq!(text.matches("residual history identical").count(), 2);
    assert_eq!(text.matches("byte-identical to pimpleFoam").count(), 2);
}

#[test]
fn cylinder_array_matches_sangani_acrivos() {
    let (ok, text) = run_case("cylinderArray", "Allrun", &[]);
    assert!(ok, "cylinderArray failed");
    let error = percent_before(&text, "% (tolerance");
    assert!(
        error.abs() < 2.0,
        "pressure gradient {error}% from Sangani & Acrivos"
    );
    assert!(
        text.contains("identical to pimpleFoam's"),
        "demPimpleFoam differs from pimpleFoam"
    );
}

#[test]
fn bouncing_ball_rebounds_with_the_seed_restitution() {
    let (ok, text) = run_case("bouncingBall", "Allrun", &[]);
    assert!(ok, "bouncingBall failed");
    let restitution = figure(&text, "worst bounce restitution error:");
    assert!(
        restitution.abs() < 1.0,
        "a bounce's restitution is {restitution}% off 0.8"
    );
    let height = figure(&text, "worst rebound height error:");
    assert!(
        height.abs() < 2.0,
        "a rebound height is {height}% off the reference with air"
    );
    let flight = figure(&text, "worst impact time error:");
    assert!(
        flight.abs() < 1.0,
        "a flight is {flight}% off the reference"
    );
}

#[test]
fn settling_velocity_across_regimes() {
    let (ok, text) = run_case("settlingSphere", "regimes", &["--quick"]);
    assert!(ok, "settlingSphere regimes failed");
    let error = figure(&text, "worst Schiller-Naumann error:");
    assert!(
        error.abs() < 2.0,
        "terminal velocity {error}% from Schiller-Naumann"
    );
    let stokes = percent_before(&text, "% from Stokes");
    assert!(stokes.abs() < 3.5, "at Re = 0.1, {stokes}% from Stokes");
}

#[test]
fn coupling_interval_keeps_the_terminal_velocity() {
    let (ok, text) = run_case("settlingSphere", "sweep", &["5e-3:5"]);
    assert!(ok, "settlingSphere sweep failed");
    let error = figure(&text, "worst terminal velocity error");
    assert!(
        error.abs() < 2.0,
        "with couplingInterval 5: {error}% from Schiller-Naumann"
    );
}

#[test]
fn ergun_bed_follows_ergun_then_carries_its_weight() {
    let (ok, text) = run_case("ergunBed", "Allrun", &["-test"]);
    assert!(ok, "ergunBed -test failed");
    let below = figure(&text, "below U_mf: largest error");
    assert!(
        below < 10.0,
        "pressure drop {below}% from Ergun below minimum fluidisation"
    );
    let above = figure(&text, "above U_mf: largest error");
    assert!(
        above < 10.0,
        "pressure drop {above}% from the bed weight above it"
    );
}

#[test]
fn through_the_solver_the_voidage_field_holds_all_the_particle_volume() {
    let (ok, text) = run_case("ergunBed", "volumeCheck", &[]);
    assert!(ok, "volumeCheck failed");
    let error = figure(&text, "relative error");
    assert!(
        error <= 1e-12,
        "solver voidage: relative error {error:e} > 1e-12"
    );
}
