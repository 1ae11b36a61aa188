//! Linked-cell neighbour search with a Verlet list and skin.
//!
//! API contract used by `scene.rs` (keep these signatures):
//! - `NeighbourList::new(skin)`: `skin` is an absolute length, m.
//! - `update(&mut self, x, radius, ids)`: rebuilds the pair list if any particle moved more
//!   than half the skin since the last build (or on the first call, after `invalidate`, or
//!   when the particle count or the `ids` changed); returns true when it rebuilt. Pairs are
//!   (i, j) with i < j whose surfaces are closer than `skin`: |x_i - x_j| < r_i + r_j + skin.
//!   Two particles that each moved at most skin/2 cannot have closed a gap of more than
//!   `skin`, so no touching pair is missed between rebuilds.
//! - `pairs()`: the current list; `pairs_and_history_mut()`: the list and one tangential
//!   spring (Vec3) per pair, parallel to it, carried over across rebuilds by the pair's
//!   particle `ids` (stable global ids), so removing or re-ordering particles keeps the
//!   springs of the surviving pairs. A pair new to the list starts with a zero spring.
//! - `invalidate()`: forces a rebuild on the next `update` (after removals or re-ordering).
//! - `sort_order(x)`: a permutation that orders particles by grid cell (design.md 5a); the
//!   scene applies it to its arrays, then the next `update` sees new ids and rebuilds.
//!
//! The build bins particles into a uniform grid over their bounding box with a counting sort
//! (cell edge >= 2 r_max + skin, so every pair lies in the same or an adjacent cell, for any
//! mix of sizes) and tests each cell against itself and its 13 forward neighbours. Springs
//! are carried over through a per-particle table of the old non-zero springs, so a rebuild
//! costs O(n + pairs) and, once the buffers have grown, allocates nothing.
use nalgebra::Vector3;

type Vec3 = Vector3<f64>;

/// Rows (dy, dz) of the forward half of the 26 neighbour cells, each taken whole (dx = -1..1);
/// with the next cell in the own row they make 13 cells, so each cell pair is visited once.
const FORWARD_ROWS: [[isize; 2]; 4] = [[1, 0], [-1, 1], [0, 1], [1, 1]];

/// Marks a particle of the last build that is no longer there.
const GONE: u32 = u32::MAX;

/// Uniform grid over the particles' bounding box at a build.
#[derive(Clone, Copy, Debug)]
struct Grid {
    origin: Vec3,
    inv_edge: f64,
    dims: [usize; 3],
    /// dims - 1, as f64 for the clamp in `coords`.
    last: [f64; 3],
}

impl Grid {
    fn new(origin: Vec3, inv_edge: f64, dims: [usize; 3]) -> Grid {
        let last = dims.map(|d| (d - 1) as f64);
        Grid {
            origin,
            inv_edge,
            dims,
            last,
        }
    }

    /// A grid with cells of edge at least `reach` and at most about `max_cells` cells.
    fn around(x: &[Vec3], reach: f64, max_cells: usize) -> Grid {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        // Non-finite positions are left out of the box; they land in an edge cell and pair
        // with nobody (their distances are not finite).
        for p in x.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if lo.x > hi.x {
            return Grid::new(Vec3::zeros(), 0.0, [1, 1, 1]);
        }
        let extent = hi - lo;
        let mut edge = reach;
        if !(edge > 0.0 && edge.is_finite()) {
            // No particle can pair (zero reach): one cell, and the distance test says no.
            edge = extent.max().max(1.0);
        }
        loop {
            let dims = extent.map(|e| (e / edge).floor() + 1.0);
            let cells = dims.x * dims.y * dims.z;
            if cells <= max_cells as f64 {
                let dims = [dims.x as usize, dims.y as usize, dims.z as usize];
                return Grid::new(lo, 1.0 / edge, dims);
            }
            // Sparse set: larger cells are still correct, and keep the empty-cell sweep short.
            edge *= (cells / max_cells as f64).cbrt() * 1.001;
        }
    }

    fn cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    #[inline]
    fn coords(&self, p: &Vec3) -> [usize; 3] {
        // Clamped in f64 (NaN goes to 0), so any position maps to a cell in range; `as u32`
        // of an in-range value is cheaper than a saturating `as usize`.
        let c = |k: usize| {
            let f = (p[k] - self.origin[k]) * self.inv_edge;
            f.max(0.0).min(self.last[k]) as u32 as usize
        };
        [c(0), c(1), c(2)]
    }

    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }
}

/// A pair's spring for a restart: the global ids of its particles and the spring.
pub type PairSpring = (u64, u64, Vec3);

/// Verlet pair list over linked cells, with one tangential spring per pair.
#[derive(Clone)]
pub struct NeighbourList {
    skin: f64,
    pairs: Vec<(u32, u32)>,
    history: Vec<Vec3>,
    /// Positions and ids at the last build.
    reference: Vec<Vec3>,
    built_ids: Vec<u64>,
    valid: bool,
    grid: Option<Grid>,
    rebuilds: u64,
    // Scratch kept between builds so that a rebuild allocates nothing.
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    /// Particle indices sorted by cell, and their position and radius in that order.
    sorted: Vec<u32>,
    packed: Vec<[f64; 4]>,
    /// Old non-zero springs, re-indexed to the new particle order: (i, j, spring), i < j.
    carried: Vec<(u32, u32, Vec3)>,
    /// The same springs grouped by i: `carry[carry_start[i]..carry_start[i + 1]]` = (j, spring).
    carry_start: Vec<u32>,
    carry: Vec<(u32, Vec3)>,
    /// (id, new index) sorted by id, to find where a particle went when ids changed.
    id_index: Vec<(u64, u32)>,
    /// Slot of each id in a compact id range, and the new index of each old particle.
    id_slot: Vec<u32>,
    moved_to: Vec<u32>,
}

impl NeighbourList {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            pairs: Vec::new(),
            history: Vec::new(),
            reference: Vec::new(),
            built_ids: Vec::new(),
            valid: false,
            grid: None,
            rebuilds: 0,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            sorted: Vec::new(),
            packed: Vec::new(),
            carried: Vec::new(),
            carry_start: Vec::new(),
            carry: Vec::new(),
            id_index: Vec::new(),
            id_slot: Vec::new(),
            moved_to: Vec::new(),
        }
    }

    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// How many times the list has been built.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// A new skin (m), used from the next `update` on; the springs carry over as on any rebuild.
    pub fn set_skin(&mut self, skin: f64) {
        self.skin = skin;
        self.valid = false;
    }

    /// Rebuilds the list if needed (see the module doc); returns true when it rebuilt.
    pub fn update(&mut self, x: &[Vec3], radius: &[f64], ids: &[u64]) -> bool {
        assert_eq!(
            radius.len(),
            x.len(),
            "neighbour update: one radius per particle"
        );
        assert_eq!(ids.len(), x.len(), "neighbour update: one id per particle");
        assert!(
            x.len() <= u32::MAX as usize,
            "neighbour update: more than 2^32 particles"
        );
        if self.valid && !self.moved_too_far(x, ids) {
            return false;
        }
        self.carry_over(ids);
        self.bin(x, radius);
        self.find_pairs();
        self.reference.clear();
        self.reference.extend_from_slice(x);
        self.built_ids.clear();
        self.built_ids.extend_from_slice(ids);
        self.valid = true;
        self.rebuilds += 1;
        true
    }

    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// The gap (m) below which every pair of particles at `x` is in the list: the skin less
    /// twice the farthest any particle moved since the build (0 when the list is not of
    /// these particles).
    pub fn covered_gap(&self, x: &[Vec3], ids: &[u64]) -> f64 {
        if !self.valid || self.reference.len() != x.len() || self.built_ids != ids {
            return 0.0;
        }
        let moved = x
            .iter()
            .zip(&self.reference)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).norm_squared()))
            .sqrt();
        (self.skin - 2.0 * moved).max(0.0)
    }

    pub fn pairs_and_history_mut(&mut self) -> (&[(u32, u32)], &mut [Vec3]) {
        (&self.pairs, &mut self.history)
    }

    /// The list's state for a restart: whether it is current, the positions of its last
    /// build, and each pair as the global ids of its particles (of that build) with its
    /// spring, in the list's order (the force sums' order).
    pub fn export_state(&self) -> (bool, &[Vec3], Vec<PairSpring>) {
        let id = |k: u32| self.built_ids[k as usize];
        let pairs = self
            .pairs
            .iter()
            .zip(&self.history)
            .map(|(&(i, j), &s)| (id(i), id(j), s))
            .collect();
        (self.valid, &self.reference, pairs)
    }

    /// Resumes from [`NeighbourList::export_state`] for the particles `ids` (now in the
    /// scene): pairs of a particle no longer there are dropped, as a rebuild would.
    pub fn import_state(
        &mut self,
        ids: &[u64],
        valid: bool,
        reference: &[Vec3],
        pairs: &[PairSpring],
    ) {
        let mut index: Vec<(u64, u32)> = ids
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
        index.sort_unstable();
        let find = |id: u64| {
            index
                .binary_search_by_key(&id, |e| e.0)
                .ok()
                .map(|k| index[k].1)
        };
        self.pairs.clear();
        self.history.clear();
        let mut complete = true;
        for &(a, b, s) in pairs {
            if let (Some(i), Some(j)) = (find(a), find(b)) {
                self.pairs.push((i, j));
                self.history.push(s);
            } else {
                complete = false;
            }
        }
        self.reference.clear();
        self.reference.extend_from_slice(reference);
        self.built_ids.clear();
        self.built_ids.extend_from_slice(ids);
        self.valid = valid && complete && reference.len() == ids.len();
        self.grid = None;
    }

    /// A permutation `order` (new position k holds old particle `order[k]`) that sorts the
    /// particles by the cells of the last build, so that neighbours sit close in memory.
    /// Before any build it is the identity.
    pub fn sort_order(&self, x: &[Vec3]) -> Vec<u32> {
        let Some(grid) = self.grid else {
            return (0..x.len() as u32).collect();
        };
        let cell: Vec<u32> = x
            .iter()
            .map(|p| grid.index(grid.coords(p)) as u32)
            .collect();
        let mut start = vec![0u32; grid.cells() + 1];
        counting_sort(&cell, &mut start);
        let mut order = vec![0u32; x.len()];
        for (i, &c) in cell.iter().enumerate() {
            let slot = &mut start[c as usize];
            order[*slot as usize] = i as u32;
            *slot += 1;
        }
        order
    }

    /// True if the particle set changed or any particle moved more than skin/2.
    fn moved_too_far(&self, x: &[Vec3], ids: &[u64]) -> bool {
        if self.reference.len() != x.len() || self.built_ids != ids {
            return true;
        }
        let limit = 0.25 * self.skin * self.skin;
        // Chunks: the inner loop has no early exit and vectorises; the outer one stops early.
        const CHUNK: usize = 256;
        x.chunks(CHUNK)
            .zip(self.reference.chunks(CHUNK))
            .any(|(now, then)| {
                now.iter()
                    .zip(then)
                    .fold(false, |far, (a, b)| far | ((a - b).norm_squared() > limit))
            })
    }

    /// Groups the non-zero springs of the old list by their first particle in the new order.
    fn carry_over(&mut self, ids: &[u64]) {
        self.carried.clear();
        let same_order = self.built_ids == ids;
        if !same_order {
            self.map_old_to_new(ids);
        }
        let moved_to = &self.moved_to;
        let now = |old: u32| -> Option<u32> {
            if same_order {
                return Some(old);
            }
            Some(moved_to[old as usize]).filter(|&k| k != GONE)
        };
        for (&(i, j), spring) in self.pairs.iter().zip(&self.history) {
            // The scene zeroes the spring of a pair out of contact: nothing to carry.
            if *spring == Vec3::zeros() {
                continue;
            }
            if let (Some(a), Some(b)) = (now(i), now(j)) {
                self.carried.push((a.min(b), a.max(b), *spring));
            }
        }
        let n = ids.len();
        self.carry_start.clear();
        self.carry_start.resize(n + 1, 0);
        self.carry.clear();
        if self.carried.is_empty() {
            return;
        }
        for &(i, _, _) in &self.carried {
            self.carry_start[i as usize + 1] += 1;
        }
        for k in 0..n {
            self.carry_start[k + 1] += self.carry_start[k];
        }
        self.carry.resize(self.carried.len(), (0, Vec3::zeros()));
        for &(i, j, spring) in &self.carried {
            let slot = &mut self.carry_start[i as usize];
            self.carry[*slot as usize] = (j, spring);
            *slot += 1;
        }
        // The scatter advanced each start to its end: shift back to get the starts.
        self.carry_start.copy_within(0..n, 1);
        self.carry_start[0] = 0;
    }

    /// Fills `moved_to`: the new index of each particle of the last build, or `GONE`.
    fn map_old_to_new(&mut self, ids: &[u64]) {
        self.moved_to.clear();
        let (lo, hi) = ids
            .iter()
            .fold((u64::MAX, 0), |(lo, hi), &id| (lo.min(id), hi.max(id)));
        if !ids.is_empty() && hi - lo <= 4 * ids.len() as u64 {
            // Ids handed out by a counter stay in a compact range: a direct table, O(n).
            self.id_slot.clear();
            self.id_slot.resize((hi - lo + 1) as usize, GONE);
            for (k, &id) in ids.iter().enumerate() {
                self.id_slot[(id - lo) as usize] = k as u32;
            }
            let slot = &self.id_slot;
            self.moved_to.extend(self.built_ids.iter().map(|&id| {
                id.checked_sub(lo)
                    .and_then(|d| slot.get(d as usize))
                    .copied()
                    .unwrap_or(GONE)
            }));
        } else {
            self.id_index.clear();
            self.id_index
                .extend(ids.iter().enumerate().map(|(k, &id)| (id, k as u32)));
            self.id_index.sort_unstable();
            let index = &self.id_index;
            self.moved_to.extend(self.built_ids.iter().map(|&id| {
                index
                    .binary_search_by_key(&id, |e| e.0)
                    .map_or(GONE, |k| index[k].1)
            }));
        }
    }

    /// Counting sort of the particles into the grid cells.
    fn bin(&mut self, x: &[Vec3], radius: &[f64]) {
        let r_max = radius.iter().cloned().fold(0.0, f64::max);
        let grid = Grid::around(x, 2.0 * r_max + self.skin, (2 * x.len()).max(64));
        self.cell_of.clear();
        self.cell_of
            .extend(x.iter().map(|p| grid.index(grid.coords(p)) as u32));
        self.cell_start.clear();
        self.cell_start.resize(grid.cells() + 1, 0);
        counting_sort(&self.cell_of, &mut self.cell_start);
        self.sorted.clear();
        self.sorted.resize(x.len(), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        // The scatter advanced each start to its end: shift back to get the starts.
        self.cell_start.copy_within(0..grid.cells(), 1);
        self.cell_start[0] = 0;
        self.packed.clear();
        self.packed.extend(self.sorted.iter().map(|&i| {
            let (p, r) = (x[i as usize], radius[i as usize]);
            [p.x, p.y, p.z, r]
        }));
        self.grid = Some(grid);
    }

    /// All pairs within reach, each cell against itself and its forward neighbours.
    fn find_pairs(&mut self) {
        let grid = self.grid.expect("bin runs before find_pairs");
        let [nx, ny, nz] = grid.dims;
        self.pairs.clear();
        self.history.clear();
        let mut out = Emitter {
            pairs: &mut self.pairs,
            history: &mut self.history,
            carry_start: &self.carry_start,
            carry: &self.carry,
            sorted: &self.sorted,
            packed: &self.packed,
            skin: self.skin,
        };
        let start = &self.cell_start;
        for cz in 0..nz {
            for cy in 0..ny {
                // Cells are x-fastest, so three neighbouring cells of a row are one slice of
                // slots: the forward half shell is the next cell plus four whole rows.
                let mut rows = [0usize; 4];
                let mut n_rows = 0;
                for [dy, dz] in FORWARD_ROWS {
                    if let (Some(y), Some(z)) = (
                        cy.checked_add_signed(dy).filter(|&v| v < ny),
                        cz.checked_add_signed(dz).filter(|&v| v < nz),
                    ) {
                        rows[n_rows] = grid.index([0, y, z]);
                        n_rows += 1;
                    }
                }
                let here = grid.index([0, cy, cz]);
                for cx in 0..nx {
                    let c = here + cx;
                    let (s, e) = (start[c] as usize, start[c + 1] as usize);
                    if s == e {
                        continue;
                    }
                    let (lo, hi) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
                    // This cell after `a`, then the next cell in the row.
                    let same_end = start[here + hi + 1] as usize;
                    let mut ranges = [(0usize, 0usize); 4];
                    for (range, &row) in ranges.iter_mut().zip(&rows[..n_rows]) {
                        *range = (start[row + lo] as usize, start[row + hi + 1] as usize);
                    }
                    for a in s..e {
                        out.scan(a, a + 1, same_end);
                        for &(rs, re) in &ranges[..n_rows] {
                            out.scan(a, rs, re);
                        }
                    }
                }
            }
        }
    }
}

/// Turns `start` (length cells + 1, zeroed) into the first slot of each cell.
fn counting_sort(cell_of: &[u32], start: &mut [u32]) {
    for &c in cell_of {
        start[c as usize + 1] += 1;
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
}

/// Distance test and output of one candidate pair, in sorted-slot indices.
struct Emitter<'a> {
    pairs: &'a mut Vec<(u32, u32)>,
    history: &'a mut Vec<Vec3>,
    carry_start: &'a [u32],
    carry: &'a [(u32, Vec3)],
    sorted: &'a [u32],
    packed: &'a [[f64; 4]],
    skin: f64,
}

impl Emitter<'_> {
    /// Tests slot `a` against slots `from..to`.
    #[inline(always)]
    fn scan(&mut self, a: usize, from: usize, to: usize) {
        let packed = self.packed;
        let p = packed[a];
        for (q, b) in packed[from..to].iter().zip(from..) {
            let (dx, dy, dz) = (p[0] - q[0], p[1] - q[1], p[2] - q[2]);
            let reach = p[3] + q[3] + self.skin;
            if dx * dx + dy * dy + dz * dz < reach * reach {
                self.emit(a, b);
            }
        }
    }

    #[inline(always)]
    fn emit(&mut self, a: usize, b: usize) {
        let (i, j) = (self.sorted[a], self.sorted[b]);
        let (i, j) = (i.min(j), i.max(j));
        self.pairs.push((i, j));
        self.history.push(self.carried(i, j));
    }

    #[inline(always)]
    fn carried(&self, i: u32, j: u32) -> Vec3 {
        if self.carry.is_empty() {
            return Vec3::zeros();
        }
        let row = &self.carry
            [self.carry_start[i as usize] as usize..self.carry_start[i as usize + 1] as usize];
        row.iter()
            .find(|e| e.0 == j)
            .map_or_else(Vec3::zeros, |e| e.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const MM: f64 = 1e-3;

    fn brute_force(x: &[Vec3], radius: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut pairs = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let d = x[i] - x[j];
                let reach = radius[i] + radius[j] + skin;
                if d.x * d.x + d.y * d.y + d.z * d.z < reach * reach {
                    pairs.push((i as u32, j as u32));
                }
            }
        }
        pairs
    }

    proptest! {
        /// After the particles move (up to about half the skin), every pair whose gap is
        /// below `covered_gap` is in the list.
        #[test]
        fn pairs_within_the_covered_gap_are_listed(
            seed in prop::collection::vec((0.0f64..10.0, 0.0f64..10.0, 0.0f64..10.0, 0.3f64..0.7), 20..60),
            shift in prop::collection::vec((-0.24f64..0.24, -0.24f64..0.24, -0.24f64..0.24), 60),
        ) {
            let skin = 0.8 * MM;
            let x0: Vec<Vec3> = seed.iter().map(|s| Vec3::new(s.0, s.1, s.2) * MM).collect();
            let radius: Vec<f64> = seed.iter().map(|s| s.3 * MM).collect();
            let ids: Vec<u64> = (0..x0.len() as u64).collect();
            let mut list = NeighbourList::new(skin);
            list.update(&x0, &radius, &ids);
            let x: Vec<Vec3> = x0
                .iter()
                .zip(&shift)
                .map(|(p, s)| p + Vec3::new(s.0, s.1, s.2) * (0.5 * skin / 0.42))
                .collect();
            // (rebuilt if one moved past half the skin: then the whole skin is covered)
            list.update(&x, &radius, &ids);
            let covered = list.covered_gap(&x, &ids);
            let listed = sorted(list.pairs());
            for (i, j) in brute_force(&x, &radius, covered) {
                prop_assert!(listed.binary_search(&(i, j)).is_ok(), "({i}, {j}) within {covered} not listed");
            }
        }
    }

    fn sorted(pairs: &[(u32, u32)]) -> Vec<(u32, u32)> {
        let mut p = pairs.to_vec();
        p.sort_unstable();
        p
    }

    fn spring_of(id_a: u64, id_b: u64) -> Vec3 {
        let (a, b) = (id_a.min(id_b), id_a.max(id_b));
        Vec3::new(a as f64, b as f64, 1.0)
    }

    fn vec3(p: (f64, f64, f64)) -> Vec3 {
        Vec3::new(p.0, p.1, p.2)
    }

    /// Random point sets: uniform, clustered, all in one cell, on a line, coincident points.
    fn positions() -> impl Strategy<Value = Vec<Vec3>> {
        let coord = || -5.0 * MM..5.0 * MM;
        prop_oneof![
            prop::collection::vec((coord(), coord(), coord()).prop_map(vec3), 0..300),
            (
                prop::collection::vec((coord(), coord(), coord()).prop_map(vec3), 1..5),
                prop::collection::vec(
                    (0usize..5, (-1.0..1.0, -1.0..1.0, -1.0..1.0).prop_map(vec3)),
                    0..200
                ),
            )
                .prop_map(|(centres, offsets)| offsets
                    .into_iter()
                    .map(|(c, o)| centres[c % centres.len()] + o * MM)
                    .collect()),
            prop::collection::vec(
                (0.0..0.2 * MM, 0.0..0.2 * MM, 0.0..0.2 * MM).prop_map(vec3),
                0..60
            ),
            prop::collection::vec(
                (-20.0 * MM..20.0 * MM).prop_map(|s| Vec3::new(s, 2.0 * MM, -MM)),
                0..200
            ),
            (
                prop::collection::vec((coord(), coord(), coord()).prop_map(vec3), 1..4),
                prop::collection::vec(0usize..4, 0..80),
            )
                .prop_map(|(points, picks)| picks
                    .into_iter()
                    .map(|k| points[k % points.len()])
                    .collect()),
        ]
    }

    /// Points with poly-disperse radii (diameters 0.5-1.5 mm) and a skin.
    fn particles() -> impl Strategy<Value = (Vec<Vec3>, Vec<f64>, f64)> {
        positions().prop_flat_map(|x| {
            let n = x.len();
            (
                Just(x),
                prop::collection::vec(0.25 * MM..0.75 * MM, n),
                0.0..0.5 * MM,
            )
        })
    }

    proptest! {
        #[test]
        fn pairs_equal_brute_force((x, radius, skin) in particles()) {
            let ids: Vec<u64> = (0..x.len() as u64).collect();
            let mut list = NeighbourList::new(skin);
            prop_assert!(list.update(&x, &radius, &ids));
            prop_assert!(list.pairs().iter().all(|&(i, j)| i < j));
            prop_assert_eq!(sorted(list.pairs()), brute_force(&x, &radius, skin));
            prop_assert_eq!(list.pairs_and_history_mut().1.len(), list.pairs().len());
        }

        /// Between rebuilds (every particle moved at most skin/2) every touching pair is listed.
        #[test]
        fn no_touching_pair_missed_between_rebuilds(
            (x, radius, skin) in particles(),
            moves in prop::collection::vec((-1.0..1.0, -1.0..1.0, -1.0..1.0).prop_map(vec3), 300),
        ) {
            let ids: Vec<u64> = (0..x.len() as u64).collect();
            let mut list = NeighbourList::new(skin);
            list.update(&x, &radius, &ids);
            let moved: Vec<Vec3> = x
                .iter()
                .zip(&moves)
                .map(|(p, m)| p + m.try_normalize(0.0).unwrap_or_default() * (0.499 * skin))
                .collect();
            prop_assert!(!list.update(&moved, &radius, &ids));
            let listed = sorted(list.pairs());
            for pair in brute_force(&moved, &radius, 0.0) {
                prop_assert!(listed.binary_search(&pair).is_ok(), "touching pair {:?} missed", pair);
            }
        }

        /// Springs follow their pair's ids through a rebuild after a permutation and removals;
        /// pairs new to the list start at zero.
        #[test]
        fn history_follows_ids(
            (x, radius, skin) in particles(),
            shuffle in prop::collection::vec(any::<u32>(), 300),
            keep in prop::collection::vec(prop::bool::weighted(0.8), 300),
            shift in (-1.0..1.0, -1.0..1.0, -1.0..1.0).prop_map(vec3),
            stride in prop_oneof![Just(1u64), Just(7)],
        ) {
            // Stride 1 takes the compact id table, stride 7 the sorted id index.
            let n = x.len();
            let ids: Vec<u64> = (0..n as u64).map(|k| 1000 + stride * k).collect();
            let mut list = NeighbourList::new(skin);
            list.update(&x, &radius, &ids);
            let (pairs, history) = list.pairs_and_history_mut();
            for (&(i, j), h) in pairs.iter().zip(history.iter_mut()) {
                *h = spring_of(ids[i as usize], ids[j as usize]);
            }
            let old: Vec<(u64, u64)> = list
                .pairs()
                .iter()
                .map(|&(i, j)| {
                    let (a, b) = (ids[i as usize], ids[j as usize]);
                    (a.min(b), a.max(b))
                })
                .collect();
            // Drop some particles, shuffle the rest and move them a little.
            let mut order: Vec<usize> = (0..n).filter(|&k| keep[k]).collect();
            order.sort_by_key(|&k| shuffle[k]);
            let x2: Vec<Vec3> = order.iter().map(|&k| x[k] + shift * (0.3 * MM)).collect();
            let r2: Vec<f64> = order.iter().map(|&k| radius[k]).collect();
            let ids2: Vec<u64> = order.iter().map(|&k| ids[k]).collect();
            list.update(&x2, &r2, &ids2);
            prop_assert_eq!(sorted(list.pairs()), brute_force(&x2, &r2, skin));
            let (pairs, history) = list.pairs_and_history_mut();
            for (&(i, j), h) in pairs.iter().zip(history.iter()) {
                let (a, b) = (ids2[i as usize], ids2[j as usize]);
                let expected = if old.contains(&(a.min(b), a.max(b))) { spring_of(a, b) } else { Vec3::zeros() };
                prop_assert_eq!(*h, expected);
            }
        }

        #[test]
        fn sort_order_groups_by_cell((x, radius, skin) in particles()) {
            let ids: Vec<u64> = (0..x.len() as u64).collect();
            let mut list = NeighbourList::new(skin);
            list.update(&x, &radius, &ids);
            let order = list.sort_order(&x);
            let mut seen = order.clone();
            seen.sort_unstable();
            prop_assert_eq!(seen, (0..x.len() as u32).collect::<Vec<_>>());
            let grid = list.grid.unwrap();
            let cells: Vec<usize> = order.iter().map(|&k| grid.index(grid.coords(&x[k as usize]))).collect();
            prop_assert!(cells.windows(2).all(|w| w[0] <= w[1]));
            // Re-ordered, the list finds the same pairs by id.
            let x2: Vec<Vec3> = order.iter().map(|&k| x[k as usize]).collect();
            let r2: Vec<f64> = order.iter().map(|&k| radius[k as usize]).collect();
            let ids2: Vec<u64> = order.iter().map(|&k| ids[k as usize]).collect();
            let by_id = |pairs: &[(u32, u32)], ids: &[u64]| {
                let mut p: Vec<(u64, u64)> = pairs
                    .iter()
                    .map(|&(i, j)| (ids[i as usize].min(ids[j as usize]), ids[i as usize].max(ids[j as usize])))
                    .collect();
                p.sort_unstable();
                p
            };
            let before = by_id(list.pairs(), &ids);
            // Rebuilds unless the order was already sorted (then ids are unchanged).
            prop_assert_eq!(list.update(&x2, &r2, &ids2), ids2 != ids);
            prop_assert_eq!(by_id(list.pairs(), &ids2), before);
        }
    }

    #[test]
    fn rebuilds_when_a_particle_moves_more_than_half_the_skin() {
        let skin = 0.2 * MM;
        let mut x = vec![
            Vec3::zeros(),
            Vec3::new(1.1 * MM, 0.0, 0.0),
            Vec3::new(5.0 * MM, 0.0, 0.0),
        ];
        let radius = vec![0.5 * MM; 3];
        let ids = vec![10, 11, 12];
        let mut list = NeighbourList::new(skin);
        assert!(list.update(&x, &radius, &ids), "first call builds");
        assert_eq!(list.pairs(), &[(0, 1)]);
        assert!(!list.update(&x, &radius, &ids), "nothing moved");
        x[2].y += 0.49 * skin;
        assert!(!list.update(&x, &radius, &ids), "moved less than skin/2");
        x[2].y += 0.02 * skin;
        assert!(
            list.update(&x, &radius, &ids),
            "moved more than skin/2 since the build"
        );
        assert!(
            !list.update(&x, &radius, &ids),
            "the reference moved with the build"
        );
        list.invalidate();
        assert!(list.update(&x, &radius, &ids), "invalidated");
        assert!(
            list.update(&x[..2], &radius[..2], &ids[..2]),
            "count changed"
        );
        assert!(list.update(&x[..2], &radius[..2], &[11, 10]), "ids changed");
        assert_eq!(list.rebuilds(), 5);
    }

    #[test]
    fn history_survives_a_rebuild_and_new_pairs_start_at_zero() {
        let skin = 0.2 * MM;
        let mut x = vec![
            Vec3::zeros(),
            Vec3::new(0.9 * MM, 0.0, 0.0),
            Vec3::new(3.0 * MM, 0.0, 0.0),
        ];
        let radius = vec![0.5 * MM; 3];
        let ids = vec![4, 5, 6];
        let mut list = NeighbourList::new(skin);
        list.update(&x, &radius, &ids);
        let spring = Vec3::new(1e-6, -2e-6, 3e-6);
        list.pairs_and_history_mut().1[0] = spring;
        // Particle 2 comes close: a rebuild, (0, 1) keeps its spring, (1, 2) is new.
        x[2].x = 1.8 * MM;
        assert!(list.update(&x, &radius, &ids));
        let (pairs, history) = list.pairs_and_history_mut();
        let mut got: Vec<_> = pairs.iter().copied().zip(history.iter().copied()).collect();
        got.sort_by_key(|e| e.0);
        assert_eq!(got, vec![((0, 1), spring), ((1, 2), Vec3::zeros())]);
    }

    #[test]
    fn degenerate_inputs() {
        let mut list = NeighbourList::new(0.1 * MM);
        assert!(list.update(&[], &[], &[]));
        assert!(list.pairs().is_empty());
        assert_eq!(list.sort_order(&[]), Vec::<u32>::new());
        // Zero radii and zero skin: nobody pairs, even coincident points.
        let mut zero = NeighbourList::new(0.0);
        zero.update(&[Vec3::zeros(); 3], &[0.0; 3], &[1, 2, 3]);
        assert!(zero.pairs().is_empty());
        // A non-finite position pairs with nobody and does not break the grid.
        let x = [
            Vec3::zeros(),
            Vec3::new(f64::NAN, 0.0, 0.0),
            Vec3::new(f64::INFINITY, 0.0, 0.0),
            Vec3::new(0.5 * MM, 0.0, 0.0),
        ];
        list.update(&x, &[0.5 * MM; 4], &[1, 2, 3, 4]);
        assert_eq!(list.pairs(), &[(0, 3)]);
    }

    #[test]
    fn a_sparse_set_uses_a_bounded_grid() {
        let x = [
            Vec3::zeros(),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0 + 0.5 * MM),
        ];
        let mut list = NeighbourList::new(0.1 * MM);
        list.update(&x, &[0.5 * MM; 3], &[1, 2, 3]);
        assert!(list.grid.unwrap().cells() <= 64);
        assert_eq!(list.pairs(), &[(1, 2)]);
    }
}
