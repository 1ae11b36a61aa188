//! Restart: everything a step carries, written as text and read back (design.md 9).
//!
//! The scene's state after a step is more than the particles OpenFOAM's cloud knows: the
//! contact forces of the last evaluation (velocity Verlet's first half kick uses them, and
//! with a velocity-dependent dashpot they cannot be recomputed from the written velocities),
//! the tangential springs of pair contacts (keyed by the global ids of the pair, in the
//! neighbour list's order, which is the force sums' order) and of wall contacts (keyed by
//! the particle's id and the wall feature), the neighbour list's last-build positions (when
//! it is rebuilt), the held approach speed of the sub-step, the fluid at the particles of
//! the last step (with the kernel radii, cell sizes and each particle's own disturbance of
//! the fluid, which undisturbedVelocity carries from step to step), whether the last step
//! was one whole step and its sub-step (the next
//! step's half kick and spring window depend on them), the bookkeeping counts, the next
//! global id and each injector's count and
//! ChaCha8 word position. [`Scene::state_text`] writes them as an OpenFOAM dictionary whose
//! doubles are in Rust's shortest round-trip form (exact whatever the case's
//! writePrecision); [`Scene::restore_text`] reads it back into a scene built from the same
//! settings and injectors, so the resumed run repeats the uninterrupted one bit for bit.

use super::{Scene, SpeedHold, WallSprings, WALL_SPRINGS};
use crate::injection::InjectorState;
use crate::settings::ParticleInit;
use crate::Vec3;
use std::fmt::Write;

/// The format's version, written and checked.
const VERSION: u64 = 3;

fn vec3(out: &mut String, v: &Vec3) {
    let _ = write!(out, " {:?} {:?} {:?}", v.x, v.y, v.z);
}

fn vec3_list(out: &mut String, name: &str, values: &[Vec3]) {
    let _ = writeln!(out, "{name} {}\n(", values.len());
    for v in values {
        out.push('(');
        vec3(out, v);
        out.push_str(" )\n");
    }
    out.push_str(");\n");
}

fn scalar_list(out: &mut String, name: &str, values: &[f64]) {
    let _ = write!(out, "{name} {} (", values.len());
    for v in values {
        let _ = write!(out, " {v:?}");
    }
    out.push_str(" );\n");
}

/// The words of the text, OpenFOAM's punctuation dropped, without the FoamFile header
/// and comments.
struct Words<'a> {
    words: std::vec::IntoIter<&'a str>,
}

impl<'a> Words<'a> {
    fn new(text: &'a str) -> Self {
        let body = match text.find("FoamFile") {
            Some(k) => text[k..].find('}').map_or("", |e| &text[k + e + 1..]),
            None => text,
        };
        let words: Vec<&str> = body
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .flat_map(|l| l.split(|c: char| c.is_whitespace() || "(){};".contains(c)))
            .filter(|w| !w.is_empty())
            .collect();
        Words {
            words: words.into_iter(),
        }
    }

    fn word(&mut self, what: &str) -> Result<&'a str, String> {
        self.words
            .next()
            .ok_or_else(|| format!("restart state: ends before {what}"))
    }

    fn keyword(&mut self, key: &str) -> Result<(), String> {
        let w = self.word(key)?;
        if w == key {
            Ok(())
        } else {
            Err(format!("restart state: '{w}' where '{key}' was expected"))
        }
    }

    fn number<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, String> {
        let w = self.word(what)?;
        w.parse()
            .map_err(|_| format!("restart state: {what}: '{w}' is not a number of its type"))
    }

    fn f64(&mut self, what: &str) -> Result<f64, String> {
        self.number(what)
    }

    fn vec3(&mut self, what: &str) -> Result<Vec3, String> {
        Ok(Vec3::new(self.f64(what)?, self.f64(what)?, self.f64(what)?))
    }

    fn vec3_list(&mut self, key: &str) -> Result<Vec<Vec3>, String> {
        self.keyword(key)?;
        let n: usize = self.number(key)?;
        (0..n).map(|_| self.vec3(key)).collect()
    }

    fn scalar_list(&mut self, key: &str) -> Result<Vec<f64>, String> {
        self.keyword(key)?;
        let n: usize = self.number(key)?;
        (0..n).map(|_| self.f64(key)).collect()
    }
}

impl Scene {
    /// The scene's whole state at DEM time `time` (s), as an OpenFOAM dictionary
    /// (`object`: its file name) with doubles in shortest round-trip form.
    pub fn state_text(&self, time: f64, object: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      {object};\n}}\n\
             // The DEM's restart state (src/scene/restart.rs): doubles in shortest\n\
             // round-trip form, exact whatever writePrecision is.\n"
        );
        let _ = writeln!(out, "version {VERSION};\ntime {time:?};");
        let _ = writeln!(out, "nextId {};\ndMax {:?};", self.next_id, self.d_max);
        let _ = writeln!(out, "forcesCurrent {};", u8::from(self.forces_current));
        let _ = writeln!(
            out,
            "freeStep {};\nlastSubstep {:?};",
            u8::from(self.free_step),
            self.last_substep
        );
        let _ = writeln!(
            out,
            "speedHold ( {:?} {:?} );",
            self.speed_hold.speed, self.speed_hold.time_left
        );
        let b = &self.bookkeeping;
        let _ = write!(
            out,
            "bookkeeping\n{{\n    initial {};\n    injected {};\n    lost {};\n    left {} (",
            b.initial,
            b.injected,
            b.lost,
            b.left.len()
        );
        for (patch, n) in &b.left {
            let _ = write!(out, " ({patch} {n})");
        }
        out.push_str(" );\n}\n");

        // id material cell x v omega force torque diameter
        let p = &self.particles;
        let _ = writeln!(out, "particles {}\n(", p.len());
        for i in 0..p.len() {
            let _ = write!(out, "({} {} {}", p.id[i], p.material[i], p.cell[i]);
            for v in [&p.x[i], &p.v[i], &p.omega[i], &p.force[i], &p.torque[i]] {
                vec3(&mut out, v);
            }
            let _ = writeln!(out, " {:?})", p.diameter[i]);
        }
        out.push_str(");\n");

        // particle id, wall feature, spring
        let n_springs: usize = self.wall_springs.iter().map(|s| s.count).sum();
        let _ = writeln!(out, "wallSprings {n_springs}\n(");
        for (i, s) in self.wall_springs.iter().enumerate() {
            for k in 0..s.count {
                let _ = write!(out, "({} {}", p.id[i], s.feature[k]);
                vec3(&mut out, &s.shear[k]);
                out.push_str(")\n");
            }
        }
        out.push_str(");\n");

        let (valid, reference, pairs) = self.neighbours.export_state();
        let _ = writeln!(out, "neighbours\n{{\n    valid {};", u8::from(valid));
        vec3_list(&mut out, "reference", if valid { reference } else { &[] });
        let _ = writeln!(out, "pairs {}\n(", pairs.len());
        for (a, b, s) in &pairs {
            let _ = write!(out, "({a} {b}");
            vec3(&mut out, s);
            out.push_str(")\n");
        }
        out.push_str(");\n}\n");

        let f = &self.fluid;
        out.push_str("fluid\n{\n");
        vec3_list(&mut out, "u", &f.u);
        vec3_list(&mut out, "halfVorticity", &f.half_vorticity);
        vec3_list(&mut out, "gradP", &f.grad_p);
        scalar_list(&mut out, "voidage", &f.voidage);
        scalar_list(&mut out, "voidagePow", &f.voidage_pow);
        scalar_list(&mut out, "kernelRadius", &f.kernel_radius);
        scalar_list(&mut out, "cellSize", &f.cell_size);
        vec3_list(&mut out, "disturbance", &f.disturbance);
        out.push_str("}\n");

        // name wordPos placed pending heldDiameter (none: nothing held)
        let _ = writeln!(out, "injectors {}\n(", self.injectors.len());
        for inj in &self.injectors {
            let s = inj.state();
            let held = s.held_diameter.map_or("none".into(), |d| format!("{d:?}"));
            let _ = writeln!(
                out,
                "({} {} {} {} {held})",
                inj.settings().name,
                s.word_pos,
                s.placed,
                s.pending
            );
        }
        out.push_str(");\n");
        out
    }

    /// Resumes from [`Scene::state_text`] of a scene with the same settings and injectors
    /// (added before; the walls may be set before or after). The particles given at
    /// construction are replaced. Returns the DEM time of the state, s.
    pub fn restore_text(&mut self, text: &str) -> Result<f64, String> {
        let mut w = Words::new(text);
        w.keyword("version")?;
        let version: u64 = w.number("version")?;
        if version != VERSION {
            return Err(format!(
                "restart state: version {version}, this build reads version {VERSION}"
            ));
        }
        w.keyword("time")?;
        let time = w.f64("time")?;
        w.keyword("nextId")?;
        let next_id: u64 = w.number("nextId")?;
        w.keyword("dMax")?;
        let d_max = w.f64("dMax")?;
        w.keyword("forcesCurrent")?;
        let forces_current = w.number::<u8>("forcesCurrent")? != 0;
        w.keyword("freeStep")?;
        let free_step = w.number::<u8>("freeStep")? != 0;
        w.keyword("lastSubstep")?;
        let last_substep = w.f64("lastSubstep")?;
        w.keyword("speedHold")?;
        let speed_hold = SpeedHold {
            speed: w.f64("speedHold")?,
            time_left: w.f64("speedHold")?,
        };
        w.keyword("bookkeeping")?;
        w.keyword("initial")?;
        let initial = w.number("bookkeeping/initial")?;
        w.keyword("injected")?;
        let injected = w.number("bookkeeping/injected")?;
        w.keyword("lost")?;
        let lost = w.number("bookkeeping/lost")?;
        w.keyword("left")?;
        let n_left: usize = w.number("bookkeeping/left")?;
        let mut left = Vec::with_capacity(n_left);
        for _ in 0..n_left {
            let patch = w.word("bookkeeping/left")?.to_owned();
            left.push((patch, w.number("bookkeeping/left")?));
        }

        w.keyword("particles")?;
        let n: usize = w.number("particles")?;
        let n_materials = self.config.materials.len();
        let mut particles = super::Particles::default();
        for _ in 0..n {
            let id: u64 = w.number("particles: id")?;
            let material: u16 = w.number("particles: material")?;
            if material as usize >= n_materials {
                return Err(format!(
                    "restart state: particle {id} has material {material}; demProperties has {n_materials} materials"
                ));
            }
            let cell: i32 = w.number("particles: cell")?;
            let x = w.vec3("particles: position")?;
            let v = w.vec3("particles: velocity")?;
            let omega = w.vec3("particles: angular velocity")?;
            let force = w.vec3("particles: force")?;
            let torque = w.vec3("particles: torque")?;
            let diameter = w.f64("particles: diameter")?;
            let init = ParticleInit {
                position: x,
                velocity: v,
                angular_velocity: omega,
                diameter,
                material,
            };
            let density = self.config.materials[material as usize].density;
            particles.push(&init, density, id);
            let last = particles.len() - 1;
            particles.force[last] = force;
            particles.torque[last] = torque;
            particles.cell[last] = cell;
        }
        let index: std::collections::HashMap<u64, usize> = particles
            .id
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k))
            .collect();

        w.keyword("wallSprings")?;
        let n_springs: usize = w.number("wallSprings")?;
        let mut wall_springs = vec![WallSprings::default(); n];
        for _ in 0..n_springs {
            let id: u64 = w.number("wallSprings: id")?;
            let feature: u64 = w.number("wallSprings: feature")?;
            let shear = w.vec3("wallSprings: spring")?;
            let i = *index
                .get(&id)
                .ok_or_else(|| format!("restart state: wall spring of unknown particle {id}"))?;
            if wall_springs[i].count == WALL_SPRINGS {
                return Err(format!(
                    "restart state: particle {id} has more than {WALL_SPRINGS} wall springs"
                ));
            }
            wall_springs[i].push(feature, shear);
        }

        w.keyword("neighbours")?;
        w.keyword("valid")?;
        let valid = w.number::<u8>("neighbours/valid")? != 0;
        let reference = w.vec3_list("reference")?;
        w.keyword("pairs")?;
        let n_pairs: usize = w.number("neighbours/pairs")?;
        let mut pairs = Vec::with_capacity(n_pairs);
        for _ in 0..n_pairs {
            let a: u64 = w.number("neighbours/pairs")?;
            let b: u64 = w.number("neighbours/pairs")?;
            pairs.push((a, b, w.vec3("neighbours/pairs")?));
        }

        w.keyword("fluid")?;
        let u = w.vec3_list("u")?;
        let half_vorticity = w.vec3_list("halfVorticity")?;
        let grad_p = w.vec3_list("gradP")?;
        let voidage = w.scalar_list("voidage")?;
        let voidage_pow = w.scalar_list("voidagePow")?;
        let kernel_radius = w.scalar_list("kernelRadius")?;
        let cell_size = w.scalar_list("cellSize")?;
        let disturbance = w.vec3_list("disturbance")?;

        w.keyword("injectors")?;
        let n_injectors: usize = w.number("injectors")?;
        if n_injectors != self.injectors.len() {
            return Err(format!(
                "restart state: {n_injectors} injectors, demProperties has {}",
                self.injectors.len()
            ));
        }
        let mut states = Vec::with_capacity(n_injectors);
        for inj in &self.injectors {
            let name = w.word("injectors: name")?;
            if name != inj.settings().name {
                return Err(format!(
                    "restart state: injector '{name}' where demProperties has '{}'",
                    inj.settings().name
                ));
            }
            let word_pos = w.number("injectors: word position")?;
            let placed = w.number("injectors: placed")?;
            let pending = w.number("injectors: pending")?;
            let held = w.word("injectors: held diameter")?;
            let held_diameter =
                match held {
                    "none" => None,
                    d => Some(d.parse().map_err(|_| {
                        format!("restart state: injector {name}: held diameter '{d}'")
                    })?),
                };
            states.push(InjectorState {
                word_pos,
                placed,
                pending,
                held_diameter,
            });
        }
        if let Ok(extra) = w.word("the end") {
            return Err(format!("restart state: '{extra}' after the injectors"));
        }

        // All read: now change the scene.
        for (inj, s) in self.injectors.iter_mut().zip(states) {
            inj.restore(s);
        }
        self.particles = particles;
        self.wall_springs = wall_springs;
        self.next_id = next_id;
        self.d_max = d_max;
        self.neighbours
            .set_skin(self.config.neighbour_skin * self.d_max);
        self.neighbours
            .import_state(&self.particles.id, valid, &reference, &pairs);
        self.forces_current = forces_current;
        self.free_step = free_step;
        self.last_substep = last_substep;
        self.speed_hold = speed_hold;
        self.bookkeeping.initial = initial;
        self.bookkeeping.injected = injected;
        self.bookkeeping.lost = lost;
        self.bookkeeping.left = left;
        self.fluid.u = u;
        self.fluid.half_vorticity = half_vorticity;
        self.fluid.grad_p = grad_p;
        self.fluid.voidage = voidage;
        self.fluid.voidage_pow = voidage_pow;
        self.fluid.kernel_radius = kernel_radius;
        self.fluid.cell_size = cell_size;
        self.fluid.disturbance = disturbance;
        Ok(time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Interaction, Material};
    use crate::coupling::FluidSample;
    use crate::settings::Config;

    const GLASS: Material = Material {
        density: 2500.0,
        youngs_modulus: 5e6,
        poisson_ratio: 0.45,
    };

    const DRY: FluidSample = FluidSample {
        velocity: &[],
        half_vorticity: &[],
        pressure_gradient: &[],
        voidage: &[],
        kernel_radius: &[],
        cell_size: &[],
    };

    /// A cohesive, frictional heap of 24 beads dropped into a walled box (floor and four
    /// sides, so pair and wall springs both matter).
    fn heap() -> Scene {
        let sticky = Interaction {
            restitution: 0.5,
            friction: 0.4,
            cohesion_energy_density: 2e3,
            rolling_friction: 0.05,
        };
        let config = Config {
            material_names: vec!["glass".into()],
            materials: vec![GLASS],
            wall_material: GLASS,
            pair: sticky,
            wall: sticky,
            gravity: Vec3::new(0.0, 0.0, -9.81),
            coupling: None,
            collision_resolution_steps: 20.0,
            min_impact_velocity: 0.1,
            neighbour_skin: 0.5,
            stepping: Default::default(),
            plane: None,
        };
        let d = 1e-3;
        let initial: Vec<ParticleInit> = (0..24)
            .map(|k| {
                let (i, j, l) = (k % 3, (k / 3) % 2, k / 6);
                ParticleInit {
                    position: Vec3::new(
                        (i as f64 - 1.0) * 1.1 * d + 1e-5 * l as f64,
                        (j as f64 - 0.5) * 1.1 * d,
                        0.6 * d + l as f64 * 1.2 * d,
                    ),
                    velocity: Vec3::new(0.01 * (k % 5) as f64, -0.02, 0.0),
                    angular_velocity: Vec3::new(0.0, 3.0 * k as f64, 0.0),
                    diameter: d * (1.0 + 0.02 * (k % 4) as f64),
                    material: 0,
                }
            })
            .collect();
        let mut scene = Scene::from_config(config, &initial);
        // Floor z = 0 and the sides x = +-2.1 d, y = +-1.6 d (inward-facing, open top).
        let (a, b, h) = (2.1 * d, 1.6 * d, 10.0 * d);
        let points = [
            [-a, -b, 0.0],
            [a, -b, 0.0],
            [a, b, 0.0],
            [-a, b, 0.0],
            [-a, -b, h],
            [a, -b, h],
            [a, b, h],
            [-a, b, h],
        ];
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        let triangles = [
            0, 2, 1, 0, 3, 2, // floor
            0, 1, 5, 0, 5, 4, // y = -b
            2, 3, 7, 2, 7, 6, // y = +b
            1, 2, 6, 1, 6, 5, // x = +a
            3, 0, 4, 3, 4, 7, // x = -a
        ];
        scene.set_walls(&flat, &triangles).unwrap();
        scene
    }

    fn run(scene: &mut Scene, steps: usize) {
        for _ in 0..steps {
            scene.advance(1e-3, &DRY).unwrap();
        }
    }

    #[test]
    fn a_restored_heap_repeats_the_uninterrupted_run_bit_for_bit() {
        let mut whole = heap();
        run(&mut whole, 60);
        let text = whole.state_text(0.06, "state");
        run(&mut whole, 60);

        let mut resumed = heap();
        assert_eq!(resumed.restore_text(&text).unwrap(), 0.06);
        run(&mut resumed, 60);

        let (a, b) = (whole.particles(), resumed.particles());
        assert_eq!(a.id, b.id);
        assert_eq!(a.x, b.x);
        assert_eq!(a.v, b.v);
        assert_eq!(a.omega, b.omega);
        // The springs mattered: the heap touches itself and the walls.
        let pair_springs = whole.neighbours.export_state().2;
        assert!(pair_springs.iter().any(|(_, _, s)| *s != Vec3::zeros()));
        assert!(whole.wall_springs.iter().any(|s| s.count > 0));
        // And without them (a fresh scene at the restored positions) it does not repeat.
        let mut fresh = heap();
        fresh.restore_text(&text).unwrap();
        fresh.neighbours.import_state(&[], false, &[], &[]);
        fresh.wall_springs.iter_mut().for_each(|s| s.count = 0);
        fresh.forces_current = false;
        run(&mut fresh, 60);
        assert_ne!(fresh.particles().x, a.x);
    }

    #[test]
    fn a_state_round_trips_to_the_same_text() {
        let mut scene = heap();
        run(&mut scene, 30);
        let text = scene.state_text(0.03, "state");
        let mut again = heap();
        again.restore_text(&text).unwrap();
        assert_eq!(again.state_text(0.03, "state"), text);
    }

    #[test]
    fn a_bad_state_is_refused_naming_what_is_wrong() {
        let mut scene = heap();
        let text = scene.state_text(0.0, "state");
        let err = scene
            .restore_text(&text.replace("version 3;", "version 7;"))
            .unwrap_err();
        assert!(err.contains("version 7"), "{err}");
        let err = scene
            .restore_text(&text.replace("injectors 0", "injectors 1"))
            .unwrap_err();
        assert!(err.contains("1 injectors"), "{err}");
        let cut = &text[..text.find("wallSprings").unwrap()];
        let err = scene.restore_text(cut).unwrap_err();
        assert!(err.contains("ends before wallSprings"), "{err}");
    }
}
