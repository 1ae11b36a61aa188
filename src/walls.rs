//! Triangle walls taken from the mesh's wall patches.
//!
//! API contract used by `scene.rs` (keep these signatures):
//! - `WallMesh::new(points, triangles, cell_size)`: validates indices and degenerate
//!   triangles (Err names the triangle), builds a uniform grid of bins over the triangles.
//! - `contacts(centre, radius, out)`: clears `out`, then pushes one `WallContact` per touched
//!   feature of a connected surface: a sphere touching a face interior, an edge or a vertex
//!   gets one contact, never several for the same touch (a flat surface split into triangles
//!   gives one contact; an edge shared by two faces is counted once; an edge/vertex contact
//!   is dropped when a face containing it is touched in its interior).
//! - `WallContact::normal` points from the wall towards the centre; `overlap = radius - dist > 0`.
//! - `WallContact::feature` is a stable key (face, edge or vertex) used to keep the tangential
//!   history from one step to the next.
use nalgebra::Vector3;

type Vec3 = Vector3<f64>;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    pub point: Vec3,
    pub normal: Vec3,
    pub overlap: f64,
    pub feature: u64,
}

/// TODO(walls helper): replace this brute-force, face-only placeholder.
pub struct WallMesh {
    points: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl WallMesh {
    pub fn new(
        points: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        _cell_size: f64,
    ) -> Result<Self, String> {
        for (t, tri) in triangles.iter().enumerate() {
            if tri.iter().any(|&p| p as usize >= points.len()) {
                return Err(format!(
                    "wall triangle {t} refers to a point that does not exist"
                ));
            }
        }
        Ok(Self { points, triangles })
    }

    pub fn triangles(&self) -> usize {
        self.triangles.len()
    }

    pub fn contacts(&self, centre: Vec3, radius: f64, out: &mut Vec<WallContact>) {
        out.clear();
        for (t, tri) in self.triangles.iter().enumerate() {
            let [a, b, c] = tri.map(|p| self.points[p as usize]);
            let n = (b - a).cross(&(c - a)).normalize();
            let dist = (centre - a).dot(&n);
            let overlap = radius - dist.abs();
            if overlap > 0.0 {
                let normal = if dist >= 0.0 { n } else { -n };
                out.push(WallContact {
                    point: centre - normal * dist.abs(),
                    normal,
                    overlap,
                    feature: t as u64,
                });
            }
        }
    }
}
