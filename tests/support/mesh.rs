//! Triangle meshes written as scene XML, shared by the end-to-end tests.

use glam::DVec3;
use std::collections::HashMap;
use std::fmt::Write as _;

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub v: Vec<DVec3>,
    pub f: Vec<[usize; 3]>,
}

impl Mesh {
    /// The faces as inline `<triangle>` elements. Shared vertices print the
    /// same text, so they are the same `f32` in the blob.
    pub fn xml(&self) -> String {
        let mut s = String::new();
        for f in &self.f {
            s.push_str("<triangle>");
            for &i in f {
                let _ = write!(s, r#"<vertex v="{}"/>"#, v3(self.v[i]));
            }
            s.push_str("</triangle>\n");
        }
        s
    }

    /// Orients every face so that its normal points away from `centre` (a
    /// point inside a convex mesh).
    pub fn orient_outward(mut self, centre: DVec3) -> Mesh {
        for f in &mut self.f {
            let [a, b, c] = f.map(|i| self.v[i]);
            if (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) < 0.0 {
                f.swap(1, 2);
            }
        }
        self
    }

    /// Orients every face so that its normal points along `n`.
    pub fn orient_along(mut self, n: DVec3) -> Mesh {
        for f in &mut self.f {
            let [a, b, c] = f.map(|i| self.v[i]);
            if (b - a).cross(c - a).dot(n) < 0.0 {
                f.swap(1, 2);
            }
        }
        self
    }

    pub fn translated(mut self, by: DVec3) -> Mesh {
        for v in &mut self.v {
            *v += by;
        }
        self
    }
}

/// Shortest round-trip decimal of an `f64` (so an `f32` printed through it
/// is read back exactly).
pub fn num(x: f64) -> String {
    format!("{x}")
}

pub fn v3(v: DVec3) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// An icosahedron subdivided `levels` times, on the unit sphere.
pub fn icosphere(levels: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut f = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::new();
        let mut m = |a: usize, b: usize, v: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) * 0.5).normalize());
                v.len() - 1
            })
        };
        let mut g = Vec::with_capacity(f.len() * 4);
        for [a, b, c] in f {
            let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
            g.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = g;
    }
    Mesh { v, f }.orient_outward(DVec3::ZERO)
}
