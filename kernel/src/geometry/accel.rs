//! Intersectors: closest hit and any hit over the blob's triangles.
//!
//! [`LinearIntersector`] tests every triangle; [`BvhIntersector`] traverses
//! the compiler's binary BVH (depth-first nodes: the left child follows its
//! parent, `index` is the right child; leaves hold `count` triangles from
//! `index`). Both return the same closest hit: the smallest `t`, ties broken
//! by document order (`wins_tie`: the tri-info `source` of the blob, which
//! the BVH's leaf order does not change, then the blob index). [`Accel`]
//! picks one from the blob (the quantised 8-wide [`Bvh8QIntersector`] when
//! there is a `bvh8q-nodes` section, else a 4-wide or binary BVH, else
//! linear); the renderers are generic over [`Intersector`].

use super::bvh4::{Bvh4Intersector, Bvh4QIntersector, Bvh8QIntersector};
use super::flat::{FlatIntersector, FLAT_UPTO};
use super::triangle::{intersect_sheared, ShearedRay, TriHit};
use super::{gamma, Ray};
use formats::{BvhNode, TriInfo, Triangle};
use glam::Vec3;

/// The closest intersection found along a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    /// Barycentrics of the hit point on the triangle.
    pub b: [f32; 3],
    /// Index into the blob's triangles.
    pub tri: u32,
}

/// Something that can answer ray queries over the scene's triangles.
pub trait Intersector: Sync {
    /// The closest hit with `t` in `(0, t_max]`, ties broken by document
    /// order (`wins_tie`).
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit>;
    /// Whether anything is hit with `t` in `(0, t_max]` (shadow rays); stops
    /// at the first hit.
    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool;
    /// [`Intersector::closest_hit`] for each `(ray, t_max)`, into `out[i]`
    /// (the first `min(rays.len(), out.len())`). Intersectors that wait on
    /// memory interleave the rays; the answers are those of one ray at a
    /// time.
    fn closest_hits(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = self.closest_hit(ray, *t_max);
        }
    }
    /// [`Intersector::any_hit`] for each ray, as [`Intersector::closest_hits`].
    fn any_hits(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = self.any_hit(ray, *t_max);
        }
    }
    /// [`Intersector::closest_hits`] for rays that mostly start near one
    /// another and point the same way (camera rays of neighbouring
    /// pixels), which an intersector may trace together (as Embree's
    /// coherent flag); the same answers.
    fn closest_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        self.closest_hits(rays, out)
    }
    /// [`Intersector::any_hits`] for coherent rays, as
    /// [`Intersector::closest_hits_coherent`].
    fn any_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        self.any_hits(rays, out)
    }
}

/// `I` with batch queries that trace each ray to the end before the next
/// (the trait's own loops), for timing against the interleaving ones.
pub struct OneAtATime<'a, I: ?Sized>(pub &'a I);

impl<I: Intersector + ?Sized> Intersector for OneAtATime<'_, I> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        self.0.closest_hit(ray, t_max)
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        self.0.any_hit(ray, t_max)
    }
}

/// `I` whose batch queries are its coherent ones
/// ([`Intersector::closest_hits_coherent`]), for timing them.
pub struct Coherent<'a, I: ?Sized>(pub &'a I);

impl<I: Intersector + ?Sized> Intersector for Coherent<'_, I> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        self.0.closest_hit(ray, t_max)
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        self.0.any_hit(ray, t_max)
    }

    fn closest_hits(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        self.0.closest_hits_coherent(rays, out)
    }

    fn any_hits(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        self.0.any_hits_coherent(rays, out)
    }
}

/// Whether hit triangle `a` wins a tie (equal `t`) against `b`: the one
/// earlier in document order (`order[i].source`, SEMANTICS §10), then the
/// lower blob index. An empty `order` (a blob-free test intersector) leaves
/// the blob index alone.
#[inline]
pub(crate) fn wins_tie(order: &[TriInfo], a: u32, b: u32) -> bool {
    match (order.get(a as usize), order.get(b as usize)) {
        (Some(x), Some(y)) if x.source != y.source => x.source < y.source,
        _ => a < b,
    }
}

/// Makes the hit `h` on triangle `i` the closest hit `best` where it is
/// nearer, or as near and wins the tie ([`wins_tie`]); whether it did.
#[inline(always)]
pub(crate) fn keep_closest(order: &[TriInfo], best: &mut Option<Hit>, h: TriHit, i: u32) -> bool {
    let closer = best.is_none_or(|b| h.t < b.t || (h.t == b.t && wins_tie(order, i, b.tri)));
    if closer {
        *best = Some(Hit {
            t: h.t,
            b: h.b,
            tri: i,
        });
    }
    closer
}

/// The watertight test of a blob triangle record.
#[inline(always)]
pub(crate) fn intersect_record(ray: &ShearedRay, t_max: f32, tri: &Triangle) -> Option<TriHit> {
    let [a, b, c] = tri.v.map(Vec3::from_array);
    intersect_sheared(ray, t_max, a, b, c)
}

/// Tests every triangle, in index order.
#[derive(Clone, Copy, Debug)]
pub struct LinearIntersector<'a> {
    pub triangles: &'a [Triangle],
    /// The blob's tri-info records, for the tie rule (`wins_tie`); empty
    /// for blob order.
    pub order: &'a [TriInfo],
}

/// Whether the CPU has FMA, which the scalar watertight test's
/// `mul_add`s ([`edge_function`](super::triangle::edge_function)) are one
/// instruction each with (in code compiled for it) rather than calls.
pub(crate) fn fma_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `Intersector` for `$ty` from its inherent `closest` and `any`, each
/// compiled a second time with FMA enabled and taken where the CPU has it.
macro_rules! with_fma {
    ($ty:ty) => {
        impl Intersector for $ty {
            fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
                #[cfg(target_arch = "x86_64")]
                if fma_available() {
                    #[target_feature(enable = "fma")]
                    unsafe fn closest(i: &$ty, ray: &Ray, t_max: f32) -> Option<Hit> {
                        i.closest(ray, t_max)
                    }
                    // Safety: the CPU has FMA.
                    return unsafe { closest(self, ray, t_max) };
                }
                self.closest(ray, t_max)
            }

            fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
                #[cfg(target_arch = "x86_64")]
                if fma_available() {
                    #[target_feature(enable = "fma")]
                    unsafe fn any(i: &$ty, ray: &Ray, t_max: f32) -> bool {
                        i.any(ray, t_max)
                    }
                    // Safety: the CPU has FMA.
                    return unsafe { any(self, ray, t_max) };
                }
                self.any(ray, t_max)
            }
        }
    };
}

with_fma!(LinearIntersector<'_>);
with_fma!(BvhIntersector<'_>);

impl LinearIntersector<'_> {
    #[inline(always)]
    fn closest(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let sheared = ShearedRay::new(ray)?;
        let mut best: Option<Hit> = None;
        let mut limit = t_max;
        for (i, tri) in self.triangles.iter().enumerate() {
            if let Some(h) = intersect_record(&sheared, limit, tri) {
                // Strictly closer only: an equal t keeps the lower index.
                if keep_closest(self.order, &mut best, h, i as u32) {
                    limit = h.t;
                }
            }
        }
        best
    }

    #[inline(always)]
    fn any(&self, ray: &Ray, t_max: f32) -> bool {
        let Some(sheared) = ShearedRay::new(ray) else {
            return false;
        };
        // A loop, not `Iterator::any`: its closure would be compiled
        // without the caller's FMA (`with_fma`).
        for tri in self.triangles {
            if intersect_record(&sheared, t_max, tri).is_some() {
                return true;
            }
        }
        false
    }
}

/// Traversal stack depth; a deeper (crafted) BVH falls back to the linear
/// test for that ray rather than failing.
const STACK: usize = 64;

/// Traverses the compiler's binary BVH.
#[derive(Clone, Copy, Debug)]
pub struct BvhIntersector<'a> {
    pub triangles: &'a [Triangle],
    pub nodes: &'a [BvhNode],
    /// As [`LinearIntersector::order`].
    pub order: &'a [TriInfo],
}

/// A ray prepared for slab tests.
struct SlabRay {
    o: Vec3,
    inv_d: Vec3,
}

impl SlabRay {
    fn new(ray: &Ray) -> SlabRay {
        SlabRay {
            o: ray.o,
            inv_d: ray.d.recip(),
        }
    }

    /// pbrt-v4's robust slab test: the entry distance if the box is hit
    /// within `[0, t_max]`. Far distances are scaled by `1 + 2 gamma(3)` so
    /// that rounding never culls a box the ray touches.
    #[inline]
    fn enter(&self, node: &BvhNode, t_max: f32) -> Option<f32> {
        let mut t0 = 0.0f32;
        // `t_max` is loosened too: a triangle hit at `t_max` may lie a few
        // ulps before the entry distance of its box as computed here.
        let mut t1 = t_max * (1.0 + 2.0 * gamma(3));
        for i in 0..3 {
            let mut near = (node.min[i] - self.o[i]) * self.inv_d[i];
            let mut far = (node.max[i] - self.o[i]) * self.inv_d[i];
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            far *= 1.0 + 2.0 * gamma(3);
            // NaN (origin on a slab plane of an axis the ray does not move
            // along) leaves the interval unchanged: conservative.
            t0 = if near > t0 { near } else { t0 };
            t1 = if far < t1 { far } else { t1 };
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }
}

impl BvhIntersector<'_> {
    fn linear(&self) -> LinearIntersector<'_> {
        LinearIntersector {
            triangles: self.triangles,
            order: self.order,
        }
    }
}

impl BvhIntersector<'_> {
    #[inline(always)]
    fn closest(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let nodes = self.nodes;
        let slab = SlabRay::new(ray);
        let sheared = ShearedRay::new(ray)?;
        if nodes.is_empty() || slab.enter(&nodes[0], t_max).is_none() {
            return None;
        }
        let mut best: Option<Hit> = None;
        let mut limit = t_max;
        let mut stack = [(0u32, 0f32); STACK];
        let mut sp = 0usize;
        let mut cur = 0usize;
        loop {
            let node = &nodes[cur];
            let mut next = None;
            if node.count > 0 {
                let first = node.index as usize;
                for i in first..first + node.count as usize {
                    if let Some(h) = intersect_record(&sheared, limit, &self.triangles[i]) {
                        if keep_closest(self.order, &mut best, h, i as u32) {
                            limit = h.t;
                        }
                    }
                }
            } else {
                let (l, r) = (cur + 1, node.index as usize);
                let tl = slab.enter(&nodes[l], limit);
                let tr = slab.enter(&nodes[r], limit);
                next = match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far, t_far) = if b < a { (r, l, a) } else { (l, r, b) };
                        if sp == STACK {
                            return self.linear().closest_hit(ray, t_max);
                        }
                        stack[sp] = (far as u32, t_far);
                        sp += 1;
                        Some(near)
                    }
                    (Some(_), None) => Some(l),
                    (None, Some(_)) => Some(r),
                    (None, None) => None,
                };
            }
            if next.is_none() {
                while sp > 0 {
                    sp -= 1;
                    let (n, t_enter) = stack[sp];
                    if t_enter <= limit * (1.0 + 2.0 * gamma(3)) {
                        next = Some(n as usize);
                        break;
                    }
                }
            }
            match next {
                Some(n) => cur = n,
                None => return best,
            }
        }
    }

    #[inline(always)]
    fn any(&self, ray: &Ray, t_max: f32) -> bool {
        let nodes = self.nodes;
        let slab = SlabRay::new(ray);
        let Some(sheared) = ShearedRay::new(ray) else {
            return false;
        };
        if nodes.is_empty() {
            return false;
        }
        let mut stack = [0u32; STACK];
        let mut sp = 0usize;
        let mut cur = 0usize;
        loop {
            let node = &nodes[cur];
            if slab.enter(node, t_max).is_some() {
                if node.count > 0 {
                    let first = node.index as usize;
                    // A loop: see `LinearIntersector::any`.
                    for tri in &self.triangles[first..first + node.count as usize] {
                        if intersect_record(&sheared, t_max, tri).is_some() {
                            return true;
                        }
                    }
                } else {
                    if sp == STACK {
                        return self.linear().any_hit(ray, t_max);
                    }
                    stack[sp] = node.index;
                    sp += 1;
                    cur += 1;
                    continue;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            cur = stack[sp] as usize;
        }
    }
}

/// The intersector a blob asks for ([`Accel::new`]), or the fastest one
/// that gives the same answers ([`Accel::for_render`]).
#[derive(Clone, Debug)]
pub enum Accel<'a> {
    Linear(LinearIntersector<'a>),
    Flat(FlatIntersector<'a>),
    Bvh(BvhIntersector<'a>),
    Bvh4(Bvh4Intersector<'a>),
    Bvh4Q(Bvh4QIntersector<'a>),
    Bvh8Q(Bvh8QIntersector<'a>),
}

impl<'a> Accel<'a> {
    /// The quantised 4-wide BVH when the blob has one, else the `f32`
    /// 4-wide one, else the binary BVH, else the linear intersector.
    pub fn new(blob: &formats::Blob<'a>) -> Accel<'a> {
        if !blob.bvh8q_nodes.is_empty() {
            Accel::Bvh8Q(
                Bvh8QIntersector::new(blob.triangles, blob.bvh8q_nodes).with_order(blob.tri_info),
            )
        } else if !blob.bvh4q_nodes.is_empty() {
            Accel::Bvh4Q(
                Bvh4QIntersector::new(blob.triangles, blob.bvh4q_nodes).with_order(blob.tri_info),
            )
        } else if !blob.bvh4_nodes.is_empty() {
            Accel::Bvh4(
                Bvh4Intersector::new(blob.triangles, blob.bvh4_nodes).with_order(blob.tri_info),
            )
        } else if blob.bvh_nodes.is_empty() {
            Accel::Linear(LinearIntersector {
                triangles: blob.triangles,
                order: blob.tri_info,
            })
        } else {
            Accel::Bvh(BvhIntersector {
                triangles: blob.triangles,
                nodes: blob.bvh_nodes,
                order: blob.tri_info,
            })
        }
    }

    /// What the renderers and `kernel trace` use: [`Accel::new`], except
    /// that a blob with a BVH over at most [`FLAT_UPTO`] triangles is
    /// traced without it by [`FlatIntersector`] on CPUs with AVX2 (the
    /// same answers, faster there). A `linear` blob keeps the linear
    /// intersector: it is the reference the others are checked against.
    pub fn for_render(blob: &formats::Blob<'a>) -> Accel<'a> {
        let accel = Accel::new(blob);
        if matches!(accel, Accel::Linear(_)) || blob.triangles.len() > FLAT_UPTO {
            return accel;
        }
        match FlatIntersector::new(blob.triangles, blob.tri_info) {
            Some(f) => Accel::Flat(match accel {
                Accel::Bvh8Q(b) => f.with_coherent(b),
                _ => f,
            }),
            None => accel,
        }
    }

    /// `linear`, `flat`, `bvh`, `bvh4`, `bvh4q` or `bvh8q`.
    pub fn name(&self) -> &'static str {
        match self {
            Accel::Linear(_) => "linear",
            Accel::Flat(_) => "flat",
            Accel::Bvh(_) => "bvh",
            Accel::Bvh4(_) => "bvh4",
            Accel::Bvh4Q(_) => "bvh4q",
            Accel::Bvh8Q(_) => "bvh8q",
        }
    }
}

impl Intersector for Accel<'_> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        match self {
            Accel::Linear(i) => i.closest_hit(ray, t_max),
            Accel::Flat(i) => i.closest_hit(ray, t_max),
            Accel::Bvh(i) => i.closest_hit(ray, t_max),
            Accel::Bvh4(i) => i.closest_hit(ray, t_max),
            Accel::Bvh4Q(i) => i.closest_hit(ray, t_max),
            Accel::Bvh8Q(i) => i.closest_hit(ray, t_max),
        }
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        match self {
            Accel::Linear(i) => i.any_hit(ray, t_max),
            Accel::Flat(i) => i.any_hit(ray, t_max),
            Accel::Bvh(i) => i.any_hit(ray, t_max),
            Accel::Bvh4(i) => i.any_hit(ray, t_max),
            Accel::Bvh4Q(i) => i.any_hit(ray, t_max),
            Accel::Bvh8Q(i) => i.any_hit(ray, t_max),
        }
    }

    fn closest_hits(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        match self {
            Accel::Linear(i) => i.closest_hits(rays, out),
            Accel::Flat(i) => i.closest_hits(rays, out),
            Accel::Bvh(i) => i.closest_hits(rays, out),
            Accel::Bvh4(i) => i.closest_hits(rays, out),
            Accel::Bvh4Q(i) => i.closest_hits(rays, out),
            Accel::Bvh8Q(i) => i.closest_hits(rays, out),
        }
    }

    fn any_hits(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        match self {
            Accel::Linear(i) => i.any_hits(rays, out),
            Accel::Flat(i) => i.any_hits(rays, out),
            Accel::Bvh(i) => i.any_hits(rays, out),
            Accel::Bvh4(i) => i.any_hits(rays, out),
            Accel::Bvh4Q(i) => i.any_hits(rays, out),
            Accel::Bvh8Q(i) => i.any_hits(rays, out),
        }
    }

    fn closest_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        match self {
            Accel::Linear(i) => i.closest_hits_coherent(rays, out),
            Accel::Flat(i) => i.closest_hits_coherent(rays, out),
            Accel::Bvh(i) => i.closest_hits_coherent(rays, out),
            Accel::Bvh4(i) => i.closest_hits_coherent(rays, out),
            Accel::Bvh4Q(i) => i.closest_hits_coherent(rays, out),
            Accel::Bvh8Q(i) => i.closest_hits_coherent(rays, out),
        }
    }

    fn any_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        match self {
            Accel::Linear(i) => i.any_hits_coherent(rays, out),
            Accel::Flat(i) => i.any_hits_coherent(rays, out),
            Accel::Bvh(i) => i.any_hits_coherent(rays, out),
            Accel::Bvh4(i) => i.any_hits_coherent(rays, out),
            Accel::Bvh4Q(i) => i.any_hits_coherent(rays, out),
            Accel::Bvh8Q(i) => i.any_hits_coherent(rays, out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;
    use crate::testutil::build_bvh;

    fn random_soup(rng: &mut Rng, n: usize) -> Vec<Triangle> {
        (0..n)
            .map(|_| {
                let c = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0;
                let mut v = [[0.0; 3]; 3];
                for p in &mut v {
                    *p = (c + Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5)
                        .to_array();
                }
                Triangle { v }
            })
            .collect()
    }

    #[test]
    fn closest_hit_prefers_the_nearer_and_then_the_lower_index() {
        let quad = |z: f32| Triangle {
            v: [[-1.0, -1.0, z], [1.0, -1.0, z], [0.0, 1.0, z]],
        };
        // Triangles 1 and 2 coincide; 0 is farther.
        let tris = [quad(-5.0), quad(-2.0), quad(-2.0)];
        let lin = LinearIntersector {
            triangles: &tris,
            order: &[],
        };
        let ray = Ray::new(Vec3::ZERO, Vec3::NEG_Z);
        let h = lin.closest_hit(&ray, f32::INFINITY).unwrap();
        assert_eq!(h.tri, 1);
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!(lin.any_hit(&ray, 3.0));
        assert!(!lin.any_hit(&ray, 1.5));
        assert!(lin.closest_hit(&ray, 1.5).is_none());
        let (reordered, nodes) = build_bvh(&tris);
        // The test builder keeps triangle order, so indices agree.
        assert_eq!(reordered, tris);
        let bvh = BvhIntersector {
            triangles: &reordered,
            nodes: &nodes,
            order: &[],
        };
        assert_eq!(bvh.closest_hit(&ray, f32::INFINITY).unwrap().tri, 1);
    }

    #[test]
    fn bvh_agrees_with_linear() {
        let mut rng = Rng::new(1, 2);
        let tris = random_soup(&mut rng, 300);
        let (tris, nodes) = build_bvh(&tris);
        assert!(nodes.len() > 1);
        let lin = LinearIntersector {
            triangles: &tris,
            order: &[],
        };
        let bvh = BvhIntersector {
            triangles: &tris,
            nodes: &nodes,
            order: &[],
        };
        let mut hits = 0;
        for _ in 0..3000 {
            let o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 14.0 - 2.0;
            let d = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5;
            let ray = Ray::new(o, d);
            let t_max = if rng.uniform() < 0.3 {
                rng.uniform() * 10.0
            } else {
                f32::INFINITY
            };
            let a = lin.closest_hit(&ray, t_max);
            let b = bvh.closest_hit(&ray, t_max);
            assert_eq!(a, b, "ray {ray:?}");
            assert_eq!(lin.any_hit(&ray, t_max), bvh.any_hit(&ray, t_max));
            hits += a.is_some() as u32;
        }
        assert!(hits > 100, "only {hits} hits: the test is too weak");
    }

    #[test]
    fn axis_aligned_rays_through_box_faces() {
        // Rays with zero direction components, starting exactly on slab planes.
        let tris = [Triangle {
            v: [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        }];
        let (tris, nodes) = build_bvh(&tris);
        let bvh = BvhIntersector {
            triangles: &tris,
            nodes: &nodes,
            order: &[],
        };
        let ray = Ray::new(Vec3::new(0.0, 0.25, 1.0), Vec3::NEG_Z);
        let lin = LinearIntersector {
            triangles: &tris,
            order: &[],
        };
        assert_eq!(
            bvh.closest_hit(&ray, f32::INFINITY),
            lin.closest_hit(&ray, f32::INFINITY)
        );
    }
}
