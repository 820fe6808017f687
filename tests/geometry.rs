//! Geometry robustness, end to end (SEMANTICS §3, §4, §10; DESIGN "Numerics").
//!
//! Scenes are written as XML the way a user would, compiled by `scenec` once
//! with `<intersector type="linear"/>` and once with `bvh`, and queried
//! through the kernel:
//!
//! 1. watertightness: rays from inside closed meshes never escape;
//! 2. spawned rays never re-hit the triangle they leave, and shadow rays
//!    between mutually visible points are never occluded;
//! 3. grazing rays, rays in a triangle's plane, rays along box faces;
//! 4. degenerate triangles in a hand-built blob;
//! 5. `linear` and `bvh` agree on random scenes (proptest);
//! 6. rendered rooms: no light leaks, no shadow acne;
//!
//! at scales 1e-4 to 1e6 and translations up to 1e5.
//!
//! Every query runs on each intersector a scene has ([`isects`]): the
//! `linear` blob's (which must hold no BVH), the `bvh` blob's through
//! `Accel::new` (the compiler's binary or 4-wide BVH; skipped while the blob
//! has none), and a [`BvhIntersector`] over a BVH built here ([`test_bvh`])
//! whose boxes are the exact triangle bounds, so that the kernel's slab test
//! meets its edge cases (origins on slab planes, zero direction components)
//! whatever the compiler emits.
//!
//! Translations are limited by what f32 can hold: 1e5, but no more than
//! 1e5 x the scale ([`places`]; the renders, 10 x the scale, see
//! [`render_places`]). Where a check has a tolerance, its comment says
//! which rounding it absorbs.

use formats::{AlignedBuf, Blob, BvhNode, Camera, Light, Triangle};
use glam::{DMat3, DVec3, Vec3};
use kernel::geometry::{
    hit_point, intersect_triangle, spawn_ray, spawn_ray_to, spawn_ray_to_point, Accel,
    BvhIntersector, Hit, Intersector, LinearIntersector, Ray, SHADOW_EPSILON,
};
use kernel::sampling::{sample_uniform_sphere, sample_uniform_triangle, Rng};
use kernel::testutil::{build_bvh_with_leaves, SceneBuilder};
use kiln_tests::compile_text;
use kiln_tests::mesh::{icosphere, num, v3, Mesh};
use std::collections::HashMap;
use std::fmt::Write as _;

const INF: f32 = f32::INFINITY;
const TORUS: &[u8] = include_bytes!("../scenes/assets/torus.obj");

// ---------------------------------------------------------------------------
// Meshes (local coordinates, f64)
// ---------------------------------------------------------------------------

fn v3f(v: Vec3) -> String {
    v3(v.as_dvec3())
}

/// The cube `[-1, 1]^3` with `n x n` quads per face, vertices shared
/// between faces.
fn cube(n: usize) -> Mesh {
    let mut m = Mesh::default();
    let mut index: HashMap<[usize; 3], usize> = HashMap::new();
    let mut vid = |l: [usize; 3], m: &mut Mesh| {
        *index.entry(l).or_insert_with(|| {
            m.v.push(DVec3::from_array(
                l.map(|i| i as f64 / n as f64 * 2.0 - 1.0),
            ));
            m.v.len() - 1
        })
    };
    for axis in 0..3 {
        for side in [0, n] {
            let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let mut q = [[0usize; 3]; 4];
                    for (k, (di, dj)) in [(0, 0), (1, 0), (1, 1), (0, 1)].into_iter().enumerate() {
                        q[k][axis] = side;
                        q[k][b] = i + di;
                        q[k][c] = j + dj;
                    }
                    let q = q.map(|l| vid(l, &mut m));
                    m.f.push([q[0], q[1], q[2]]);
                    m.f.push([q[0], q[2], q[3]]);
                }
            }
        }
    }
    m.orient_outward(DVec3::ZERO)
}

/// The square `[-1, 1]^2` in the plane y = 0, `n x n` quads, facing +y.
fn grid(n: usize) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=n {
        for i in 0..=n {
            let c = |k: usize| k as f64 / n as f64 * 2.0 - 1.0;
            m.v.push(DVec3::new(c(i), 0.0, c(j)));
        }
    }
    let id = |i: usize, j: usize| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            m.f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            m.f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    m.orient_along(DVec3::Y)
}

// ---------------------------------------------------------------------------
// Placement: scale, rotation, translation, as a <transformation>
// ---------------------------------------------------------------------------

/// `world = offset + R (scale p)`, written as
/// `<translation/><rotation/><scale/>` (T R S, SEMANTICS §3).
#[derive(Clone, Copy, Debug)]
struct Place {
    scale: f64,
    offset: DVec3,
    angle_deg: f64,
    axis: DVec3,
}

impl Place {
    fn rot(&self) -> DMat3 {
        DMat3::from_axis_angle(self.axis.normalize(), self.angle_deg.to_radians())
    }

    fn apply(&self, p: DVec3) -> DVec3 {
        self.offset + self.rot() * (p * self.scale)
    }

    fn dir(&self, d: DVec3) -> DVec3 {
        self.rot() * d
    }

    /// World to local.
    fn local(&self, p: DVec3) -> DVec3 {
        self.rot().transpose() * (p - self.offset) / self.scale
    }

    fn xml(&self) -> String {
        let rot = if self.angle_deg != 0.0 {
            format!(
                r#"<rotation angle="{}" axis="{}"/>"#,
                num(self.angle_deg),
                v3(self.axis)
            )
        } else {
            String::new()
        };
        format!(
            r#"<transformation><translation offset="{}"/>{rot}<scale scale="{}"/></transformation>"#,
            v3(self.offset),
            num(self.scale)
        )
    }
}

/// Each scale twice: at the origin and translated. The translation is up to
/// 1e5, but no more than 1e5 x scale: a mesh 1e-4 across cannot sit at 1e5 in
/// `f32` (floats there are 0.0078 apart), so 1e-4 goes to 10.
fn places(scales: &[f64], rotate: bool) -> Vec<Place> {
    let mut v = Vec::new();
    for &s in scales {
        for far in [false, true] {
            let mag = if far { (1e5 * s).min(1e5) } else { 0.0 };
            v.push(Place {
                scale: s,
                offset: DVec3::new(1.0, -0.7, 0.45) * mag,
                angle_deg: if rotate { 37.0 } else { 0.0 },
                axis: DVec3::new(1.0, 2.0, 3.0),
            });
        }
    }
    v
}

// ---------------------------------------------------------------------------
// Compiling and querying
// ---------------------------------------------------------------------------

/// A scene compiled with each intersector.
struct Compiled {
    linear: AlignedBuf,
    bvh: AlignedBuf,
}

fn compile_as(kind: &str, body: &str, extra: &[(&str, &[u8])]) -> AlignedBuf {
    let xml = format!("<scene>\n<intersector type=\"{kind}\"/>\n{body}\n</scene>\n");
    let (diags, out) = compile_text(&xml, extra);
    let out = out.unwrap_or_else(|| panic!("the scene must compile:\n{diags}\n{xml}"));
    AlignedBuf::new(&out.blob)
}

fn compile_both(body: &str, extra: &[(&str, &[u8])]) -> Compiled {
    Compiled {
        linear: compile_as("linear", body, extra),
        bvh: compile_as("bvh", body, extra),
    }
}

impl Compiled {
    fn with<R>(&self, f: impl FnOnce(&Blob, &Blob) -> R) -> R {
        let l = Blob::parse(self.linear.as_bytes()).expect("the compiler writes valid blobs");
        let b = Blob::parse(self.bvh.as_bytes()).expect("the compiler writes valid blobs");
        assert_eq!(
            Accel::new(&l).name(),
            "linear",
            "the compiler builds a BVH only when it is used (SEMANTICS §10)"
        );
        f(&l, &b)
    }
}

/// A BVH over `tris` built here (by `kernel::testutil`): median split on the
/// widest centroid axis, up to `leaf` triangles per leaf, boxes exactly the
/// triangle bounds (so slab planes coincide with axis-aligned geometry).
struct TestBvh {
    tris: Vec<Triangle>,
    nodes: Vec<BvhNode>,
}

fn test_bvh(tris: &[Triangle], leaf: usize) -> TestBvh {
    let (tris, nodes) = build_bvh_with_leaves(tris, leaf);
    TestBvh { tris, nodes }
}

/// One intersector over one triangle array (hit indices index `tris`).
struct Isect<'a> {
    name: String,
    q: Box<dyn Intersector + 'a>,
    tris: &'a [Triangle],
    /// Breaks ties by document order (a blob's `Accel`): two of these must
    /// pick the same triangle even when two are hit at the same t.
    doc_order: bool,
}

impl Isect<'_> {
    fn verts(&self, h: &Hit) -> [Vec3; 3] {
        self.tris[h.tri as usize].v.map(Vec3::from_array)
    }
}

/// The intersectors of a scene: the `linear` blob's, the `bvh` blob's if it
/// has a BVH, and a BVH built here over the linear blob's triangles.
fn isects<'a>(lin: &'a Blob<'a>, bvh: &'a Blob<'a>, own: &'a TestBvh) -> Vec<Isect<'a>> {
    let a = Accel::new(lin);
    assert_eq!(a.name(), "linear");
    let mut v = vec![Isect {
        name: "linear".into(),
        q: Box::new(a),
        tris: lin.triangles,
        doc_order: true,
    }];
    let b = Accel::new(bvh);
    if b.name() != "linear" {
        v.push(Isect {
            name: format!("{} (compiled)", b.name()),
            q: Box::new(b),
            tris: bvh.triangles,
            doc_order: true,
        });
    }
    v.push(Isect {
        name: "bvh (built by the test)".into(),
        q: Box::new(BvhIntersector {
            triangles: &own.tris,
            nodes: &own.nodes,
            order: &[],
        }),
        tris: &own.tris,
        doc_order: false,
    });
    v
}

/// Counts checks and keeps the first few failures.
#[derive(Default)]
struct Report {
    checked: u64,
    failed: u64,
    first: Vec<String>,
}

impl Report {
    fn check(&mut self, ok: bool, msg: impl FnOnce() -> String) {
        self.checked += 1;
        if !ok {
            self.failed += 1;
            if self.first.len() < 10 {
                self.first.push(msg());
            }
        }
    }

    fn assert_ok(&self, what: &str) {
        assert!(
            self.failed == 0,
            "{what}: {} of {} checks failed; the first:\n{}",
            self.failed,
            self.checked,
            self.first.join("\n")
        );
    }
}

fn verts(t: &Triangle) -> [Vec3; 3] {
    t.v.map(Vec3::from_array)
}

/// The unit geometric normal, computed in f64 as the kernel does.
fn normal(t: &Triangle) -> Vec3 {
    let v = t.v.map(|p| Vec3::from_array(p).as_dvec3());
    (v[1] - v[0]).cross(v[2] - v[0]).normalize().as_vec3()
}

fn below(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u32() as usize) % n
}

fn random_ball(rng: &mut Rng, r: f64) -> DVec3 {
    loop {
        let p = DVec3::new(
            rng.uniform() as f64,
            rng.uniform() as f64,
            rng.uniform() as f64,
        ) * 2.0
            - 1.0;
        if p.length_squared() <= 1.0 {
            return p * r;
        }
    }
}

fn axis_dir(k: usize) -> Vec3 {
    let mut d = [0.0f32; 3];
    d[k / 2] = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    Vec3::from_array(d)
}

// ---------------------------------------------------------------------------
// 1. Watertightness
// ---------------------------------------------------------------------------

/// A direction from `o` toward the mesh: at a vertex, a point of an edge,
/// an edge midpoint, a point inside a face (all "targeted": the ray meets
/// the surface by `t = 1`), or a random or axis-aligned direction.
fn aim(rng: &mut Rng, tris: &[Triangle], o: Vec3) -> (Vec3, bool) {
    let v = verts(&tris[below(rng, tris.len())]);
    let k = below(rng, 3);
    let (a, b) = (v[k], v[(k + 1) % 3]);
    match rng.next_u32() % 8 {
        0 | 1 => (a - o, true),
        2 | 3 => {
            let s = rng.uniform();
            (a + s * (b - a) - o, true)
        }
        4 => ((a + b) * 0.5 - o, true),
        5 => {
            let bc = sample_uniform_triangle(rng.uniform2());
            (hit_point(bc, v[0], v[1], v[2]).0 - o, true)
        }
        6 => (sample_uniform_sphere(rng.uniform(), rng.uniform()), false),
        _ => (axis_dir(below(rng, 6)), false),
    }
}

/// The nearest crossing of the ray with a triangle well inside it (every
/// barycentric above 1e-4), computed in f64 from the f32 inputs.
fn clear_crossing(ray: &Ray, tris: &[Triangle]) -> Option<f64> {
    tris.iter()
        .filter_map(|t| crossing(ray, t))
        .filter(|(s, b)| *s > 0.0 && b.iter().all(|&x| x > 1e-4))
        .map(|(s, _)| s)
        .reduce(f64::min)
}

/// Shoots `rays_per_place` rays from points inside the closed mesh `body`
/// (placed at every scale and offset); returns the number of rays.
///
/// Every ray must hit (none escapes). A hit must come no later than the
/// ray's first clear crossing of a triangle (checked in f64 on every fourth
/// ray). On a `convex` mesh a ray aimed at a surface point also meets the
/// surface by `t = 1` (up to the f32 rounding of its target); on a torus
/// it need not: a ray can touch its target tangentially from inside.
fn watertight(
    what: &str,
    body: impl Fn(&Place) -> String,
    extra: &[(&str, &[u8])],
    interior: impl Fn(&mut Rng) -> DVec3,
    convex: bool,
    rays_per_place: usize,
) -> u64 {
    let mut report = Report::default();
    let mut rays = 0u64;
    for (pi, place) in places(&[1e-4, 1.0, 1e6], true).iter().enumerate() {
        let c = compile_both(&body(place), extra);
        c.with(|lin, bvh| {
            let own = test_bvh(lin.triangles, 2);
            let isects = isects(lin, bvh, &own);
            let tris = lin.triangles;
            let mut rng = Rng::new(0x3a_7e12, pi as u64);
            for _ in 0..rays_per_place {
                let o = place.apply(interior(&mut rng)).as_vec3();
                let (d, targeted) = aim(&mut rng, tris, o);
                if d == Vec3::ZERO {
                    continue;
                }
                let ray = Ray::new(o, d);
                rays += 1;
                // How far the f32 target can sit off the surface, in t.
                let slack = 16.0 * f32::EPSILON * (o + d).abs().max_element() / d.length();
                let t_limit = if targeted && convex {
                    1.0 + 1e-3 + slack
                } else {
                    INF
                };
                let t_limit = match rays.is_multiple_of(4).then(|| clear_crossing(&ray, tris)) {
                    Some(Some(s)) => t_limit.min((s * (1.0 + 1e-5)) as f32 + slack),
                    _ => t_limit,
                };
                for is in &isects {
                    let h = is.q.closest_hit(&ray, INF);
                    let ok = h.is_some_and(|h| h.t.is_finite() && h.t > 0.0 && h.t <= t_limit);
                    report.check(ok, || {
                        format!(
                            "{what} {place:?}, {}: ray {ray:?} (targeted: {targeted}) gives {h:?}, must hit by t {t_limit}",
                            is.name
                        )
                    });
                    report.check(is.q.any_hit(&ray, INF), || {
                        format!("{what} {place:?}, {}: any_hit misses {ray:?}", is.name)
                    });
                }
            }
        });
    }
    report.assert_ok(&format!("watertight {what}"));
    rays
}

fn mesh_body(mesh: &Mesh) -> impl Fn(&Place) -> String + '_ {
    move |p| {
        format!(
            "<sceneGraphNode>{}<triangleMesh>{}</triangleMesh></sceneGraphNode>",
            p.xml(),
            mesh.xml()
        )
    }
}

#[test]
fn rays_from_inside_an_icosphere_never_escape() {
    let mesh = icosphere(2);
    assert_eq!(mesh.f.len(), 320);
    let rays = watertight(
        "icosphere",
        mesh_body(&mesh),
        &[],
        |rng| random_ball(rng, 0.6),
        true,
        60_000,
    );
    assert!(rays >= 359_000, "{rays}");
}

#[test]
fn rays_from_inside_a_subdivided_cube_never_escape() {
    let mesh = cube(3);
    assert_eq!(mesh.f.len(), 108);
    let rays = watertight(
        "cube",
        mesh_body(&mesh),
        &[],
        |rng| {
            // Sometimes exactly at the centre, where axis-aligned rays meet
            // face-centre vertices and every slab of the box is symmetric.
            if rng.uniform() < 0.1 {
                DVec3::ZERO
            } else {
                DVec3::new(
                    rng.uniform() as f64,
                    rng.uniform() as f64,
                    rng.uniform() as f64,
                ) * 1.8
                    - 0.9
            }
        },
        true,
        80_000,
    );
    assert!(rays >= 479_000, "{rays}");
}

#[test]
fn rays_from_inside_a_torus_never_escape() {
    // scenes/assets/torus.obj: R = 1, r = 0.35 around the y axis, 960
    // triangles; the faceted tube's inradius is 0.35 cos(pi / 16) = 0.343.
    let rays = watertight(
        "torus",
        |p| {
            format!(
                r#"<sceneGraphNode>{}<triangleMesh filename="torus.obj"/></sceneGraphNode>"#,
                p.xml()
            )
        },
        &[("torus.obj", TORUS)],
        |rng| {
            let phi = rng.uniform() as f64 * std::f64::consts::TAU;
            DVec3::new(phi.cos(), 0.0, phi.sin()) + random_ball(rng, 0.2)
        },
        false,
        30_000,
    );
    assert!(rays >= 179_000, "{rays}");
}

// ---------------------------------------------------------------------------
// 2. Spawned rays and shadow rays
// ---------------------------------------------------------------------------

/// A surface point on `tri`: random barycentrics, or (half the time) the
/// barycentrics a camera-like ray from outside finds.
fn surface_point(rng: &mut Rng, tri: &Triangle) -> Option<(Vec3, Vec3, Vec3)> {
    let v = verts(tri);
    let b = if rng.uniform() < 0.5 {
        sample_uniform_triangle(rng.uniform2())
    } else {
        let (p, _) = hit_point(sample_uniform_triangle(rng.uniform2()), v[0], v[1], v[2]);
        let size = (v[1] - v[0]).length().max((v[2] - v[0]).length());
        let o = p + sample_uniform_sphere(rng.uniform(), rng.uniform()) * 3.0 * size;
        intersect_triangle(&Ray::new(o, p - o), INF, v[0], v[1], v[2])?.b
    };
    let (p, err) = hit_point(b, v[0], v[1], v[2]);
    Some((p, err, normal(tri)))
}

/// A direction on the hemisphere around `n`: uniform, or grazing at
/// 10^-k rad above the plane (k = 1..=6).
fn hemisphere(rng: &mut Rng, n: Vec3) -> Vec3 {
    let s = sample_uniform_sphere(rng.uniform(), rng.uniform());
    if rng.uniform() < 0.5 {
        return if s.dot(n) < 0.0 { -s } else { s };
    }
    let tangent = (s - s.dot(n) * n).normalize();
    let angle = 10f64.powi(-(1 + below(rng, 6) as i32));
    (tangent.as_dvec3() * angle.cos() + n.as_dvec3() * angle.sin())
        .normalize()
        .as_vec3()
}

const SPAWN_SCALES: [f64; 6] = [1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6];

/// From random points of an icosphere: rays spawned to either side (down to
/// 1e-6 rad above the surface) never re-hit their own triangle, inward ones
/// hit the sphere elsewhere, and shadow rays between points on two of its
/// triangles (mutually visible: the sphere is convex) are never occluded.
#[test]
fn spawned_rays_never_re_hit_their_triangle_on_a_sphere() {
    let mesh = icosphere(2);
    let mut report = Report::default();
    let (mut spawned, mut shadow, mut near_coplanar) = (0u64, 0u64, 0u64);
    for (pi, place) in places(&SPAWN_SCALES, true).iter().enumerate() {
        let c = compile_both(&mesh_body(&mesh)(place), &[]);
        c.with(|lin, bvh| {
            let own = test_bvh(lin.triangles, 2);
            let isects = isects(lin, bvh, &own);
            let tris = lin.triangles;
            let mut rng = Rng::new(0x5be4, pi as u64);
            for _ in 0..4000 {
                let i = below(&mut rng, tris.len());
                let Some((p, err, ng)) = surface_point(&mut rng, &tris[i]) else {
                    continue;
                };
                let inward = rng.uniform() < 0.5;
                let side = if inward { -ng } else { ng };
                let w = hemisphere(&mut rng, side);
                if w.dot(side) <= 0.0 {
                    continue;
                }
                let ray = spawn_ray(p, err, ng, w);
                spawned += 1;
                let v = verts(&tris[i]);
                let own_hit = intersect_triangle(&ray, INF, v[0], v[1], v[2]);
                report.check(own_hit.is_none(), || {
                    format!("{place:?}: {ray:?} from {p:?} (err {err:?}) re-hits its triangle {i}: {own_hit:?}")
                });
                for is in &isects {
                    let h = is.q.closest_hit(&ray, INF);
                    if let Some(h) = h {
                        report.check(is.verts(&h) != v && h.t.is_finite() && h.t > 0.0, || {
                            format!("{place:?}, {}: {ray:?} re-hits its triangle: {h:?}", is.name)
                        });
                    }
                    if inward {
                        report.check(h.is_some(), || {
                            format!("{place:?}, {}: inward {ray:?} escapes", is.name)
                        });
                    }
                }
            }
            for _ in 0..2000 {
                let (i, j) = (below(&mut rng, tris.len()), below(&mut rng, tris.len()));
                if i == j {
                    continue;
                }
                let (Some((p, pe, pn)), Some((q, qe, qn))) = (
                    surface_point(&mut rng, &tris[i]),
                    surface_point(&mut rng, &tris[j]),
                ) else {
                    continue;
                };
                // Mutually visible with a margin: each point clearly inside
                // the other's face plane. (Near a shared vertex a point can
                // lie within its error bound of the neighbour's plane; which
                // side the shadow ray starts on is then a coin toss.)
                let margin = 4.0 * (pn.abs().dot(pe) + qn.abs().dot(qe)) as f64;
                let depth = |x: Vec3, t: &Triangle| {
                    -(x.as_dvec3() - Vec3::from(t.v[0]).as_dvec3()).dot(normal(t).as_dvec3())
                };
                if depth(p, &tris[j]) < margin || depth(q, &tris[i]) < margin {
                    near_coplanar += 1;
                    continue;
                }
                for ray in [
                    spawn_ray_to(p, pe, pn, q, qe, qn),
                    spawn_ray_to(q, qe, qn, p, pe, pn),
                ] {
                    shadow += 1;
                    for is in &isects {
                        let t_max = 1.0 - SHADOW_EPSILON;
                        let blocked = is.q.any_hit(&ray, t_max);
                        let h = is.q.closest_hit(&ray, t_max);
                        report.check(!blocked && h.is_none(), || {
                            format!("{place:?}, {}: shadow ray {ray:?} between triangles {i} and {j} is occluded: {h:?}", is.name)
                        });
                    }
                }
            }
        });
    }
    report.assert_ok("spawned rays on an icosphere");
    assert!(
        spawned > 40_000 && shadow > 40_000 && near_coplanar < shadow / 20,
        "{spawned} {shadow} {near_coplanar}"
    );
}

/// Two facing tessellated, tilted planes: shadow rays between points on
/// them (and to a point light between them) are never occluded; rays
/// spawned from the lower one toward the upper one (down to 1e-6 rad above
/// it) never hit the lower plane, not even a neighbouring triangle.
#[test]
fn shadow_rays_between_facing_planes_are_never_occluded() {
    const GAP: f64 = 0.6;
    let low = grid(4);
    let high = grid(4).translated(DVec3::Y * GAP).orient_along(-DVec3::Y);
    let mut report = Report::default();
    let mut rays = 0u64;
    for (pi, place) in places(&SPAWN_SCALES, true).iter().enumerate() {
        let body = format!(
            "<sceneGraphNode>{}<triangleMesh>{}</triangleMesh><triangleMesh>{}</triangleMesh></sceneGraphNode>",
            place.xml(),
            low.xml(),
            high.xml()
        );
        let c = compile_both(&body, &[]);
        c.with(|lin, bvh| {
            let own = test_bvh(lin.triangles, 2);
            let isects = isects(lin, bvh, &own);
            let tris = lin.triangles;
            let is_low = |t: &Triangle| {
                let c = verts(t).iter().fold(DVec3::ZERO, |a, v| a + v.as_dvec3()) / 3.0;
                place.local(c).y < GAP / 2.0
            };
            let (lows, highs): (Vec<usize>, Vec<usize>) =
                (0..tris.len()).partition(|&i| is_low(&tris[i]));
            assert_eq!((lows.len(), highs.len()), (32, 32));
            let light = place.apply(DVec3::new(0.1, GAP / 2.0, -0.2)).as_vec3();
            let mut rng = Rng::new(0xfaced, pi as u64);
            let t_max = 1.0 - SHADOW_EPSILON;
            for _ in 0..3000 {
                let i = lows[below(&mut rng, lows.len())];
                let j = highs[below(&mut rng, highs.len())];
                let (Some((p, pe, pn)), Some((q, qe, qn))) = (
                    surface_point(&mut rng, &tris[i]),
                    surface_point(&mut rng, &tris[j]),
                ) else {
                    continue;
                };
                let up = (q - p).dot(pn).signum() * pn;
                let w = hemisphere(&mut rng, up);
                let shadow = [
                    spawn_ray_to(p, pe, pn, q, qe, qn),
                    spawn_ray_to(q, qe, qn, p, pe, pn),
                    spawn_ray_to_point(p, pe, pn, light),
                    spawn_ray_to_point(q, qe, qn, light),
                ];
                rays += shadow.len() as u64 + 1;
                for is in &isects {
                    for ray in &shadow {
                        let h = is.q.closest_hit(ray, t_max);
                        report.check(!is.q.any_hit(ray, t_max) && h.is_none(), || {
                            format!("{place:?}, {}: shadow ray {ray:?} between mutually visible points is occluded by {h:?}", is.name)
                        });
                    }
                    if w.dot(up) > 0.0 {
                        // Toward the other plane (or out between them): it
                        // may hit the other plane only, never its own.
                        let ray = spawn_ray(p, pe, pn, w);
                        if let Some(h) = is.q.closest_hit(&ray, INF) {
                            let own_plane = is_low(&is.tris[h.tri as usize]);
                            report.check(!own_plane, || {
                                format!("{place:?}, {}: {ray:?} from triangle {i} (w.n = {}) hits its own plane: {h:?}", is.name, w.dot(pn))
                            });
                        }
                    }
                }
            }
        });
    }
    report.assert_ok("shadow rays between facing planes");
    assert!(rays > 150_000, "{rays}");
}

// ---------------------------------------------------------------------------
// 3. Grazing rays, rays in the plane, rays along box faces
// ---------------------------------------------------------------------------

/// Where the ray meets the triangle's plane, in f64 from the f32 inputs,
/// with barycentrics of the crossing.
fn crossing(ray: &Ray, t: &Triangle) -> Option<(f64, [f64; 3])> {
    let (o, d) = (ray.o.as_dvec3(), ray.d.as_dvec3());
    let v = t.v.map(|p| Vec3::from_array(p).as_dvec3());
    let n = (v[1] - v[0]).cross(v[2] - v[0]);
    let dn = d.dot(n);
    if dn == 0.0 {
        return None;
    }
    let s = (v[0] - o).dot(n) / dn;
    let p = o + s * d;
    let nn = n.length_squared();
    let b0 = (v[1] - p).cross(v[2] - p).dot(n) / nn;
    let b1 = (v[2] - p).cross(v[0] - p).dot(n) / nn;
    Some((s, [b0, b1, 1.0 - b0 - b1]))
}

/// Distance of `ray.at(t)` (in f64) from the triangle's plane.
fn plane_distance(ray: &Ray, t: f32, tri: &Triangle) -> f64 {
    let p = ray.o.as_dvec3() + t as f64 * ray.d.as_dvec3();
    let v = tri.v.map(|p| Vec3::from_array(p).as_dvec3());
    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
    (p - v[0]).dot(n).abs()
}

fn max_abs(tris: &[Triangle]) -> f64 {
    tris.iter()
        .flat_map(|t| t.v)
        .flatten()
        .fold(0.0f64, |m, x| m.max((x as f64).abs()))
}

/// Rays that meet a tessellated, tilted plane at 1e-1 .. 1e-6 rad hit it,
/// at a point on the plane (no garbage t).
#[test]
fn grazing_rays_hit_the_plane_they_are_aimed_at() {
    let plane = grid(4);
    let mut report = Report::default();
    let (mut rays, mut skipped) = (0u64, 0u64);
    for (pi, place) in places(&[1e-4, 1.0, 1e6], true).iter().enumerate() {
        let c = compile_both(&mesh_body(&plane)(place), &[]);
        c.with(|lin, bvh| {
            let own = test_bvh(lin.triangles, 2);
            let isects = isects(lin, bvh, &own);
            let tris = lin.triangles;
            let m = max_abs(tris);
            let mut rng = Rng::new(0x9a21, pi as u64);
            // From 2 units back (the triangle hit is wholly ahead of the
            // origin) down to 1e-6 rad; from 0.5 units back (over the
            // triangle itself) down to 1e-4 rad: below that the origin is
            // within ~100 ulps of the plane, where pbrt-v4's conservative
            // t > 0 bound (which keeps spawned rays off their own triangle)
            // cannot tell it from a ray starting on the surface.
            for (k, near) in (1..=6).flat_map(|k| [(k, false), (k, true)]) {
                if near && k > 4 {
                    continue;
                }
                let angle = 10f64.powi(-k);
                let back = if near { 0.5 } else { 2.0 };
                for _ in 0..1000 {
                    // Aim at a point of the inner half of the square, from
                    // either side, at `angle` above the plane, from `back`
                    // units away.
                    let target = DVec3::new(
                        rng.uniform() as f64 - 0.5,
                        0.0,
                        rng.uniform() as f64 - 0.5,
                    );
                    let phi = rng.uniform() as f64 * std::f64::consts::TAU;
                    let side = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
                    let d_local = DVec3::new(
                        phi.cos() * angle.cos(),
                        -side * angle.sin(),
                        phi.sin() * angle.cos(),
                    );
                    let d = place.dir(d_local);
                    let o = place.apply(target) - d * (back * place.scale);
                    let ray = Ray::new(o.as_vec3(), d.as_vec3());
                    // Whether the f32 ray (exact in f64) crosses a triangle
                    // well inside it, ahead of its origin.
                    let crosses = tris.iter().filter_map(|t| crossing(&ray, t)).any(|(s, b)| {
                        s > 0.0 && b.iter().all(|&x| x > 1e-6)
                    });
                    if !crosses {
                        // Rounding the origin to f32 put it on the far side
                        // (1e5 + 5e-7 is 1e5 in f32).
                        skipped += 1;
                        continue;
                    }
                    rays += 1;
                    for is in &isects {
                        let h = is.q.closest_hit(&ray, INF);
                        report.check(h.is_some() && is.q.any_hit(&ray, INF), || {
                            format!("{place:?}, {}: grazing ray at {angle} rad misses: {ray:?}", is.name)
                        });
                        if let Some(h) = h {
                            // No garbage t: the hit point is on the plane up
                            // to a few ulps of the coordinates.
                            let dist = plane_distance(&ray, h.t, &is.tris[h.tri as usize]);
                            report.check(h.t > 0.0 && dist <= 64.0 * f32::EPSILON as f64 * m, || {
                                format!("{place:?}, {}: grazing ray at {angle} rad: t {} is {dist} off the plane (coordinates up to {m}): {ray:?}", is.name, h.t)
                            });
                        }
                    }
                }
            }
        });
    }
    report.assert_ok("grazing rays");
    assert!(rays > 40_000, "{rays} rays, {skipped} skipped");
}

/// Rays exactly in the plane of a triangle (axis-aligned planes: exactly;
/// tilted ones: as exactly as f32 allows) never panic and never report a
/// hit whose point is off the triangle.
#[test]
fn rays_in_the_plane_of_a_triangle_give_no_garbage() {
    let plane = grid(4);
    let mut report = Report::default();
    let mut rays = 0u64;
    for rotate in [false, true] {
        for (pi, place) in places(&[1e-4, 1.0, 1e6], rotate).iter().enumerate() {
            let c = compile_both(&mesh_body(&plane)(place), &[]);
            c.with(|lin, bvh| {
                let own = test_bvh(lin.triangles, 2);
                let isects = isects(lin, bvh, &own);
                let tris = lin.triangles;
                let mut rng = Rng::new(0x1a7e, pi as u64 + 16 * rotate as u64);
                for _ in 0..3000 {
                    let i = below(&mut rng, tris.len());
                    let v = verts(&tris[i]);
                    let (o, _) = hit_point(sample_uniform_triangle(rng.uniform2()), v[0], v[1], v[2]);
                    let d = match below(&mut rng, 3) {
                        // Along an edge, toward a vertex, or toward a point of another triangle.
                        0 => v[1] - v[0],
                        1 => v[below(&mut rng, 3)] - o,
                        _ => {
                            let w = verts(&tris[below(&mut rng, tris.len())]);
                            hit_point(sample_uniform_triangle(rng.uniform2()), w[0], w[1], w[2]).0 - o
                        }
                    };
                    let mut ray = Ray::new(o, d);
                    if !rotate {
                        // The plane is y = offset.y exactly: put the ray in it.
                        ray.o.y = v[0].y;
                        ray.d.y = 0.0;
                    }
                    if ray.d == Vec3::ZERO {
                        continue;
                    }
                    rays += 1;
                    for is in &isects {
                        let h = is.q.closest_hit(&ray, INF);
                        let _ = is.q.any_hit(&ray, INF);
                        let Some(h) = h else { continue };
                        // A hit must be a point of the triangle it names.
                        let t = &is.tris[h.tri as usize];
                        let p = ray.o.as_dvec3() + h.t as f64 * ray.d.as_dvec3();
                        let tv = verts(t).map(|x| x.as_dvec3());
                        let lo = tv[0].min(tv[1]).min(tv[2]);
                        let hi = tv[0].max(tv[1]).max(tv[2]);
                        let slack = (hi - lo).max_element() * 1e-3 + 1e-6 * max_abs(tris);
                        let inside = p.cmpge(lo - slack).all() && p.cmple(hi + slack).all();
                        report.check(h.t.is_finite() && h.t > 0.0 && inside && h.b.iter().all(|b| b.is_finite()), || {
                            format!("{place:?}, {}: in-plane ray {ray:?} reports {h:?} at {p:?}, outside the triangle [{lo:?}, {hi:?}]", is.name)
                        });
                    }
                }
            });
        }
    }
    report.assert_ok("rays in the plane");
    assert!(rays > 30_000, "{rays}");
}

/// Axis-aligned rays with origins exactly on the box's slab planes, rays
/// sliding along its faces, rays through its corners and face centres: the
/// slab test's edge cases (0 * inf) and shared edges and vertices. Each hits
/// the face it is aimed at, at the right t.
#[test]
fn rays_along_box_faces_hit_what_they_are_aimed_at() {
    let bx = cube(2);
    let floor = grid(3).translated(DVec3::new(0.0, -5.0, 0.0));
    let mut report = Report::default();
    let mut rays = 0u64;
    for (pi, place) in places(&[1e-4, 1.0, 1e6], false).iter().enumerate() {
        let body = format!(
            "<sceneGraphNode>{}<triangleMesh>{}</triangleMesh><triangleMesh>{}</triangleMesh></sceneGraphNode>",
            place.xml(),
            bx.xml(),
            floor.xml()
        );
        let c = compile_both(&body, &[]);
        c.with(|lin, bvh| {
            let own = test_bvh(lin.triangles, 1);
            let isects = isects(lin, bvh, &own);
            // The linear blob keeps document order: the box, then the floor.
            let box_tris: Vec<Triangle> = lin.triangles[..bx.f.len()].to_vec();
            let floor_tris = &lin.triangles[bx.f.len()..];
            let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
            for v in box_tris.iter().flat_map(|t| t.v) {
                lo = lo.min(Vec3::from(v));
                hi = hi.max(Vec3::from(v));
            }
            let ext = hi - lo;
            let mut rng = Rng::new(0xb0c5, pi as u64);
            let lerp = |rng: &mut Rng, a: f32, b: f32| a + (b - a) * (0.05 + 0.9 * rng.uniform());
            let mut cases: Vec<(Ray, f64, &str)> = Vec::new();
            for a in 0..3 {
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                for toward_min in [false, true] {
                    for on_max in [false, true] {
                        for _ in 0..40 {
                            // From outside beyond face `a`, in the plane of
                            // face `b`: meets face `a` at its edge with `b`.
                            let mut o = Vec3::ZERO;
                            let face = if toward_min { hi[a] } else { lo[a] };
                            o[a] = if toward_min {
                                hi[a] + ext[a]
                            } else {
                                lo[a] - ext[a]
                            };
                            o[b] = if on_max { hi[b] } else { lo[b] };
                            o[c] = lerp(&mut rng, lo[c], hi[c]);
                            let mut d = Vec3::ZERO;
                            d[a] = if toward_min { -1.0 } else { 1.0 };
                            let t = (face as f64 - o[a] as f64).abs();
                            cases.push((Ray::new(o, d), t, "outside, along a face plane"));
                            // From inside a face (on its slab plane), sliding
                            // along it: meets the opposite face at its edge.
                            let mut o2 = o;
                            o2[a] = lerp(&mut rng, lo[a], hi[a]);
                            let far = if toward_min { lo[a] } else { hi[a] };
                            let t2 = (far as f64 - o2[a] as f64).abs();
                            cases.push((Ray::new(o2, d), t2, "on a face, sliding along it"));
                            // Diagonally within the face plane.
                            let mut d3 = Vec3::ZERO;
                            d3[a] = d[a];
                            d3[c] = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
                            let ta = (far as f64 - o2[a] as f64) / d3[a] as f64;
                            let tc_face = if d3[c] > 0.0 { hi[c] } else { lo[c] };
                            let tc = (tc_face as f64 - o2[c] as f64) / d3[c] as f64;
                            cases.push((
                                Ray::new(o2, d3),
                                ta.min(tc),
                                "on a face, diagonally along it",
                            ));
                        }
                    }
                }
            }
            // From the exact centre along each axis: face-centre vertices.
            let centre = place.apply(DVec3::ZERO).as_vec3();
            for k in 0..6 {
                let d = axis_dir(k);
                let face = if k % 2 == 0 { hi[k / 2] } else { lo[k / 2] };
                cases.push((
                    Ray::new(centre, d),
                    (face as f64 - centre[k / 2] as f64).abs(),
                    "centre to a face centre",
                ));
            }
            // Through each corner along the diagonal, from outside, with a
            // direction that is exact (Sterbenz) so the ray meets the vertex.
            for k in 0..8 {
                let corner = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                let out = (corner - centre).signum();
                let o = (corner.as_dvec3() + out.as_dvec3() * ext.as_dvec3() * 0.25).as_vec3();
                let d = corner - o;
                let exact = (0..3).all(|i| corner[i] as f64 - o[i] as f64 == d[i] as f64);
                if exact {
                    cases.push((Ray::new(o, d), 1.0, "through a corner"));
                }
            }
            // Straight down onto the floor's vertices and edges (a flat box).
            for t in floor_tris {
                let v = verts(t);
                for p in [v[0], (v[0] + v[1]) * 0.5, (v[1] + v[2]) * 0.5] {
                    let o = Vec3::new(p.x, lo.y - ext.y * 0.25, p.z);
                    cases.push((
                        Ray::new(o, Vec3::NEG_Y),
                        (o.y as f64 - p.y as f64),
                        "down onto a floor vertex or edge",
                    ));
                }
            }
            for (ray, t_want, what) in &cases {
                rays += 1;
                for is in &isects {
                    let h = is.q.closest_hit(ray, INF);
                    let ok =
                        h.is_some_and(|h| ((h.t as f64) - t_want).abs() <= 1e-5 * t_want.abs());
                    report.check(ok && is.q.any_hit(ray, INF), || {
                        format!(
                            "{place:?}, {}: {what}: {ray:?} should hit at t {t_want}, gives {h:?}",
                            is.name
                        )
                    });
                }
            }
        });
    }
    report.assert_ok("rays along box faces");
    assert!(rays > 5_000, "{rays}");
}

// ---------------------------------------------------------------------------
// 4. Degenerate triangles that reach the kernel
// ---------------------------------------------------------------------------

/// A blob written by hand, so that triangles the compiler would drop reach
/// the kernel: one grey diffuse material, the given lights, raycasting,
/// optionally a BVH (then `tris` must be in its order).
fn hand_blob(
    tris: &[Triangle],
    nodes: Option<&[BvhNode]>,
    lights: &[Light],
    camera: Camera,
) -> Vec<u8> {
    let mut b = SceneBuilder::new();
    b.mesh(tris, 0);
    if let Some(nodes) = nodes {
        b.given_bvh(nodes.to_vec());
    }
    b.lights.extend_from_slice(lights);
    b.camera = camera;
    b.source = "degenerate.xml".into();
    b.finish()
}

fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> Triangle {
    Triangle { v: [a, b, c] }
}

/// Zero-area, needle, nearly collinear, tiny, huge and duplicated
/// triangles, around the origin (in front of a camera at z = 5).
fn degenerate_soup() -> Vec<Triangle> {
    let up = f32::from_bits(2.0f32.to_bits() + 1);
    let good = tri([-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]);
    let needle = tri([-2.0, 0.3, 0.2], [2.0, 0.3, 0.2], [2.0, 0.300001, 0.2]);
    let collinear = tri([-1.0, -1.0, -1.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
    vec![
        // 0..3: zero area (a point, a repeated vertex, exactly collinear).
        tri([0.1, 0.2, 0.3], [0.1, 0.2, 0.3], [0.1, 0.2, 0.3]),
        tri([-1.0, 0.0, 0.5], [1.0, 0.0, 0.5], [1.0, 0.0, 0.5]),
        collinear,
        // 3: a needle, 4e6 times longer than wide.
        needle,
        // 4: nearly collinear: the last vertex one ulp off the line.
        tri([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, up, 1.0]),
        // 5: tiny (its cross product underflows).
        tri([1e-20, 0.0, 0.0], [0.0, 1e-20, 0.0], [0.0, 0.0, 1e-20]),
        // 6: huge (its cross product overflows).
        tri(
            [-1e30, -1e30, -40.0],
            [1e30, -1e30, -40.0],
            [0.0, 1e30, -40.0],
        ),
        // 7: an ordinary triangle, then duplicates of it and of the others.
        good,
        needle,
        good,
        tri(good.v[1], good.v[2], good.v[0]),
        collinear,
        good,
        // 13: a sliver sharing an edge with the good one.
        tri([-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, -1.0000001, 0.0]),
    ]
}

fn exactly_zero_area(t: &Triangle) -> bool {
    let v = t.v.map(|p| Vec3::from_array(p).as_dvec3());
    (v[1] - v[0]).cross(v[2] - v[0]) == DVec3::ZERO
}

/// Degenerate triangles give no NaN t and no panic; zero-area triangles are
/// never hit; exact duplicates resolve to the lowest index.
#[test]
fn degenerate_triangles_are_harmless_and_duplicates_resolve_to_the_lowest_index() {
    let soup = degenerate_soup();
    let own = test_bvh(&soup, 1);
    let linear = LinearIntersector {
        triangles: &soup,
        order: &[],
    };
    let bvh = BvhIntersector {
        triangles: &own.tris,
        nodes: &own.nodes,
        order: &[],
    };
    let all: [(&str, &dyn Intersector, &[Triangle]); 2] =
        [("linear", &linear, &soup), ("bvh", &bvh, &own.tris)];
    let mut rng = Rng::new(0xde9e, 0);
    let mut report = Report::default();
    let mut hits = [0u32; 2];
    let mut dup_hits = 0;
    for n in 0..60_000 {
        let t = &soup[below(&mut rng, soup.len())];
        let v = verts(t);
        let o = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, 5.0) * 4.0;
        let target = match n % 4 {
            0 => v[below(&mut rng, 3)],
            1 => v[0].lerp(v[1], rng.uniform()),
            2 => hit_point(sample_uniform_triangle(rng.uniform2()), v[0], v[1], v[2]).0,
            _ => Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - 2.0,
        };
        // Some rays exactly along a triangle's edge line.
        let ray = if n % 7 == 0 {
            Ray::new(v[0] - (v[1] - v[0]), v[1] - v[0])
        } else {
            Ray::new(o, target - o)
        };
        let t_max = if n % 5 == 0 {
            rng.uniform() * 10.0
        } else {
            INF
        };
        let mut ts = [None; 2];
        for (k, (name, q, tris)) in all.iter().enumerate() {
            let h = q.closest_hit(&ray, t_max);
            report.check(q.any_hit(&ray, t_max) == h.is_some(), || {
                format!("{name}: any_hit and closest_hit disagree on {ray:?}")
            });
            let Some(h) = h else { continue };
            hits[k] += 1;
            ts[k] = Some(h.t);
            let hit = &tris[h.tri as usize];
            report.check(
                h.t.is_finite()
                    && h.t > 0.0
                    && h.t <= t_max
                    && h.b.iter().all(|b| b.is_finite() && *b >= 0.0),
                || format!("{name}: {ray:?} gives {h:?} on {hit:?}"),
            );
            report.check(!exactly_zero_area(hit), || {
                format!("{name}: {ray:?} hits the zero-area triangle {hit:?}")
            });
            let lowest = tris.iter().position(|t| t == hit).unwrap();
            dup_hits += (tris.iter().filter(|t| *t == hit).count() > 1) as u32;
            report.check(lowest == h.tri as usize, || {
                format!(
                    "{name}: {ray:?} hits triangle {} but its duplicate {lowest} comes first",
                    h.tri
                )
            });
        }
        report.check(ts[0].map(f32::to_bits) == ts[1].map(f32::to_bits), || {
            format!("linear and bvh disagree on {ray:?}: {ts:?}")
        });
    }
    report.assert_ok("degenerate triangles");
    assert!(hits[0] > 10_000 && dup_hits > 1000, "{hits:?} {dup_hits}");
}

/// The degenerate soup rendered (through `Blob::parse`, both intersectors)
/// gives a finite image and no non-finite samples.
#[test]
fn degenerate_triangles_render_finite() {
    let soup = degenerate_soup();
    let own = test_bvh(&soup, 1);
    // The builder's camera (at z = 5, looking down -z, 60 degrees) on 48 x 48.
    let camera = Camera {
        width: 48,
        height: 48,
        ..SceneBuilder::new().camera
    };
    let lights = [
        Light::Point {
            position: [0.5, 0.5, 3.0],
            power: [50.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        },
        Light::Directional {
            direction: Vec3::new(0.2, -0.3, -1.0).normalize().to_array(),
            irradiance: [1.0; 3],
        },
    ];
    for (tris, nodes) in [(&soup, None), (&own.tris, Some(&own.nodes[..]))] {
        let bytes = hand_blob(tris, nodes, &lights, camera);
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).expect("a valid hand-built blob");
        // With the blob's own intersector, and as the renderer picks (the
        // BVH blob without its tree where the CPU has the lanes for it).
        for own in [true, false] {
            let opts = kernel::render::RenderOptions {
                blob_intersector: own,
                ..Default::default()
            };
            let out = kernel::render::render(&blob, &opts).expect("renders");
            let names: &[&str] = match (nodes.is_some(), own) {
                (false, _) => &["linear"],
                (true, true) => &["bvh"],
                (true, false) => &["bvh", "flat"],
            };
            assert!(names.contains(&out.intersector), "{}", out.intersector);
            assert_finite_render(&out);
        }
    }
}

/// No non-finite or negative pixel, and something lit.
fn assert_finite_render(out: &kernel::render::RenderOutput) {
    assert_eq!(out.stats.nonfinite_samples, 0);
    assert!(out
        .image
        .pixels
        .iter()
        .flatten()
        .all(|v| v.is_finite() && *v >= 0.0));
    assert!(
        out.image.pixels.iter().any(|p| p[0] > 0.0),
        "something is lit"
    );
}

// ---------------------------------------------------------------------------
// 5. `linear` and `bvh` agree (property test)
// ---------------------------------------------------------------------------

/// The closest hits of `a` (the reference) and `b` agree: the same t bit for
/// bit, and the same triangle (by vertices: a BVH may reorder them); when
/// two triangles tie at that t, intersectors that break ties by document
/// order must still agree, others may pick either; any-hit agrees too
/// (SEMANTICS §10).
fn same_hit(ray: &Ray, t_max: f32, a: &Isect, b: &Isect) -> Result<(), String> {
    let (ha, hb) = (a.q.closest_hit(ray, t_max), b.q.closest_hit(ray, t_max));
    for (is, h) in [(a, ha), (b, hb)] {
        if is.q.any_hit(ray, t_max) != h.is_some() {
            return Err(format!(
                "{}: any_hit and closest_hit ({h:?}) disagree on {ray:?}, t_max {t_max}",
                is.name
            ));
        }
    }
    match (ha, hb) {
        (None, None) => Ok(()),
        (Some(ha), Some(hb)) => {
            let (va, vb) = (a.verts(&ha), b.verts(&hb));
            if ha.t.to_bits() != hb.t.to_bits() {
                Err(format!(
                    "{} hits at t {} ({:?}), {} at t {} ({:?}): {ray:?}",
                    a.name, ha.t, va, b.name, hb.t, vb
                ))
            } else if va == vb {
                if ha.b.map(f32::to_bits) == hb.b.map(f32::to_bits) {
                    Ok(())
                } else {
                    Err(format!("barycentrics {:?} vs {:?}", ha.b, hb.b))
                }
            } else if a.doc_order && b.doc_order {
                Err(format!(
                    "{} and {} break a tie at t {} differently ({va:?} / {vb:?}) for {ray:?}: both must take the triangle first in document order",
                    a.name, b.name, ha.t
                ))
            } else {
                // A tie: the other triangle is hit at exactly that t.
                let tb = intersect_triangle(ray, t_max, vb[0], vb[1], vb[2]).map(|h| h.t.to_bits());
                if tb == Some(ha.t.to_bits()) {
                    Ok(())
                } else {
                    Err(format!(
                        "{} and {} pick different triangles {va:?} / {vb:?} for {ray:?}",
                        a.name, b.name
                    ))
                }
            }
        }
        _ => Err(format!(
            "{} gives {ha:?}, {} gives {hb:?} for {ray:?}",
            a.name, b.name
        )),
    }
}

/// The bitwise agreement on the rays of the watertightness tests (at
/// vertices, along edges, axis-aligned), where ties and box boundaries are.
#[test]
fn linear_and_bvh_agree_at_vertices_and_edges() {
    let ico = icosphere(2);
    let cu = cube(3);
    type Interior = Box<dyn Fn(&mut Rng) -> DVec3>;
    let meshes: [(&str, String, Interior); 3] = [
        (
            "icosphere",
            ico.xml(),
            Box::new(|rng: &mut Rng| random_ball(rng, 0.6)),
        ),
        (
            "cube",
            cu.xml(),
            Box::new(|rng: &mut Rng| random_ball(rng, 0.9)),
        ),
        (
            "torus",
            String::new(),
            Box::new(|rng: &mut Rng| {
                let phi = rng.uniform() as f64 * std::f64::consts::TAU;
                DVec3::new(phi.cos(), 0.0, phi.sin()) + random_ball(rng, 0.2)
            }),
        ),
    ];
    let mut report = Report::default();
    for (what, tris_xml, interior) in &meshes {
        for (pi, place) in places(&[1e-4, 1.0, 1e6], true).iter().enumerate() {
            let mesh = if tris_xml.is_empty() {
                r#"<triangleMesh filename="torus.obj"/>"#.to_string()
            } else {
                format!("<triangleMesh>{tris_xml}</triangleMesh>")
            };
            let body = format!("<sceneGraphNode>{}{mesh}</sceneGraphNode>", place.xml());
            let c = compile_both(&body, &[("torus.obj", TORUS)]);
            c.with(|lin, bvh| {
                let own = test_bvh(lin.triangles, 2);
                let isects = isects(lin, bvh, &own);
                let mut rng = Rng::new(0xa9ee, pi as u64);
                for _ in 0..6000 {
                    let o = place.apply(interior(&mut rng)).as_vec3();
                    let (d, _) = aim(&mut rng, lin.triangles, o);
                    let ray = Ray::new(o, d);
                    let t_max = if rng.uniform() < 0.2 {
                        rng.uniform()
                    } else {
                        INF
                    };
                    for b in &isects[1..] {
                        let r = same_hit(&ray, t_max, &isects[0], b);
                        report.check(r.is_ok(), || {
                            format!("{what} {place:?}: {}", r.unwrap_err())
                        });
                    }
                }
            });
        }
    }
    report.assert_ok("linear and bvh at vertices and edges");
}

mod agree {
    use super::*;
    use proptest::prelude::*;

    fn sorted(tris: &[Triangle]) -> Vec<[u32; 9]> {
        let mut v: Vec<[u32; 9]> = tris
            .iter()
            .map(|t| {
                let f: Vec<u32> = t.v.iter().flatten().map(|x| x.to_bits()).collect();
                f.try_into().unwrap()
            })
            .collect();
        v.sort();
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

        /// Random triangle soups (with shared vertices, shared edges and
        /// duplicates: faces index a small vertex pool), compiled with each
        /// intersector, at a random scale 1e-4..1e6, near the origin or
        /// translated; random rays, rays at vertices and edges, axis-aligned
        /// rays, with and without t_max.
        #[test]
        fn linear_and_bvh_agree_on_random_soups(
            pool in prop::collection::vec(prop::array::uniform3(-1.0f32..1.0), 3..20),
            faces in prop::collection::vec(prop::array::uniform3(0usize..64), 1..48),
            exp in -4i32..=6,
            far in any::<bool>(),
            rays in prop::collection::vec(
                (prop::array::uniform3(-1.5f32..1.5), 0u8..4, 0usize..64,
                 prop::array::uniform3(-1.0f32..1.0), prop::option::of(0.0f32..3.0)),
                150,
            ),
        ) {
            let s = 10f64.powi(exp);
            let offset = if far { DVec3::new(1.0, -0.7, 0.45) * (1e5 * s).min(1e5) } else { DVec3::ZERO };
            let world = |p: [f32; 3]| (offset + Vec3::from_array(p).as_dvec3() * s).as_vec3();
            let pool: Vec<Vec3> = pool.into_iter().map(world).collect();
            let mut body = String::from("<triangleMesh>");
            for f in &faces {
                body.push_str("<triangle>");
                for &i in f {
                    let _ = write!(body, r#"<vertex v="{}"/>"#, v3f(pool[i % pool.len()]));
                }
                body.push_str("</triangle>");
            }
            body.push_str("</triangleMesh>");
            let c = compile_both(&body, &[]);
            c.with(|lin, bvh| -> Result<(), TestCaseError> {
                prop_assert_eq!(sorted(lin.triangles), sorted(bvh.triangles), "both blobs hold the same triangles");
                if lin.triangles.is_empty() {
                    return Ok(());
                }
                let own = test_bvh(lin.triangles, 2);
                let all = isects(lin, bvh, &own);
                let relinear = Isect {
                    name: "linear over the bvh blob's order".into(),
                    q: Box::new(LinearIntersector { triangles: bvh.triangles, order: &[] }),
                    tris: bvh.triangles,
                    doc_order: false,
                };
                for &(o, kind, k, d, t_max) in &rays {
                    let o = world(o);
                    let d = match kind {
                        0 => Vec3::from_array(d),
                        1 => pool[k % pool.len()] - o,
                        2 => (pool[k % pool.len()] + pool[(k + 1) % pool.len()]) * 0.5 - o,
                        _ => axis_dir(k % 6),
                    };
                    let ray = Ray::new(o, d);
                    let t_max = t_max.map_or(INF, |t| t * s as f32);
                    for b in all.iter().skip(1).chain([&relinear]) {
                        if let Err(e) = same_hit(&ray, t_max, &all[0], b) {
                            return Err(TestCaseError::fail(e));
                        }
                    }
                }
                Ok(())
            })?;
        }
    }
}

// ---------------------------------------------------------------------------
// 6. Rendered rooms: no leaks, no acne
// ---------------------------------------------------------------------------

fn render_blob(buf: &AlignedBuf) -> (kernel::render::RenderOutput, Blob<'_>) {
    let blob = Blob::parse(buf.as_bytes()).unwrap();
    let out = kernel::render::render(&blob, &kernel::render::RenderOptions::default()).unwrap();
    assert_eq!(out.stats.nonfinite_samples, 0);
    (out, blob)
}

fn room_camera(place: &Place, at: DVec3, view: DVec3, up: DVec3, fov: f64) -> String {
    format!(
        r#"<camera eye="{}" view="{}" up="{}" fov="{}" width="32" height="32"/>"#,
        v3(place.apply(at)),
        v3(place.dir(view)),
        v3(place.dir(up)),
        num(fov)
    )
}

const ALBEDO: f64 = 0.6;

/// Scales 1e-4, 1 and 1e6, at the origin and translated by 10 x the scale
/// (1e5 at most). The renders keep at least 2^20 floats across the room: with
/// only a few hundred (a room 1e-4 across at 10, or 1 across at 1e5), a
/// camera ray that meets the floor within its error bound (7 ulps) of a
/// wall leaves with its offset origin on the far side of that wall, and
/// the floor's f32 vertices wander by more than a grazing light's
/// elevation. Neither is a defect of the offset (pbrt-v4 does the same):
/// it is the resolution of f32 (see the spawn tests for large offsets).
fn render_places() -> Vec<Place> {
    let mut v = places(&[1e-4, 1.0, 1e6], true);
    for p in &mut v {
        if p.offset != DVec3::ZERO {
            p.offset = DVec3::new(1.0, -0.7, 0.45) * (10.0 * p.scale).min(1e5);
        }
    }
    v
}

fn room_body(place: &Place, room: &Mesh) -> String {
    format!(
        r#"<sceneGraphNode>{}<triangleMesh><material><diffuse><albedo value="{ALBEDO}"/></diffuse></material>{}</triangleMesh></sceneGraphNode>"#,
        place.xml(),
        room.xml()
    )
}

/// A closed room (a subdivided cube seen from inside) lit only from outside,
/// by point lights above it and just outside a wall's corner and by a
/// grazing directional light, at every scale: every pixel is exactly 0.
#[test]
fn a_closed_room_lit_from_outside_is_black() {
    let room = cube(4);
    for place in render_places() {
        let s = place.scale;
        let power = num(10.0 * s * s);
        let body = format!(
            r#"{}
            <light type="point" position="{}" power="{power}"/>
            <light type="point" position="{}" power="{power}"/>
            <light type="directional" direction="{}" power="3"/>
            {}"#,
            room_camera(
                &place,
                DVec3::new(0.2, -0.3, 0.6),
                DVec3::new(-0.1, -0.5, -1.0),
                DVec3::Y,
                100.0
            ),
            v3(place.apply(DVec3::new(0.3, 1.6, -0.2))),
            v3(place.apply(DVec3::new(1.02, -0.97, -0.99))),
            v3(place.dir(DVec3::new(1.0, -0.03, 0.4))),
            room_body(&place, &room)
        );
        let c = compile_both(&body, &[]);
        for buf in [&c.linear, &c.bvh] {
            let (out, _) = render_blob(buf);
            assert!(
                out.stats.shadow_rays > 500,
                "{place:?}: lights must be tested: {:?}",
                out.stats
            );
            let lit: Vec<(u32, u32, [f32; 3])> = (0..32)
                .flat_map(|y| (0..32).map(move |x| (x, y)))
                .map(|(x, y)| (x, y, out.image.get(x, y)))
                .filter(|p| p.2 != [0.0; 3])
                .collect();
            assert!(
                lit.is_empty(),
                "{place:?} ({}): light leaks into the closed room at {} pixels: {:?}",
                out.intersector,
                lit.len(),
                &lit[..lit.len().min(8)]
            );
        }
    }
}

/// The same room lit by a point light inside: every pixel is the closed
/// form albedo / pi * I cos / d^2 at the point it sees (no acne, no leak of
/// shadow: the room is convex, nothing occludes).
#[test]
fn a_closed_room_lit_by_a_point_light_inside_matches_the_closed_form() {
    let room = cube(4);
    for place in render_places() {
        let s = place.scale;
        let body = format!(
            r#"{}<light type="point" position="{}" power="{}"/>{}"#,
            room_camera(
                &place,
                DVec3::new(0.2, -0.3, 0.6),
                DVec3::new(-0.1, -0.5, -1.0),
                DVec3::Y,
                100.0
            ),
            v3(place.apply(DVec3::new(0.3, 0.6, -0.2))),
            num(10.0 * s * s),
            room_body(&place, &room)
        );
        let c = compile_both(&body, &[]);
        for buf in [&c.linear, &c.bvh] {
            let (out, blob) = render_blob(buf);
            let Light::Point {
                position, power, ..
            } = blob.manifest.lights[0]
            else {
                panic!("a point light");
            };
            let light = Vec3::from_array(position).as_dvec3();
            let intensity = power[0] as f64 / (4.0 * std::f64::consts::PI);
            let cam = kernel::camera::PinholeCamera::new(&blob.manifest.camera);
            let accel = Accel::new(&blob);
            for y in 0..32 {
                for x in 0..32 {
                    let ray = cam.pixel_centre_ray(x, y);
                    let h = accel.closest_hit(&ray, INF).unwrap_or_else(|| {
                        panic!("{place:?}: the camera ray of ({x}, {y}) escapes the room")
                    });
                    let t = &blob.triangles[h.tri as usize];
                    let v = verts(t);
                    let p = hit_point(h.b, v[0], v[1], v[2]).0.as_dvec3();
                    let mut n = normal(t).as_dvec3();
                    if n.dot(ray.d.as_dvec3()) > 0.0 {
                        n = -n;
                    }
                    let to = light - p;
                    let d2 = to.length_squared();
                    let want =
                        ALBEDO / std::f64::consts::PI * intensity * n.dot(to) / d2.sqrt() / d2;
                    let got = out.image.get(x, y)[0] as f64;
                    assert!(
                        (got - want).abs() <= 1e-4 * want,
                        "{place:?} ({}): pixel ({x}, {y}) is {got}, the closed form {want}",
                        out.intersector
                    );
                }
            }
        }
    }
}

/// A tessellated, tilted floor of constant albedo under a directional light
/// at 80, 88 and 89.5 degrees from its normal: every pixel is albedo / pi *
/// E cos(theta) within 1e-4 (a shadow ray that re-hit the floor would make
/// a black pixel: acne).
#[test]
fn a_floor_under_a_grazing_directional_light_has_no_acne() {
    let floor = grid(8);
    let irradiance = 2.0;
    for place in render_places() {
        for theta_deg in [80.0f64, 88.0, 89.5] {
            let (theta, phi) = (theta_deg.to_radians(), 30f64.to_radians());
            let toward_light = DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let body = format!(
                r#"{}<light type="directional" direction="{}" power="{irradiance}"/>{}"#,
                room_camera(
                    &place,
                    DVec3::new(0.1, 1.2, 0.15),
                    DVec3::new(0.05, -1.0, 0.1),
                    DVec3::Z,
                    40.0
                ),
                v3(place.dir(-toward_light)),
                room_body(&place, &floor)
            );
            let c = compile_both(&body, &[]);
            for buf in [&c.linear, &c.bvh] {
                let (out, blob) = render_blob(buf);
                let Light::Directional { direction, .. } = blob.manifest.lights[0] else {
                    panic!("a directional light");
                };
                let wi = -Vec3::from_array(direction).as_dvec3().normalize();
                let cam = kernel::camera::PinholeCamera::new(&blob.manifest.camera);
                let accel = Accel::new(&blob);
                for y in 0..32 {
                    for x in 0..32 {
                        let ray = cam.pixel_centre_ray(x, y);
                        let h = accel.closest_hit(&ray, INF).unwrap_or_else(|| {
                            panic!("{place:?}: the camera ray of ({x}, {y}) misses the floor")
                        });
                        let n = normal(&blob.triangles[h.tri as usize]).as_dvec3();
                        let want = ALBEDO / std::f64::consts::PI * irradiance * n.dot(wi);
                        let got = out.image.get(x, y)[0] as f64;
                        assert!(
                            (got - want).abs() <= 1e-4 * want,
                            "{place:?}, light at {theta_deg} degrees ({}): pixel ({x}, {y}) is {got}, the closed form {want}",
                            out.intersector
                        );
                    }
                }
            }
        }
    }
}
