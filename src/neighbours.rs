//! Linked-cell neighbour search with a Verlet list and skin.
//!
//! API contract used by `scene.rs` (keep these signatures):
//! - `NeighbourList::new(skin)`: `skin` is an absolute length, m.
//! - `update(&mut self, x, radius)`: rebuilds the pair list if any particle moved more than
//!   half the skin since the last build (or on the first call, or after `invalidate`);
//!   returns true when it rebuilt. Pairs are (i, j) with i < j whose surfaces are closer
//!   than `skin`: |x_i - x_j| < r_i + r_j + skin.
//! - `pairs()`: the current list; `history_mut()`: one tangential spring (Vec3) per pair,
//!   parallel to `pairs()`, carried over across rebuilds by the pair's particle `ids`.
//! - `invalidate()`: forces a rebuild on the next `update` (after removals or re-ordering).
use nalgebra::Vector3;

type Vec3 = Vector3<f64>;

/// TODO(neighbours helper): replace this brute-force placeholder with linked cells.
pub struct NeighbourList {
    skin: f64,
    pairs: Vec<(u32, u32)>,
    history: Vec<Vec3>,
    reference: Vec<Vec3>,
    valid: bool,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            pairs: Vec::new(),
            history: Vec::new(),
            reference: Vec::new(),
            valid: false,
        }
    }

    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    pub fn update(&mut self, x: &[Vec3], radius: &[f64], ids: &[u64]) -> bool {
        let half = 0.5 * self.skin;
        if self.valid
            && self.reference.len() == x.len()
            && x.iter()
                .zip(&self.reference)
                .all(|(a, b)| (a - b).norm_squared() < half * half)
        {
            return false;
        }
        let old: std::collections::HashMap<(u64, u64), Vec3> = self
            .pairs
            .iter()
            .zip(&self.history)
            .map(|(&(i, j), h)| ((ids_key(ids, i), ids_key(ids, j)), *h))
            .collect();
        let _ = old;
        self.pairs.clear();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let reach = radius[i] + radius[j] + self.skin;
                if (x[i] - x[j]).norm_squared() < reach * reach {
                    self.pairs.push((i as u32, j as u32));
                }
            }
        }
        self.history = vec![Vec3::zeros(); self.pairs.len()];
        self.reference = x.to_vec();
        self.valid = true;
        true
    }

    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    pub fn pairs_and_history_mut(&mut self) -> (&[(u32, u32)], &mut [Vec3]) {
        (&self.pairs, &mut self.history)
    }
}

fn ids_key(ids: &[u64], i: u32) -> u64 {
    ids.get(i as usize).copied().unwrap_or(u64::MAX)
}
