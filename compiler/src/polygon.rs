//! Triangulation of planar polygons (`<polygon>` in a scene, SEMANTICS.md §4).
//!
//! A polygon is a closed loop of n >= 3 vertices, convex or concave, wound
//! counter-clockwise seen from its front. [`triangulate`] finds the best-fit
//! plane with Newell's method, projects the loop into that plane and cuts it
//! into n - 2 triangles by ear clipping. The Newell normal is the sum of the
//! loop's edge cross products, so it points to the front and every output
//! triangle `[i0, i1, i2]` has `(v1 - v0) x (v2 - v0)` pointing the same way:
//! the polygon's winding is kept.
//!
//! Degeneracies handled:
//! - consecutive duplicate vertices are skipped (they bound no area);
//! - collinear ("straight") vertices are never the tip of a zero-area ear; they
//!   end up as corners of proper triangles, and only if the clipper would get
//!   stuck otherwise is a straight vertex dropped from the loop (that does not
//!   change the covered region);
//! - a polygon whose vertices are all collinear or coincident is an error, as
//!   is one on which ear clipping fails or whose triangles do not add up to its
//!   area (a self-intersecting loop).

use std::fmt;

use glam::{DVec2, DVec3};

/// Why a polygon could not be triangulated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than three vertices were given (the count is carried).
    TooFewVertices(usize),
    /// A vertex coordinate is NaN or infinite, or so large that the area
    /// overflows.
    NonFinite,
    /// The polygon has no area: all its vertices are collinear or coincident.
    ZeroArea,
    /// Ear clipping found no ear, or the triangles overlap: the polygon is
    /// self-intersecting (or folds back on itself).
    SelfIntersecting,
}

/// The reason alone, to follow e.g. "cannot triangulate this polygon: ".
impl fmt::Display for PolygonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolygonError::TooFewVertices(n) => {
                write!(f, "it has {n} vertices, at least 3 are needed")
            }
            PolygonError::NonFinite => f.write_str("a vertex is not finite"),
            PolygonError::ZeroArea => {
                f.write_str("it has zero area (its vertices are all collinear or coincident)")
            }
            PolygonError::SelfIntersecting => f.write_str("it is self-intersecting"),
        }
    }
}

impl std::error::Error for PolygonError {}

/// Newell's normal of a closed loop: twice its vector area. It points to the
/// side from which the loop is seen counter-clockwise. Computed relative to
/// `origin` to keep the products small.
pub fn newell_normal(points: &[DVec3], origin: DVec3) -> DVec3 {
    let n = points.len();
    let mut sum = DVec3::ZERO;
    for i in 0..n {
        let a = points[i] - origin;
        let b = points[(i + 1) % n] - origin;
        sum += a.cross(b);
    }
    sum
}

/// How far the polygon is from planar: the largest distance of a vertex
/// from its best-fit plane (through the centroid, normal to Newell's
/// normal), divided by the polygon's largest extent. 0 for a planar polygon;
/// `None` when it has no plane (fewer than 3 vertices, zero area, not
/// finite). The caller may warn above a threshold such as 1e-3.
pub fn non_planarity(points: &[DVec3]) -> Option<f64> {
    if points.len() < 3 || points.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let centroid = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let w = newell_normal(points, centroid).try_normalize()?;
    let extent = points
        .iter()
        .map(|p| (*p - centroid).length())
        .fold(0.0_f64, f64::max);
    let off = points
        .iter()
        .map(|p| (*p - centroid).dot(w).abs())
        .fold(0.0_f64, f64::max);
    let r = off / (2.0 * extent);
    r.is_finite().then_some(r)
}

/// Triangulates a planar polygon given as a CCW loop of `points`.
///
/// Returns triangles as indices into `points`, wound like the polygon. A
/// simple polygon without duplicate or straight vertices yields exactly
/// `points.len() - 2` triangles; duplicate consecutive vertices are skipped and
/// a straight vertex may be left out of the triangulation when no proper ear
/// includes it, so in degenerate cases there may be fewer.
pub fn triangulate(points: &[DVec3]) -> Result<Vec<[usize; 3]>, PolygonError> {
    let n = points.len();
    if n < 3 {
        return Err(PolygonError::TooFewVertices(n));
    }
    if points.iter().any(|p| !p.is_finite()) {
        return Err(PolygonError::NonFinite);
    }

    // Centre and scale of the polygon.
    let centroid = points.iter().copied().sum::<DVec3>() / n as f64;
    let scale = points
        .iter()
        .map(|p| (*p - centroid).abs().max_element())
        .fold(0.0_f64, f64::max);
    if !scale.is_finite() {
        return Err(PolygonError::NonFinite);
    }
    if scale == 0.0 {
        return Err(PolygonError::ZeroArea);
    }

    // The absolute error of a projected coordinate: a few ulps of the input's
    // magnitude (centring does not remove the input's own rounding).
    let magnitude = points
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0_f64, f64::max);
    let coord_err = 8.0 * f64::EPSILON * (magnitude + scale);

    let normal = newell_normal(points, centroid);
    let len = normal.length();
    if !len.is_finite() {
        return Err(PolygonError::NonFinite);
    }
    // |normal| is twice the area; its error grows like n * scale * coord_err.
    let area_err = 8.0 * n as f64 * scale * coord_err;
    if len <= area_err {
        return Err(PolygonError::ZeroArea);
    }
    let w = normal / len;

    // Orthonormal basis (u, v, w) with u x v = w, so CCW about w stays CCW in 2D.
    let u = w.any_orthonormal_vector();
    let v = w.cross(u);
    let flat: Vec<DVec2> = points
        .iter()
        .map(|p| {
            let d = *p - centroid;
            DVec2::new(d.dot(u), d.dot(v))
        })
        .collect();

    let tris = ear_clip(&flat, coord_err)?;

    // The triangles of a simple polygon add up to its area; overlapping
    // triangles (a self-intersecting loop) add up to more.
    let polygon_area = shoelace(&flat);
    let triangle_area: f64 = tris
        .iter()
        .map(|t| 0.5 * orient(flat[t[0]], flat[t[1]], flat[t[2]]))
        .sum();
    let tolerance = 1e-9 * polygon_area.abs().max(triangle_area) + area_err;
    if polygon_area <= 0.0 || (triangle_area - polygon_area).abs() > tolerance {
        return Err(PolygonError::SelfIntersecting);
    }
    // The promise to the caller, in 3D: every triangle faces the Newell
    // normal's way. The projection keeps the normal component of each cross
    // product, so this only guards against rounding.
    let faces_front = |t: &[usize; 3]| {
        let [a, b, c] = t.map(|i| points[i]);
        (b - a).cross(c - a).dot(w) > 0.0
    };
    if !tris.iter().all(faces_front) {
        return Err(PolygonError::SelfIntersecting);
    }
    Ok(tris)
}

/// Twice the signed area of triangle (a, b, c): positive when CCW.
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Signed area of a closed 2D loop.
fn shoelace(p: &[DVec2]) -> f64 {
    let n = p.len();
    0.5 * (0..n).map(|i| p[i].perp_dot(p[(i + 1) % n])).sum::<f64>()
}

/// Whether `p` lies in the closed triangle (a, b, c), which is CCW.
fn in_closed_triangle(p: DVec2, a: DVec2, b: DVec2, c: DVec2) -> bool {
    orient(a, b, p) >= 0.0 && orient(b, c, p) >= 0.0 && orient(c, a, p) >= 0.0
}

/// Ear clipping of a CCW loop in 2D; `coord_err` bounds the error of a
/// coordinate, for the collinearity tolerance.
fn ear_clip(p: &[DVec2], coord_err: f64) -> Result<Vec<[usize; 3]>, PolygonError> {
    let n = p.len();

    // The loop as a doubly linked list, without consecutive duplicates.
    let mut ring: Vec<usize> = Vec::with_capacity(n);
    for i in 0..n {
        match ring.last() {
            Some(&last) if p[last] == p[i] => {}
            _ => ring.push(i),
        }
    }
    while ring.len() > 1 && ring.first().map(|&i| p[i]) == ring.last().map(|&i| p[i]) {
        ring.pop();
    }
    if ring.len() < 3 {
        return Err(PolygonError::ZeroArea);
    }
    let m = ring.len();
    let mut next: Vec<usize> = (0..m).map(|k| (k + 1) % m).collect();
    let mut prev: Vec<usize> = (0..m).map(|k| (k + m - 1) % m).collect();
    let pt = |k: usize| p[ring[k]];

    // Signed turn at `k` classified with a tolerance for rounding: > 0 convex,
    // 0 straight, < 0 reflex.
    let turn = |a: DVec2, b: DVec2, c: DVec2| -> i8 {
        let o = orient(a, b, c);
        let tol = 4.0 * coord_err * ((b - a).length() + (c - a).length());
        if o > tol {
            1
        } else if o < -tol {
            -1
        } else {
            0
        }
    };

    let mut tris = Vec::with_capacity(m - 2);
    let mut remaining = m;
    let mut cur = 0;
    // Candidates examined since the last clip; a full lap without one is stuck.
    let mut since_clip = 0;

    while remaining > 3 {
        let (a, c) = (prev[cur], next[cur]);
        let (pa, pb, pc) = (pt(a), pt(cur), pt(c));
        let is_ear = turn(pa, pb, pc) > 0 && {
            // No other vertex of the loop may lie in the closed ear, except
            // copies of the ear's own corners (a loop touching itself there).
            let mut k = next[c];
            let mut clear = true;
            while k != a {
                let q = pt(k);
                if q != pa && q != pb && q != pc && in_closed_triangle(q, pa, pb, pc) {
                    clear = false;
                    break;
                }
                k = next[k];
            }
            clear
        };
        if is_ear {
            tris.push([ring[a], ring[cur], ring[c]]);
            next[a] = c;
            prev[c] = a;
            remaining -= 1;
            cur = c;
            since_clip = 0;
            continue;
        }
        since_clip += 1;
        if since_clip <= remaining {
            cur = c;
            continue;
        }
        // Stuck: drop one straight vertex that lies between its neighbours
        // (it bounds no area), then try again.
        let mut k = cur;
        let mut dropped = false;
        let lap = remaining;
        for _ in 0..lap {
            let (ka, kc) = (prev[k], next[k]);
            let (qa, qb, qc) = (pt(ka), pt(k), pt(kc));
            if turn(qa, qb, qc) == 0 && (qa - qb).dot(qc - qb) < 0.0 {
                next[ka] = kc;
                prev[kc] = ka;
                remaining -= 1;
                cur = kc;
                dropped = true;
                break;
            }
            k = kc;
        }
        if !dropped {
            return Err(PolygonError::SelfIntersecting);
        }
        since_clip = 0;
    }

    let (a, c) = (prev[cur], next[cur]);
    match turn(pt(a), pt(cur), pt(c)) {
        1 => tris.push([ring[a], ring[cur], ring[c]]),
        // A straight last triangle covers nothing.
        0 if !tris.is_empty() => {}
        _ => return Err(PolygonError::SelfIntersecting),
    }
    Ok(tris)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn tri_normal(points: &[DVec3], t: [usize; 3]) -> DVec3 {
        (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]])
    }

    /// Checks the invariants of a triangulation and returns its total area.
    fn check(points: &[DVec3], tris: &[[usize; 3]]) -> f64 {
        let normal = newell_normal(points, DVec3::ZERO);
        let mut area = 0.0;
        for &t in tris {
            assert!(
                t.iter().all(|&i| i < points.len()),
                "index out of range: {t:?}"
            );
            let tn = tri_normal(points, t);
            assert!(
                tn.dot(normal) > 0.0,
                "triangle {t:?} is not wound like the polygon"
            );
            area += 0.5 * tn.length();
        }
        area
    }

    fn xy(points: &[(f64, f64)]) -> Vec<DVec3> {
        points.iter().map(|&(x, y)| DVec3::new(x, y, 0.0)).collect()
    }

    #[test]
    fn square() {
        let p = xy(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 2);
        assert!((check(&p, &tris) - 1.0).abs() < 1e-12);
        // Front faces +z.
        for &t in &tris {
            assert!(tri_normal(&p, t).z > 0.0);
        }
    }

    #[test]
    fn clockwise_square_keeps_its_winding() {
        let p = xy(&[(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 2);
        for &t in &tris {
            assert!(tri_normal(&p, t).z < 0.0);
        }
    }

    #[test]
    fn l_shape_concave() {
        // An L of area 3: a 2x2 square with the top-right unit square cut out.
        let p = xy(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 4);
        assert!((check(&p, &tris) - 3.0).abs() < 1e-12);
        for &t in &tris {
            assert!(tri_normal(&p, t).z > 0.0, "triangle {t:?} is not CCW");
        }
        // Starting the loop at the reflex vertex changes nothing.
        let mut rotated = p.clone();
        rotated.rotate_left(3);
        let tris = triangulate(&rotated).unwrap();
        assert!((check(&rotated, &tris) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn collinear_vertices() {
        // A unit square with extra vertices on its edges: 8 vertices, 6 proper
        // triangles, every vertex used.
        let p = xy(&[
            (0.0, 0.0),
            (0.5, 0.0),
            (1.0, 0.0),
            (1.0, 0.5),
            (1.0, 1.0),
            (0.5, 1.0),
            (0.0, 1.0),
            (0.0, 0.5),
        ]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 6);
        assert!((check(&p, &tris) - 1.0).abs() < 1e-12);
        for &t in &tris {
            assert!(
                tri_normal(&p, t).length() > 1e-9,
                "zero-area triangle {t:?}"
            );
        }
        let mut used = vec![false; p.len()];
        tris.iter().flatten().for_each(|&i| used[i] = true);
        assert!(used.iter().all(|&u| u));

        // A triangle with two extra points on one edge.
        let p = xy(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (0.0, 3.0)]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 3);
        assert!((check(&p, &tris) - 4.5).abs() < 1e-12);
    }

    #[test]
    fn duplicate_vertices_are_skipped() {
        let p = xy(&[
            (0.0, 0.0),
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.0, 0.0),
        ]);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 2);
        assert!((check(&p, &tris) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn tilted_pentagon() {
        // A concave pentagon (a "house" with a notch) in a tilted plane.
        let flat = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.8), (0.0, 2.0)];
        let area2d = shoelace(&flat.map(|(x, y)| DVec2::new(x, y)));
        let w = DVec3::new(1.0, 2.0, 3.0).normalize();
        let u = DVec3::new(2.0, -1.0, 0.0).normalize();
        let v = w.cross(u);
        let origin = DVec3::new(5.0, -3.0, 7.0);
        let p: Vec<DVec3> = flat.iter().map(|&(x, y)| origin + x * u + y * v).collect();
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), 3);
        assert!((check(&p, &tris) - area2d).abs() < 1e-9);
        for &t in &tris {
            assert!(tri_normal(&p, t).dot(w) > 0.0);
        }
        // The Newell normal is the plane's normal, twice the area long.
        let nn = newell_normal(&p, origin);
        assert!((nn.normalize() - w).length() < 1e-12);
        assert!((nn.length() - 2.0 * area2d).abs() < 1e-9);
    }

    #[test]
    fn errors() {
        assert_eq!(triangulate(&[]), Err(PolygonError::TooFewVertices(0)));
        let two = xy(&[(0.0, 0.0), (1.0, 0.0)]);
        assert_eq!(triangulate(&two), Err(PolygonError::TooFewVertices(2)));
        let line = xy(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
        assert_eq!(triangulate(&line), Err(PolygonError::ZeroArea));
        let point = xy(&[(1.0, 1.0), (1.0, 1.0), (1.0, 1.0)]);
        assert_eq!(triangulate(&point), Err(PolygonError::ZeroArea));
        let nan = xy(&[(0.0, 0.0), (f64::NAN, 0.0), (0.0, 1.0)]);
        assert_eq!(triangulate(&nan), Err(PolygonError::NonFinite));
        // A bow tie: two lobes of different size wound opposite ways.
        let bowtie = xy(&[(0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 1.0)]);
        assert_eq!(triangulate(&bowtie), Err(PolygonError::SelfIntersecting));
        // A star pentagram (each edge crosses two others).
        let star: Vec<DVec3> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                DVec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        assert_eq!(triangulate(&star), Err(PolygonError::SelfIntersecting));
        assert!(!PolygonError::ZeroArea.to_string().is_empty());
    }

    #[test]
    fn comb_and_spiral() {
        // A comb: a base 1 high and `teeth` teeth 1 wide and 3 high, 1 apart.
        let teeth = 12;
        let mut flat = vec![(0.0, 0.0), (2.0 * teeth as f64 - 1.0, 0.0)];
        for k in (0..teeth).rev() {
            let x = 2.0 * k as f64;
            flat.extend([(x + 1.0, 4.0), (x, 4.0)]);
            if k > 0 {
                flat.extend([(x, 1.0), (x - 1.0, 1.0)]);
            }
        }
        // Down the first tooth's left edge back to the start.
        let p = xy(&flat);
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), p.len() - 2);
        let exact = (2.0 * teeth as f64 - 1.0) + 3.0 * teeth as f64;
        assert!((check(&p, &tris) - exact).abs() < 1e-9);

        // A spiral strip two turns long: deeply concave. Outer arm out,
        // inner arm back; consecutive turns are 2 pi apart, the strip 3 wide.
        let steps = 200;
        let theta = |k: usize| 4.0 * std::f64::consts::PI * k as f64 / steps as f64;
        let arm = |r0: f64, k: usize| DVec2::from_angle(theta(k)) * (r0 + theta(k));
        let flat: Vec<DVec2> = (0..=steps)
            .map(|k| arm(4.0, k))
            .chain((0..=steps).rev().map(|k| arm(1.0, k)))
            .collect();
        let exact = shoelace(&flat);
        let p: Vec<DVec3> = flat.iter().map(|q| DVec3::new(q.x, q.y, 0.0)).collect();
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), p.len() - 2);
        assert!((check(&p, &tris) - exact).abs() < 1e-9 * exact);
    }

    #[test]
    fn planarity() {
        let square = xy(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        assert_eq!(non_planarity(&square), Some(0.0));
        let mut bent = square.clone();
        bent[2].z = 0.1;
        let r = non_planarity(&bent).unwrap();
        assert!(r > 0.01 && r < 0.1, "{r}");
        assert_eq!(non_planarity(&square[..2]), None);
        assert_eq!(
            non_planarity(&xy(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)])),
            None
        );
        // A bent quad still triangulates, facing the Newell normal.
        let tris = triangulate(&bent).unwrap();
        assert_eq!(tris.len(), 2);
        check(&bent, &tris);
    }

    #[test]
    fn large_convex_polygon() {
        let n = 2000;
        let p: Vec<DVec3> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                DVec3::new(a.cos(), 0.0, -a.sin())
            })
            .collect();
        let tris = triangulate(&p).unwrap();
        assert_eq!(tris.len(), n - 2);
        let area = check(&p, &tris);
        let exact = 0.5 * n as f64 * (std::f64::consts::TAU / n as f64).sin();
        assert!((area - exact).abs() < 1e-9);
    }

    proptest! {
        #[test]
        fn star_shaped_polygons(
            gaps in prop::collection::vec(1.0f64..1.9, 3..40),
            radii in prop::collection::vec(0.2f64..1.0, 40),
            theta in 0.0f64..std::f64::consts::PI,
            phi in 0.0f64..std::f64::consts::TAU,
            spin in 0.0f64..std::f64::consts::TAU,
            offset in prop::array::uniform3(-100.0f64..100.0),
            size in prop::sample::select(vec![1e-3, 1.0, 1e3]),
        ) {
            // Angles with every gap below pi make a simple CCW star around 0.
            let total: f64 = gaps.iter().sum();
            let mut angle = 0.0;
            let flat: Vec<DVec2> = gaps
                .iter()
                .zip(&radii)
                .map(|(g, r)| {
                    let q = DVec2::from_angle(angle) * *r * size;
                    angle += g / total * std::f64::consts::TAU;
                    q
                })
                .collect();
            let area2d = shoelace(&flat);
            let w = DVec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let u0 = w.any_orthonormal_vector();
            let u = u0 * spin.cos() + w.cross(u0) * spin.sin();
            let v = w.cross(u);
            let o = DVec3::from(offset);
            let p: Vec<DVec3> = flat.iter().map(|q| o + q.x * u + q.y * v).collect();

            let tris = triangulate(&p).unwrap();
            prop_assert_eq!(tris.len(), p.len() - 2);
            let area = check(&p, &tris);
            prop_assert!((area - area2d).abs() <= 1e-9 * area2d, "area {} vs {}", area, area2d);

            // The same polygon with a straight vertex in the middle of every
            // other edge: same area, no zero-area triangle.
            let mut with_mid = Vec::new();
            for (k, q) in p.iter().enumerate() {
                with_mid.push(*q);
                if k % 2 == 0 {
                    with_mid.push(q.lerp(p[(k + 1) % p.len()], 0.5));
                }
            }
            let tris = triangulate(&with_mid).unwrap();
            prop_assert!(tris.len() <= with_mid.len() - 2);
            let area = check(&with_mid, &tris);
            prop_assert!((area - area2d).abs() <= 1e-9 * area2d, "area {} vs {}", area, area2d);
            for &t in &tris {
                let tn = tri_normal(&with_mid, t).length();
                prop_assert!(tn > 1e-12 * size * size, "sliver {:?}: {}", t, tn);
            }
        }
    }
}
