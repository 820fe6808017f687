//! Traversal of the wide BVHs: 8-wide quantised nodes ([`formats::Bvh8QNode`],
//! what scenec writes), and the 4-wide layouts older blobs carry
//! ([`formats::Bvh4Node`], or its quantised one-cache-line form
//! [`formats::Bvh4QNode`]); quantised planes are decoded exactly as
//! `origin + q * 2^exp` before the slab test. Child tests are SIMD.
//!
//! A wide node holds the boxes of its children SoA, so one pass of lane
//! arithmetic gives every slab test. The slab test is pbrt-v4's robust one:
//! per axis the near and far planes are chosen once per ray by the sign of
//! the inverse direction, far distances are scaled by `1 + 2 gamma(3)`, and
//! a NaN (origin on a slab plane of an axis the ray does not move along)
//! leaves the interval unchanged. Closest-hit queries visit hit children
//! near to far; any-hit queries in slot order. Each hit child is
//! prefetched (a node's cache lines or its leaf's triangles) as soon as the
//! child test has found it, and visited in a step of its own.
//!
//! **Walks.** A ray's traversal is a state machine (`Walk`) advanced one
//! node or leaf per step. A single query runs it to the end; the batch
//! queries ([`Intersector::closest_hits`], [`Intersector::any_hits`]) run
//! eight in turn on scenes of more than 16K triangles, so that while one
//! ray waits for the record its last step prefetched the others work
//! (traversal of a large scene waits on memory at every level). The
//! answers are those of single queries. The coherent batch queries
//! ([`Intersector::closest_hits_coherent`], for camera rays and their
//! shadow rays) trace packets of eight rays in AVX2 lanes (`packet`),
//! with the same answers; on incoherent rays packets are slower, since a
//! packet visits the union of its rays' walks.
//!
//! The child test has three implementations giving bit-identical results
//! (same operations in the same order, `max`/`min` with the same NaN rule):
//! a scalar loop (every target, the only one on aarch64), and SSE code on
//! x86_64 compiled into the whole traversal either with SSE4.1 or with AVX2
//! (VEX encoding) enabled, picked at run time by [`Simd::detect`].
//!
//! Results equal [`LinearIntersector`]'s: the smallest `t`, ties broken by
//! document order (`with_order`: the blob's tri-info `source`, so that a
//! linear blob and a BVH blob of one scene agree), else by the lowest
//! triangle index. Because a nearer-first traversal can meet an equal-`t`
//! triangle that loses the tie first, the limit that culls boxes and
//! triangles after a hit is loosened by a few ulps (`LOOSE`), so that a
//! tied triangle that wins it, in a box visited later, is still tested and
//! then wins the `(t, order)` comparison.

use super::accel::{intersect_record, keep_closest, Hit, Intersector, LinearIntersector};
use super::triangle::{ShearedRay, TriHit};
use super::{gamma, Ray};
use formats::{Bvh4Node, Bvh4QNode, Bvh8QNode, Triangle};
use glam::Vec3;
use std::mem::MaybeUninit;

#[cfg(target_arch = "x86_64")]
mod packet;

/// Far slab distances are scaled by this so that rounding never culls a box
/// the ray touches (pbrt-v4).
const FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);
/// After a hit at `t`, boxes entered beyond `t * LOOSE^2` and triangles
/// beyond `t * LOOSE` are culled: a few ulps more than `t` so that exact
/// ties are still found wherever they are in the tree.
const LOOSE: f32 = 1.0 + 4.0 * gamma(3);
/// Traversal stack entries. A wide level pushes at most 7, and a collapsed
/// binary BVH is at most as deep as the binary one (whose traversal allows
/// 64 levels), but the compiler's trees are far shallower (depth 10 at 1M
/// triangles). A deeper (crafted) BVH that overflows it falls back to the
/// linear test for that ray rather than failing. Not initialised per ray.
const STACK: usize = 128;

/// Which implementation of the child-box test a [`Bvh4Intersector`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// Plain `f32` code, every target.
    Scalar,
    /// SSE child tests, traversal compiled with SSE4.1 (x86_64).
    Sse41,
    /// SSE child tests, traversal compiled with AVX2 and FMA (x86_64).
    Avx2,
}

impl Simd {
    /// The best implementation this CPU supports.
    pub fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
                return Simd::Avx2;
            }
            if is_x86_feature_detected!("sse4.1") {
                return Simd::Sse41;
            }
        }
        Simd::Scalar
    }

    /// Whether this CPU can run `self`.
    pub fn is_available(self) -> bool {
        match self {
            Simd::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Sse41 => is_x86_feature_detected!("sse4.1"),
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// `scalar`, `sse4.1` or `avx2`.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Scalar => "scalar",
            Simd::Sse41 => "sse4.1",
            Simd::Avx2 => "avx2",
        }
    }
}

/// A wide node layout the traversal reads: [`Bvh4Node`] (`f32` boxes,
/// two cache lines), [`Bvh4QNode`] (8-bit boxes, one line) or
/// [`Bvh8QNode`] (8 children, 8-bit boxes, two lines).
pub trait WideNode: Copy + Sync + std::fmt::Debug {
    /// Cache lines per node (prefetched when a child node is entered).
    const LINES: usize;
    /// The child-box tests with `B`'s implementation: bit `i` of the mask
    /// for slot `i`, entry distances in the first 4 or 8 lanes.
    fn test<B: ChildBoxes>(&self, ray: &SlabRay4, limit: f32) -> (u32, [f32; 8]);
    /// Bit `s` set for every slot that holds a child.
    fn used(&self) -> u32;
    /// Slot `s`'s box (min, max), decoded as the child tests decode it.
    fn slot_box(&self, s: usize) -> ([f32; 3], [f32; 3]);
    /// Every slot's box at once: plane `p` (`min_x, min_y, min_z, max_x,
    /// max_y, max_z`) of slot `s` at `[p][s]`, as [`WideNode::slot_box`]
    /// decodes it (slots past the node's width are zero).
    #[inline(always)]
    fn planes(&self) -> [[f32; 8]; 6] {
        let boxes: [_; 4] = std::array::from_fn(|s| self.slot_box(s));
        std::array::from_fn(|p| {
            std::array::from_fn(|s| match boxes.get(s) {
                Some((lo, _)) if p < 3 => lo[p],
                Some((_, hi)) => hi[p - 3],
                None => 0.0,
            })
        })
    }
    fn child(&self, s: usize) -> u32;
    fn count(&self, s: usize) -> u32;
}

impl WideNode for Bvh4Node {
    const LINES: usize = 2;
    #[inline(always)]
    fn test<B: ChildBoxes>(&self, ray: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        widen(B::test(self, ray, limit))
    }
    #[inline(always)]
    fn slot_box(&self, s: usize) -> ([f32; 3], [f32; 3]) {
        Bvh4Node::slot_box(self, s)
    }
    #[inline(always)]
    fn used(&self) -> u32 {
        (0..4).fold(0, |m, s| m | ((!self.is_empty_slot(s) as u32) << s))
    }
    #[inline(always)]
    fn child(&self, s: usize) -> u32 {
        self.child[s]
    }
    #[inline(always)]
    fn count(&self, s: usize) -> u32 {
        self.count[s]
    }
}

impl WideNode for Bvh4QNode {
    const LINES: usize = 1;
    #[inline(always)]
    fn test<B: ChildBoxes>(&self, ray: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        widen(B::test_q(self, ray, limit))
    }
    #[inline(always)]
    fn slot_box(&self, s: usize) -> ([f32; 3], [f32; 3]) {
        Bvh4QNode::slot_box(self, s)
    }
    #[inline(always)]
    fn used(&self) -> u32 {
        self.used as u32
    }
    #[inline(always)]
    fn child(&self, s: usize) -> u32 {
        self.child[s]
    }
    #[inline(always)]
    fn count(&self, s: usize) -> u32 {
        self.count[s] as u32
    }
}

impl WideNode for Bvh8QNode {
    const LINES: usize = 2;
    #[inline(always)]
    fn test<B: ChildBoxes>(&self, ray: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        B::test_q8(self, ray, limit)
    }
    #[inline(always)]
    fn slot_box(&self, s: usize) -> ([f32; 3], [f32; 3]) {
        Bvh8QNode::slot_box(self, s)
    }
    #[inline(always)]
    fn planes(&self) -> [[f32; 8]; 6] {
        let scale = [self.scale(0), self.scale(1), self.scale(2)];
        let mut out = [[0.0; 8]; 6];
        for (p, row) in out.iter_mut().enumerate() {
            let (origin, step) = (self.origin[p % 3], scale[p % 3]);
            for (s, x) in row.iter_mut().enumerate() {
                *x = origin + self.q[8 * p + s] as f32 * step;
            }
        }
        out
    }
    #[inline(always)]
    fn used(&self) -> u32 {
        self.used as u32
    }
    #[inline(always)]
    fn child(&self, s: usize) -> u32 {
        self.child[s]
    }
    #[inline(always)]
    fn count(&self, s: usize) -> u32 {
        self.count[s] as u32
    }
}

/// A 4-lane child test's result in the 8-lane form of [`WideNode::test`].
#[inline(always)]
fn widen((mask, t): (u32, [f32; 4])) -> (u32, [f32; 8]) {
    (mask, [t[0], t[1], t[2], t[3], 0.0, 0.0, 0.0, 0.0])
}

/// Traverses a 4-wide BVH over the blob's triangles.
#[derive(Clone, Copy, Debug)]
pub struct Wide4Intersector<'a, N: WideNode> {
    pub triangles: &'a [Triangle],
    pub nodes: &'a [N],
    simd: Simd,
    /// Whether hit children are prefetched: only above [`INTERLEAVE_FROM`]
    /// triangles, where they may not be in the caches.
    prefetch: bool,
    /// Tie-break keys (empty: blob order), see [`Wide4Intersector::with_order`].
    order: &'a [formats::TriInfo],
}

/// The traversal of `f32` 4-wide nodes.
pub type Bvh4Intersector<'a> = Wide4Intersector<'a, Bvh4Node>;
/// The traversal of quantised 4-wide nodes.
pub type Bvh4QIntersector<'a> = Wide4Intersector<'a, Bvh4QNode>;
/// The traversal of quantised 8-wide nodes.
pub type Bvh8QIntersector<'a> = Wide4Intersector<'a, Bvh8QNode>;

impl<'a, N: WideNode> Wide4Intersector<'a, N> {
    /// With the best child test this CPU supports. `nodes` must be valid
    /// for `triangles` (as `formats::Blob::parse` checks them); an empty
    /// `nodes` hits nothing.
    pub fn new(triangles: &'a [Triangle], nodes: &'a [N]) -> Wide4Intersector<'a, N> {
        Wide4Intersector {
            triangles,
            nodes,
            simd: Simd::detect(),
            prefetch: triangles.len() > INTERLEAVE_FROM,
            order: &[],
        }
    }

    /// With the given child test, if this CPU supports it.
    pub fn with_simd(
        triangles: &'a [Triangle],
        nodes: &'a [N],
        simd: Simd,
    ) -> Option<Wide4Intersector<'a, N>> {
        simd.is_available().then_some(Wide4Intersector {
            triangles,
            nodes,
            simd,
            prefetch: triangles.len() > INTERLEAVE_FROM,
            order: &[],
        })
    }

    /// The child test in use.
    pub fn simd(&self) -> Simd {
        self.simd
    }

    fn linear(&self) -> LinearIntersector<'a> {
        LinearIntersector {
            triangles: self.triangles,
            order: self.order,
        }
    }

    /// Breaks ties between equally close hits by document order, as the
    /// blob's tri-info records give it (`accel::wins_tie`).
    pub fn with_order(self, order: &'a [formats::TriInfo]) -> Self {
        Wide4Intersector { order, ..self }
    }
}

impl<N: WideNode> Intersector for Wide4Intersector<'_, N> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // Safety: `simd` is `Sse41` only if the CPU has SSE4.1
            // (`Simd::detect` or `Simd::is_available` at construction).
            Simd::Sse41 => return unsafe { x86::closest_sse41(self, ray, t_max) },
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            Simd::Avx2 => return unsafe { x86::closest_avx2(self, ray, t_max) },
            Simd::Scalar => {}
        }
        closest::<Scalar, N>(self, ray, t_max)
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // Safety: `simd` is `Sse41` only if the CPU has SSE4.1.
            Simd::Sse41 => return unsafe { x86::any_sse41(self, ray, t_max) },
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            Simd::Avx2 => return unsafe { x86::any_avx2(self, ray, t_max) },
            Simd::Scalar => {}
        }
        any::<Scalar, N>(self, ray, t_max)
    }

    fn closest_hits(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // Safety: `simd` is `Sse41` only if the CPU has SSE4.1.
            Simd::Sse41 => return unsafe { x86::closest_batch_sse41(self, rays, out) },
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            Simd::Avx2 => return unsafe { x86::closest_batch_avx2(self, rays, out) },
            Simd::Scalar => {}
        }
        closest_batch::<Scalar, N>(self, rays, out)
    }

    fn closest_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd == Simd::Avx2 {
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            return unsafe { x86::closest_packets(self, rays, out) };
        }
        self.closest_hits(rays, out)
    }

    fn any_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd == Simd::Avx2 {
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            return unsafe { x86::any_packets(self, rays, out) };
        }
        self.any_hits(rays, out)
    }

    fn any_hits(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        #[cfg(target_arch = "x86_64")]
        match self.simd {
            // Safety: `simd` is `Sse41` only if the CPU has SSE4.1.
            Simd::Sse41 => return unsafe { x86::any_batch_sse41(self, rays, out) },
            // Safety: `simd` is `Avx2` only if the CPU has AVX2 and FMA.
            Simd::Avx2 => return unsafe { x86::any_batch_avx2(self, rays, out) },
            Simd::Scalar => {}
        }
        any_batch::<Scalar, N>(self, rays, out)
    }
}

/// A ray prepared for slab tests against a node's planes in the order
/// `min_x, min_y, min_z, max_x, max_y, max_z`, each an array of one value
/// per slot (a [`Bvh4Node`] seen as `[f32; 32]`: plane `p` at `4 p`; the
/// `q` bytes of a quantised node: plane `p` at `W p` for width `W`).
#[derive(Clone, Copy, Debug)]
pub struct SlabRay4 {
    o: [f32; 3],
    inv_d: [f32; 3],
    /// The near and far plane of each axis: `min` (`a`) when the inverse
    /// direction is positive (or +0's +inf), `max` (`a + 3`) otherwise.
    near: [usize; 3],
    far: [usize; 3],
}

impl SlabRay4 {
    pub fn new(ray: &Ray) -> SlabRay4 {
        let inv_d = ray.d.recip().to_array();
        let near = std::array::from_fn(|a| a + if inv_d[a].is_sign_negative() { 3 } else { 0 });
        let far = std::array::from_fn(|a| a + if inv_d[a].is_sign_negative() { 0 } else { 3 });
        SlabRay4 {
            o: ray.o.to_array(),
            inv_d,
            near,
            far,
        }
    }
}

/// The four child-box tests of a node: bit `i` of the mask is set when the
/// ray enters child `i`'s box within `[0, limit]`, and `t[i]` is the entry
/// distance (meaningful only for set bits).
pub trait ChildBoxes {
    fn test(node: &Bvh4Node, ray: &SlabRay4, limit: f32) -> (u32, [f32; 4]);
    /// The same on decoded quantised boxes (`origin + q * 2^exp`, in that
    /// order, as [`Bvh4QNode::slot_box`]).
    fn test_q(node: &Bvh4QNode, ray: &SlabRay4, limit: f32) -> (u32, [f32; 4]);
    /// The eight tests of an 8-wide quantised node (as
    /// [`Bvh8QNode::slot_box`]).
    fn test_q8(node: &Bvh8QNode, ray: &SlabRay4, limit: f32) -> (u32, [f32; 8]);
}

/// The plain `f32` child test.
pub struct Scalar;

impl ChildBoxes for Scalar {
    #[inline(always)]
    fn test(node: &Bvh4Node, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        let p: &[f32; 32] = bytemuck::cast_ref(node);
        scalar_slabs(|plane, i| p[4 * plane + i], r, limit)
    }

    #[inline(always)]
    fn test_q(node: &Bvh4QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        let scale = [node.scale(0), node.scale(1), node.scale(2)];
        let decode = |plane: usize, i: usize| {
            node.origin[plane % 3] + node.q[4 * plane + i] as f32 * scale[plane % 3]
        };
        scalar_slabs(decode, r, limit)
    }

    #[inline(always)]
    fn test_q8(node: &Bvh8QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        let scale = [node.scale(0), node.scale(1), node.scale(2)];
        let decode = |plane: usize, i: usize| {
            node.origin[plane % 3] + node.q[8 * plane + i] as f32 * scale[plane % 3]
        };
        scalar_slabs(decode, r, limit)
    }
}

/// The slab tests of `W` slots, one at a time, where `plane(p, i)` is
/// plane `p` (`min_x, min_y, min_z, max_x, max_y, max_z`) of slot `i`.
#[inline(always)]
fn scalar_slabs<const W: usize>(
    plane: impl Fn(usize, usize) -> f32,
    r: &SlabRay4,
    limit: f32,
) -> (u32, [f32; W]) {
    let mut mask = 0;
    let mut t = [0.0f32; W];
    for (i, ti) in t.iter_mut().enumerate() {
        let mut t0 = 0.0f32;
        let mut t1 = limit;
        for a in 0..3 {
            let near = (plane(r.near[a], i) - r.o[a]) * r.inv_d[a];
            let far = (plane(r.far[a], i) - r.o[a]) * r.inv_d[a] * FAR_SCALE;
            // As `maxps`/`minps`: the second operand when either is NaN.
            t0 = if near > t0 { near } else { t0 };
            t1 = if far < t1 { far } else { t1 };
        }
        *ti = t0;
        mask |= ((t0 <= t1) as u32) << i;
    }
    (mask, t)
}

/// The SSE child test (SSE2 instructions only; the variants differ in what
/// the surrounding traversal is compiled with).
#[cfg(target_arch = "x86_64")]
pub struct Sse;

#[cfg(target_arch = "x86_64")]
impl ChildBoxes for Sse {
    #[inline(always)]
    fn test(node: &Bvh4Node, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        use std::arch::x86_64::*;
        let p: &[f32; 32] = bytemuck::cast_ref(node);
        let mut t = [0.0f32; 4];
        // Safety: SSE and SSE2 are part of the x86_64 baseline, so these
        // intrinsics run on every x86_64 CPU; each load reads a 4-float
        // slice of `p` and the store writes the 4 floats of `t` (`loadu` /
        // `storeu` need no alignment).
        let mask = unsafe {
            let load = |at: usize| _mm_loadu_ps(p[at..at + 4].as_ptr());
            let scale = _mm_set1_ps(FAR_SCALE);
            let mut t0 = _mm_setzero_ps();
            let mut t1 = _mm_set1_ps(limit);
            for a in 0..3 {
                let o = _mm_set1_ps(r.o[a]);
                let inv = _mm_set1_ps(r.inv_d[a]);
                let near = _mm_mul_ps(_mm_sub_ps(load(4 * r.near[a]), o), inv);
                let far = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(load(4 * r.far[a]), o), inv), scale);
                // maxps/minps return the second operand when either is
                // NaN, so a NaN distance leaves the interval unchanged.
                t0 = _mm_max_ps(near, t0);
                t1 = _mm_min_ps(far, t1);
            }
            _mm_storeu_ps(t.as_mut_ptr(), t0);
            _mm_movemask_ps(_mm_cmple_ps(t0, t1)) as u32
        };
        (mask, t)
    }

    #[inline(always)]
    fn test_q(node: &Bvh4QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        sse_q(
            &node.origin,
            node_scales(|a| node.scale(a)),
            &node.q,
            4,
            0,
            r,
            limit,
        )
    }

    #[inline(always)]
    fn test_q8(node: &Bvh8QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        let scales = node_scales(|a| node.scale(a));
        let (m0, t0) = sse_q(&node.origin, scales, &node.q, 8, 0, r, limit);
        let (m1, t1) = sse_q(&node.origin, scales, &node.q, 8, 4, r, limit);
        let t = std::array::from_fn(|i| if i < 4 { t0[i] } else { t1[i - 4] });
        (m0 | m1 << 4, t)
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn node_scales(scale: impl Fn(usize) -> f32) -> [f32; 3] {
    [scale(0), scale(1), scale(2)]
}

/// Four slots of a quantised node of width `w` from slot `first` on: the
/// same arithmetic as [`Scalar::test_q`] in SSE lanes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn sse_q(
    origin: &[f32; 3],
    scales: [f32; 3],
    q: &[u8],
    w: usize,
    first: usize,
    r: &SlabRay4,
    limit: f32,
) -> (u32, [f32; 4]) {
    use std::arch::x86_64::*;
    let mut t = [0.0f32; 4];
    let word = |at: usize| u32::from_le_bytes([0, 1, 2, 3].map(|k| q[at + k])) as i32;
    // Safety: SSE and SSE2 are part of the x86_64 baseline, so these
    // intrinsics run on every x86_64 CPU; the only memory access is
    // the store of the 4 floats of `t` (`storeu` needs no alignment).
    let mask = unsafe {
        let zero = _mm_setzero_si128();
        // 4 bytes of `q` widened to 4 exact floats.
        let load = |at: usize| {
            let b = _mm_cvtsi32_si128(word(at));
            _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(b, zero), zero))
        };
        let scale = _mm_set1_ps(FAR_SCALE);
        let mut t0 = _mm_setzero_ps();
        let mut t1 = _mm_set1_ps(limit);
        for a in 0..3 {
            let org = _mm_set1_ps(origin[a]);
            let step = _mm_set1_ps(scales[a]);
            let plane = |p: usize| _mm_add_ps(org, _mm_mul_ps(load(w * p + first), step));
            let o = _mm_set1_ps(r.o[a]);
            let inv = _mm_set1_ps(r.inv_d[a]);
            let near = _mm_mul_ps(_mm_sub_ps(plane(r.near[a]), o), inv);
            let far = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(plane(r.far[a]), o), inv), scale);
            t0 = _mm_max_ps(near, t0);
            t1 = _mm_min_ps(far, t1);
        }
        _mm_storeu_ps(t.as_mut_ptr(), t0);
        _mm_movemask_ps(_mm_cmple_ps(t0, t1)) as u32
    };
    (mask, t)
}

/// The AVX2 child test: [`Sse`] for 4-wide nodes, the eight slots of an
/// 8-wide node in one pass of 8 lanes (same arithmetic). Used only by the
/// traversal compiled with AVX2, on CPUs that have it.
#[cfg(target_arch = "x86_64")]
struct Avx2;

#[cfg(target_arch = "x86_64")]
impl ChildBoxes for Avx2 {
    #[inline(always)]
    fn test(node: &Bvh4Node, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        Sse::test(node, r, limit)
    }

    #[inline(always)]
    fn test_q(node: &Bvh4QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 4]) {
        Sse::test_q(node, r, limit)
    }

    #[inline(always)]
    fn test_q8(node: &Bvh8QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
        // Safety: `Avx2` is private to this module and only the traversal
        // entered through `x86::closest_avx2` / `x86::any_avx2` (on CPUs
        // with AVX2) and the tests (after checking for AVX2) use it.
        unsafe { avx2_q8(node, r, limit) }
    }
}

/// [`Scalar::test_q8`] in 8 AVX lanes. Not itself compiled with AVX2 (a
/// `target_feature` function is not inlined into its generic caller): it
/// is always inlined, and so are its intrinsics once it sits in the
/// AVX2-compiled traversal.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn avx2_q8(node: &Bvh8QNode, r: &SlabRay4, limit: f32) -> (u32, [f32; 8]) {
    use std::arch::x86_64::*;
    let mut t = [0.0f32; 8];
    let q = &node.q;
    // No closures here: they would be functions of their own, compiled
    // without AVX, and the intrinsics in them would not be inlined.
    let scale = _mm256_set1_ps(FAR_SCALE);
    let mut t0 = _mm256_setzero_ps();
    let mut t1 = _mm256_set1_ps(limit);
    for a in 0..3 {
        let org = _mm256_set1_ps(node.origin[a]);
        let step = _mm256_set1_ps(node.scale(a));
        // 8 bytes of `q` widened to 8 exact floats, then decoded.
        let bytes = |p: usize| i64::from_le_bytes(q[8 * p..8 * p + 8].try_into().unwrap());
        let qn = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(bytes(r.near[a])));
        let qf = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(bytes(r.far[a])));
        let pn = _mm256_add_ps(org, _mm256_mul_ps(_mm256_cvtepi32_ps(qn), step));
        let pf = _mm256_add_ps(org, _mm256_mul_ps(_mm256_cvtepi32_ps(qf), step));
        let o = _mm256_set1_ps(r.o[a]);
        let inv = _mm256_set1_ps(r.inv_d[a]);
        let near = _mm256_mul_ps(_mm256_sub_ps(pn, o), inv);
        let far = _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(pf, o), inv), scale);
        // vmaxps/vminps: the second operand when either is NaN, as SSE.
        t0 = _mm256_max_ps(near, t0);
        t1 = _mm256_min_ps(far, t1);
    }
    // Safety (of the whole body): the caller guarantees AVX2; the store
    // writes the 8 floats of `t` (`storeu` needs no alignment).
    unsafe { _mm256_storeu_ps(t.as_mut_ptr(), t0) };
    let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32;
    (mask, t)
}

/// Entry points compiled with SSE4.1 or AVX2 enabled.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;

    /// An entry point: `$inner` with child test `$boxes`, compiled with
    /// `$feature` enabled (so that everything it inlines is too).
    macro_rules! entry {
        ($name:ident, $feature:literal, $boxes:ty, $inner:ident, ($($arg:ident: $ty:ty),*) -> $out:ty) => {
            #[doc = concat!("`", stringify!($inner), "` compiled with ", $feature, ".")]
            ///
            /// # Safety
            #[doc = concat!("The CPU must support ", $feature, ".")]
            #[target_feature(enable = $feature)]
            pub(super) unsafe fn $name<N: WideNode>(b: &Wide4Intersector<N>, $($arg: $ty),*) -> $out {
                $inner::<$boxes, N>(b, $($arg),*)
            }
        };
    }

    entry!(closest_sse41, "sse4.1", Sse, closest, (ray: &Ray, t_max: f32) -> Option<Hit>);
    entry!(closest_avx2, "avx2,fma", Avx2, closest, (ray: &Ray, t_max: f32) -> Option<Hit>);
    entry!(any_sse41, "sse4.1", Sse, any, (ray: &Ray, t_max: f32) -> bool);
    entry!(any_avx2, "avx2,fma", Avx2, any, (ray: &Ray, t_max: f32) -> bool);
    entry!(closest_batch_sse41, "sse4.1", Sse, closest_batch,
        (rays: &[(Ray, f32)], out: &mut [Option<Hit>]) -> ());
    entry!(closest_batch_avx2, "avx2,fma", Avx2, closest_batch,
        (rays: &[(Ray, f32)], out: &mut [Option<Hit>]) -> ());
    entry!(any_batch_sse41, "sse4.1", Sse, any_batch, (rays: &[(Ray, f32)], out: &mut [bool]) -> ());
    entry!(any_batch_avx2, "avx2,fma", Avx2, any_batch, (rays: &[(Ray, f32)], out: &mut [bool]) -> ());

    /// The coherent batch queries: packets of eight rays (`packet`), a
    /// ray alone after a stack overflow.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn closest_packets<N: WideNode>(
        b: &Wide4Intersector<N>,
        rays: &[(Ray, f32)],
        out: &mut [Option<Hit>],
    ) {
        packet::closest_hits(b, rays, out, |r, t| closest::<Avx2, N>(b, r, t))
    }

    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn any_packets<N: WideNode>(
        b: &Wide4Intersector<N>,
        rays: &[(Ray, f32)],
        out: &mut [bool],
    ) {
        packet::any_hits(b, rays, out, |r, t| any::<Avx2, N>(b, r, t))
    }
}

/// Asks the cache for the `lines` 64-byte lines from `p` on (a hint: no
/// effect on results; a no-op off x86_64).
#[inline(always)]
fn prefetch<T>(p: *const T, lines: usize) {
    #[cfg(target_arch = "x86_64")]
    for k in 0..lines {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // Safety: `prefetch` is an SSE instruction (x86_64 baseline) and
        // only a hint: it never faults and reads nothing into the program,
        // whatever the address (`wrapping_add` computes it without
        // dereferencing).
        unsafe { _mm_prefetch::<_MM_HINT_T0>((p as *const i8).wrapping_add(64 * k)) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, lines);
}

/// Asks the cache for the lines of `records[i]` (nothing if `i` is out of
/// range): for a renderer that knows which records it will read next.
#[inline(always)]
pub fn prefetch_record<T>(records: &[T], i: usize) {
    if let Some(r) = records.get(i) {
        let p = r as *const T as *const u8;
        let lead = p as usize % 64;
        prefetch(
            p.wrapping_sub(lead),
            (lead + std::mem::size_of::<T>()).div_ceil(64),
        );
    }
}

/// Prefetches the record a hit child slot points at: a node's two lines,
/// or the lines of a leaf's triangles.
#[inline(always)]
fn prefetch_child<N: WideNode>(bvh: &Wide4Intersector<N>, child: u32, count: u32) {
    if count == 0 {
        prefetch(bvh.nodes.as_ptr().wrapping_add(child as usize), N::LINES);
    } else {
        let bytes = count as usize * std::mem::size_of::<Triangle>();
        let p = bvh.triangles.as_ptr().wrapping_add(child as usize);
        // The lines the byte range [p, p + bytes) touches.
        let lead = p as usize % 64;
        prefetch(
            (p as *const u8).wrapping_sub(lead),
            (lead + bytes).div_ceil(64),
        );
    }
}

/// A child still to visit: a node (`count == 0`) or a leaf, and the
/// distance at which the ray enters its box.
#[derive(Clone, Copy, Debug)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

const ROOT: Entry = Entry {
    child: 0,
    count: 0,
    t: 0.0,
};

/// One ray's traversal as a state machine, advanced one node or leaf at a
/// time by [`Walk::step`], so that a batch of rays can be interleaved
/// ([`interleave`]): while one ray waits for the node it is about to test
/// (prefetched when its parent's test found it), the others work. Single
/// rays run the same machine to the end ([`run`]).
trait Walk {
    type Out: Copy;
    /// Starts on `ray`; `Some` when the answer needs no traversal.
    fn start(&mut self, ray: &Ray, t_max: f32) -> Option<Self::Out>;
    /// Visits the next node or leaf; `Some` when the ray is done.
    fn step(&mut self) -> Option<Self::Out>;
}

/// Runs one ray to the end.
#[inline(always)]
fn run<W: Walk>(w: &mut W, ray: &Ray, t_max: f32) -> W::Out {
    if let Some(out) = w.start(ray, t_max) {
        return out;
    }
    loop {
        if let Some(out) = w.step() {
            return out;
        }
    }
}

/// Rays traced at once by the batch queries, one step each in turn. Traversal
/// of a large scene waits on memory at every level (a node or a leaf's
/// triangles miss the cache), so a single ray leaves the core idle; eight
/// overlap eight chains of misses (measured on the 1M-triangle grid: 2
/// lanes gain least, 6 to 12 about the same, docs/performance.md).
const LANES: usize = 8;

/// Scenes with at most this many triangles stay in the caches (36 bytes
/// each, with their nodes well under a megabyte), so there is no wait to
/// overlap: the batch queries trace their rays one at a time, which is
/// cheaper there than switching between walkers.
const INTERLEAVE_FROM: usize = 16 * 1024;

/// The batch queries: `rays` traced with walkers `new` makes, interleaved
/// above [`INTERLEAVE_FROM`] triangles, else one after the other.
#[inline(always)]
fn batch<W: Walk, N: WideNode>(
    bvh: &Wide4Intersector<N>,
    new: impl Fn() -> W,
    rays: &[(Ray, f32)],
    out: &mut [W::Out],
) {
    if bvh.triangles.len() <= INTERLEAVE_FROM {
        let mut w = new();
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = run(&mut w, ray, *t_max);
        }
    } else {
        let mut w = [(); LANES].map(|_| new());
        interleave(&mut w, rays, out);
    }
}

/// Traces `rays` (each with its `t_max`) with `LANES` walkers, each taking
/// the next ray when its own is done; `out[i]` is ray `i`'s answer, the
/// same as [`run`] gives.
#[inline(always)]
fn interleave<W: Walk>(walkers: &mut [W; LANES], rays: &[(Ray, f32)], out: &mut [W::Out]) {
    let n = rays.len().min(out.len());
    let mut next = 0usize;
    // The ray each walker is on (`usize::MAX`: none).
    let mut on = [usize::MAX; LANES];
    let mut live = 0usize;
    for (w, on) in walkers.iter_mut().zip(&mut on) {
        live += refill(w, on, &mut next, &rays[..n], out) as usize;
    }
    while live > 0 {
        for (w, on) in walkers.iter_mut().zip(&mut on) {
            if *on == usize::MAX {
                continue;
            }
            if let Some(o) = w.step() {
                out[*on] = o;
                if !refill(w, on, &mut next, &rays[..n], out) {
                    live -= 1;
                }
            }
        }
    }
}

/// Starts walker `w` on the next ray that needs a traversal (answering the
/// others on the way); `false` when none is left.
#[inline(always)]
fn refill<W: Walk>(
    w: &mut W,
    on: &mut usize,
    next: &mut usize,
    rays: &[(Ray, f32)],
    out: &mut [W::Out],
) -> bool {
    while *next < rays.len() {
        let i = *next;
        *next += 1;
        match w.start(&rays[i].0, rays[i].1) {
            Some(o) => out[i] = o,
            None => {
                *on = i;
                return true;
            }
        }
    }
    *on = usize::MAX;
    false
}

/// Closest hit: children visited near to far; after a hit, boxes and
/// triangles beyond it are culled.
struct ClosestWalk<'w, 'a, B, N: WideNode> {
    bvh: &'w Wide4Intersector<'a, N>,
    ray: Ray,
    t_max: f32,
    sheared: ShearedRay,
    slab: SlabRay4,
    best: Option<Hit>,
    /// Triangles are tested against `tri_limit` (exactly `t_max` until the
    /// first hit, as the linear intersector does), boxes against `cull`.
    tri_limit: f32,
    cull: f32,
    stack: [MaybeUninit<Entry>; STACK],
    sp: usize,
    cur: Entry,
    boxes: std::marker::PhantomData<B>,
}

impl<'w, 'a, B: ChildBoxes, N: WideNode> ClosestWalk<'w, 'a, B, N> {
    #[inline(always)]
    fn new(bvh: &'w Wide4Intersector<'a, N>) -> Self {
        let ray = Ray::new(Vec3::ZERO, Vec3::Z);
        ClosestWalk {
            bvh,
            ray,
            t_max: 0.0,
            sheared: ShearedRay::placeholder(),
            slab: SlabRay4::new(&ray),
            best: None,
            tri_limit: 0.0,
            cull: 0.0,
            stack: [const { MaybeUninit::<Entry>::uninit() }; STACK],
            sp: 0,
            cur: ROOT,
            boxes: std::marker::PhantomData,
        }
    }
}

impl<B: ChildBoxes, N: WideNode> Walk for ClosestWalk<'_, '_, B, N> {
    type Out = Option<Hit>;

    #[inline(always)]
    fn start(&mut self, ray: &Ray, t_max: f32) -> Option<Option<Hit>> {
        let Some(sheared) = ShearedRay::new(ray) else {
            return Some(None);
        };
        if self.bvh.nodes.is_empty() {
            return Some(None);
        }
        self.ray = *ray;
        self.t_max = t_max;
        self.sheared = sheared;
        self.slab = SlabRay4::new(ray);
        self.best = None;
        self.tri_limit = t_max;
        self.cull = t_max * LOOSE;
        self.sp = 0;
        self.cur = ROOT;
        None
    }

    #[inline(always)]
    fn step(&mut self) -> Option<Option<Hit>> {
        let bvh = self.bvh;
        let cur = self.cur;
        if cur.count > 0 {
            let first = cur.child as usize;
            let tris = &bvh.triangles[first..first + cur.count as usize];
            for (i, tri) in (first as u32..).zip(tris) {
                let Some(h) = intersect_record(&self.sheared, self.tri_limit, tri) else {
                    continue;
                };
                if keep_closest(bvh.order, &mut self.best, h, i) {
                    self.tri_limit = self.t_max.min(h.t * LOOSE);
                    self.cull = self.tri_limit * LOOSE;
                }
            }
        } else {
            let node = &bvh.nodes[cur.child as usize];
            let (mask, t) = node.test::<B>(&self.slab, self.cull);
            let mut mask = mask & node.used();
            // Hit children sorted near to far (stable: slot order on ties).
            let mut hits = [ROOT; 8];
            let mut n = 0;
            while mask != 0 {
                let s = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let e = Entry {
                    child: node.child(s),
                    count: node.count(s),
                    t: t[s],
                };
                if bvh.prefetch {
                    prefetch_child(bvh, e.child, e.count);
                }
                let mut j = n;
                while j > 0 && hits[j - 1].t > e.t {
                    hits[j] = hits[j - 1];
                    j -= 1;
                }
                hits[j] = e;
                n += 1;
            }
            if n > 0 {
                if self.sp + n - 1 > STACK {
                    return Some(bvh.linear().closest_hit(&self.ray, self.t_max));
                }
                for &e in hits[1..n].iter().rev() {
                    self.stack[self.sp] = MaybeUninit::new(e);
                    self.sp += 1;
                }
                self.cur = hits[0];
                return None;
            }
        }
        loop {
            if self.sp == 0 {
                return Some(self.best);
            }
            self.sp -= 1;
            // Safety: every entry below the top of the stack was written
            // (since `start` reset `sp`).
            let e = unsafe { self.stack[self.sp].assume_init() };
            if e.t <= self.cull {
                self.cur = e;
                return None;
            }
        }
    }
}

/// Any hit: no ordering (the answer is a yes or no, whatever is found
/// first). Leaves are stacked like nodes and tested in a step of their own,
/// so that their triangles, prefetched when the parent's test found them,
/// arrive while other rays of the batch work.
struct AnyWalk<'w, 'a, B, N: WideNode> {
    bvh: &'w Wide4Intersector<'a, N>,
    ray: Ray,
    t_max: f32,
    sheared: ShearedRay,
    slab: SlabRay4,
    cull: f32,
    /// `(child, count)`: a node (`count == 0`) or a leaf.
    stack: [MaybeUninit<(u32, u32)>; STACK],
    sp: usize,
    cur: (u32, u32),
    boxes: std::marker::PhantomData<B>,
}

impl<'w, 'a, B: ChildBoxes, N: WideNode> AnyWalk<'w, 'a, B, N> {
    #[inline(always)]
    fn new(bvh: &'w Wide4Intersector<'a, N>) -> Self {
        let ray = Ray::new(Vec3::ZERO, Vec3::Z);
        AnyWalk {
            bvh,
            ray,
            t_max: 0.0,
            sheared: ShearedRay::placeholder(),
            slab: SlabRay4::new(&ray),
            cull: 0.0,
            stack: [const { MaybeUninit::<(u32, u32)>::uninit() }; STACK],
            sp: 0,
            cur: (0, 0),
            boxes: std::marker::PhantomData,
        }
    }
}

impl<B: ChildBoxes, N: WideNode> Walk for AnyWalk<'_, '_, B, N> {
    type Out = bool;

    #[inline(always)]
    fn start(&mut self, ray: &Ray, t_max: f32) -> Option<bool> {
        let Some(sheared) = ShearedRay::new(ray) else {
            return Some(false);
        };
        if self.bvh.nodes.is_empty() {
            return Some(false);
        }
        self.ray = *ray;
        self.t_max = t_max;
        self.sheared = sheared;
        self.slab = SlabRay4::new(ray);
        self.cull = t_max * LOOSE;
        self.sp = 0;
        self.cur = (0, 0);
        None
    }

    #[inline(always)]
    fn step(&mut self) -> Option<bool> {
        let bvh = self.bvh;
        let (child, count) = self.cur;
        if count > 0 {
            let first = child as usize;
            // A plain loop, not `Iterator::any`, which LLVM does not inline
            // into the SIMD-enabled traversal.
            for tri in &bvh.triangles[first..first + count as usize] {
                if intersect_record(&self.sheared, self.t_max, tri).is_some() {
                    return Some(true);
                }
            }
        } else {
            let node = &bvh.nodes[child as usize];
            let (mask, _) = node.test::<B>(&self.slab, self.cull);
            let mut mask = mask & node.used();
            while mask != 0 {
                let s = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let (child, count) = (node.child(s), node.count(s));
                if bvh.prefetch {
                    prefetch_child(bvh, child, count);
                }
                if self.sp == STACK {
                    return Some(bvh.linear().any_hit(&self.ray, self.t_max));
                }
                self.stack[self.sp] = MaybeUninit::new((child, count));
                self.sp += 1;
            }
        }
        if self.sp == 0 {
            return Some(false);
        }
        self.sp -= 1;
        // Safety: every entry below the top of the stack was written (since
        // `start` reset `sp`).
        self.cur = unsafe { self.stack[self.sp].assume_init() };
        None
    }
}

#[inline(always)]
fn closest<B: ChildBoxes, N: WideNode>(
    bvh: &Wide4Intersector<N>,
    ray: &Ray,
    t_max: f32,
) -> Option<Hit> {
    let mut w = ClosestWalk::<B, N>::new(bvh);
    run(&mut w, ray, t_max)
}

#[inline(always)]
fn any<B: ChildBoxes, N: WideNode>(bvh: &Wide4Intersector<N>, ray: &Ray, t_max: f32) -> bool {
    let mut w = AnyWalk::<B, N>::new(bvh);
    run(&mut w, ray, t_max)
}

#[inline(always)]
fn closest_batch<B: ChildBoxes, N: WideNode>(
    bvh: &Wide4Intersector<N>,
    rays: &[(Ray, f32)],
    out: &mut [Option<Hit>],
) {
    batch(bvh, || ClosestWalk::<B, N>::new(bvh), rays, out);
}

#[inline(always)]
fn any_batch<B: ChildBoxes, N: WideNode>(
    bvh: &Wide4Intersector<N>,
    rays: &[(Ray, f32)],
    out: &mut [bool],
) {
    batch(bvh, || AnyWalk::<B, N>::new(bvh), rays, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::triangle::is_degenerate;
    use crate::sampling::Rng;
    use crate::testutil::{build_bvh, SceneBuilder};
    use formats::{AlignedBuf, Blob, BlobWriter, BvhNode, SectionKind, BVH4_EMPTY};

    /// `wide` quantised node for node (every test node quantises).
    fn quantised(wide: &[Bvh4Node]) -> Vec<Bvh4QNode> {
        wide.iter()
            .map(|n| Bvh4QNode::quantise(n).unwrap())
            .collect()
    }
    use scenec::accel_wide::{collapse4, collapse8};

    /// Every child test this CPU can run.
    fn all_simd() -> Vec<Simd> {
        [Simd::Scalar, Simd::Sse41, Simd::Avx2]
            .into_iter()
            .filter(|s| s.is_available())
            .collect()
    }

    fn v3(rng: &mut Rng) -> Vec3 {
        Vec3::new(rng.uniform(), rng.uniform(), rng.uniform())
    }

    fn random_soup(rng: &mut Rng, n: usize) -> Vec<Triangle> {
        (0..n)
            .map(|_| {
                let c = v3(rng) * 10.0;
                Triangle {
                    v: std::array::from_fn(|_| (c + v3(rng) - 0.5).to_array()),
                }
            })
            .collect()
    }

    /// `build_bvh`'s one-triangle leaves merged into leaves of up to `leaf`
    /// triangles (a subtree's triangles are contiguous in depth-first order).
    fn merge_leaves(nodes: &[BvhNode], leaf: u32) -> Vec<BvhNode> {
        fn size(nodes: &[BvhNode], i: usize) -> (u32, u32) {
            // (first triangle, triangle count) of the subtree at i.
            let n = &nodes[i];
            if n.count > 0 {
                return (n.index, n.count);
            }
            let (first, a) = size(nodes, i + 1);
            let (_, b) = size(nodes, n.index as usize);
            (first, a + b)
        }
        fn go(nodes: &[BvhNode], i: usize, leaf: u32, out: &mut Vec<BvhNode>) -> u32 {
            let me = out.len();
            let n = nodes[i];
            let (first, count) = size(nodes, i);
            out.push(n);
            if n.count > 0 || count <= leaf {
                out[me].index = first;
                out[me].count = count;
            } else {
                go(nodes, i + 1, leaf, out);
                let r = go(nodes, n.index as usize, leaf, out);
                out[me].index = r;
            }
            me as u32
        }
        let mut out = vec![];
        if !nodes.is_empty() {
            go(nodes, 0, leaf, &mut out);
        }
        out
    }

    /// A random ray around the soup and a t_max (often infinite).
    fn random_ray(rng: &mut Rng) -> (Ray, f32) {
        let o = v3(rng) * 14.0 - 2.0;
        let d = v3(rng) - 0.5;
        let t_max = if rng.uniform() < 0.3 {
            rng.uniform() * 10.0
        } else {
            f32::INFINITY
        };
        (Ray::new(o, d), t_max)
    }

    /// Checks every child test, on the 4-wide collapse of `binary`, on its
    /// quantisation and on the 8-wide quantised collapse, against the
    /// linear intersector on `rays`; returns how many hit.
    fn agree(tris: &[Triangle], binary: &[BvhNode], rays: &[(Ray, f32)]) -> usize {
        let wide = collapse4(binary);
        let q = quantised(&wide);
        agree_nodes(tris, &q, rays);
        agree_nodes(tris, &collapse8(binary).unwrap(), rays);
        agree_nodes(tris, &wide, rays)
    }

    fn agree_nodes<N: WideNode>(tris: &[Triangle], wide: &[N], rays: &[(Ray, f32)]) -> usize {
        let lin = LinearIntersector {
            triangles: tris,
            order: &[],
        };
        let mut hits = 0;
        for simd in all_simd() {
            let bvh = Wide4Intersector::with_simd(tris, wide, simd).unwrap();
            hits = 0;
            for (ray, t_max) in rays {
                let a = lin.closest_hit(ray, *t_max);
                let b = bvh.closest_hit(ray, *t_max);
                assert_eq!(a, b, "{} ray {ray:?} t_max {t_max}", simd.name());
                assert_eq!(
                    lin.any_hit(ray, *t_max),
                    bvh.any_hit(ray, *t_max),
                    "{} any-hit ray {ray:?} t_max {t_max}",
                    simd.name()
                );
                hits += a.is_some() as usize;
            }
            // The batch queries (interleaved rays) give the same answers,
            // also for rays that need no traversal and for batches shorter
            // than the number of lanes.
            let mut batch = rays.to_vec();
            batch.insert(batch.len() / 2, (Ray::new(Vec3::ONE, Vec3::ZERO), 1.0));
            batch.insert(1, (Ray::new(Vec3::ZERO, Vec3::splat(f32::NAN)), 1.0));
            let unbounded: Vec<_> = batch.iter().map(|&(r, _)| (r, f32::INFINITY)).collect();
            // So do the coherent queries (packets of eight rays with AVX2),
            // whether the rays are coherent or not: on these and on bundles
            // of nearly parallel rays from nearly one point.
            let mut bundles = Vec::new();
            for (k, &(r, t)) in rays.iter().enumerate().take(40) {
                for j in 0..9 {
                    let e = 1e-3 * (j as f32 - 4.0) * (1.0 + k as f32 % 3.0);
                    let o = r.o + Vec3::new(e, -e, 0.5 * e);
                    bundles.push((Ray::new(o, r.d + Vec3::new(-e, e * 0.3, e)), t));
                }
            }
            // And rays that start on a triangle (as spawned rays do, but
            // not offset): that triangle straddles the origin, so the
            // conservative bound on `t` decides it, in packets too.
            let mut spawned = Vec::new();
            for (k, (tri, &(r, t))) in tris.iter().zip(rays).enumerate().take(60) {
                let [a, b, c] = tri.v.map(Vec3::from_array);
                let w = [0.2 + 0.01 * (k % 7) as f32, 0.3, 0.0];
                let w = [w[0], w[1], 1.0 - w[0] - w[1]];
                let o = a * w[0] + b * w[1] + c * w[2];
                for d in [r.d, -r.d, (b - a).cross(c - a) + 0.1 * r.d] {
                    spawned.push((Ray::new(o, d), t));
                    spawned.push((Ray::new(o, d), f32::INFINITY));
                }
            }
            for rays in [
                &batch[..],
                &unbounded[..],
                &batch[..3],
                &batch[..0],
                &bundles[..],
                &spawned[..],
            ] {
                let mut closest = vec![None; rays.len()];
                let mut any = vec![false; rays.len()];
                let mut closest_c = vec![None; rays.len()];
                let mut any_c = vec![false; rays.len()];
                bvh.closest_hits(rays, &mut closest);
                bvh.any_hits(rays, &mut any);
                bvh.closest_hits_coherent(rays, &mut closest_c);
                bvh.any_hits_coherent(rays, &mut any_c);
                for (i, (ray, t_max)) in rays.iter().enumerate() {
                    let what = format!("{} batch ray {i} {ray:?} t_max {t_max}", simd.name());
                    let want = lin.closest_hit(ray, *t_max);
                    assert_eq!(closest[i], want, "{what}");
                    assert_eq!(closest_c[i], want, "coherent {what}");
                    let want = lin.any_hit(ray, *t_max);
                    assert_eq!(any[i], want, "{what}");
                    assert_eq!(any_c[i], want, "coherent {what}");
                }
            }
        }
        hits
    }

    /// A crafted chain of 300 nodes, each holding one triangle's leaf and
    /// the next node, is deeper than the traversal stack: the rays that
    /// overflow it are answered by the linear test, also in batches.
    #[test]
    fn trees_deeper_than_the_stack_fall_back_to_the_linear_test() {
        let mut rng = Rng::new(11, 12);
        let tris = random_soup(&mut rng, 300);
        let bound = |t: &Triangle| {
            let v = t.v.map(Vec3::from_array);
            (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
        };
        let nodes: Vec<Bvh4Node> = (0..tris.len())
            .map(|i| {
                let mut n = Bvh4Node::EMPTY;
                let mut put = |s: usize, (lo, hi): (Vec3, Vec3), child: u32, count: u32| {
                    (n.min_x[s], n.min_y[s], n.min_z[s]) = (lo.x, lo.y, lo.z);
                    (n.max_x[s], n.max_y[s], n.max_z[s]) = (hi.x, hi.y, hi.z);
                    (n.child[s], n.count[s]) = (child, count);
                };
                put(0, bound(&tris[i]), i as u32, 1);
                if i + 1 < tris.len() {
                    put(1, (Vec3::splat(-1e3), Vec3::splat(1e3)), i as u32 + 1, 0);
                }
                n
            })
            .collect();
        let rays: Vec<_> = (0..500).map(|_| random_ray(&mut rng)).collect();
        assert!(agree_nodes(&tris, &nodes, &rays) > 20);
    }

    #[test]
    fn agrees_with_linear_on_random_soups() {
        let mut rng = Rng::new(3, 4);
        for (n, leaf) in [(1, 1), (2, 1), (5, 1), (300, 1), (300, 4), (700, 3)] {
            let (tris, nodes) = build_bvh(&random_soup(&mut rng, n));
            let binary = merge_leaves(&nodes, leaf);
            let rays: Vec<_> = (0..3000).map(|_| random_ray(&mut rng)).collect();
            let hits = agree(&tris, &binary, &rays);
            assert!(
                n < 100 || hits > 100,
                "only {hits} hits: the test is too weak"
            );
        }
    }

    /// Rays aimed at degenerate triangles (collinear vertices, where
    /// rounding can leave a determinant that is not 0) and limits exactly
    /// at a hit's `t` and one ulp below it (where the loosened range test
    /// passes and only the exact test on `t` rejects): every intersector,
    /// packets included, agrees with the linear test.
    #[test]
    fn degenerate_triangles_and_limits_at_a_hit_agree() {
        let mut rng = Rng::new(5, 6);
        let mut soup = random_soup(&mut rng, 200);
        for (k, t) in soup.iter_mut().enumerate().filter(|(k, _)| k % 4 == 0) {
            // On a grid of eighths, so that the midpoint is exact: three
            // collinear vertices in `f32`, or two equal ones.
            let [a, b, _] = t.v.map(|p| (Vec3::from_array(p) * 8.0).round() / 8.0);
            let c = if k % 8 == 0 { (a + b) * 0.5 } else { a };
            t.v = [a, b, c].map(|p| p.to_array());
        }
        let (tris, nodes) = build_bvh(&soup);
        let lin = LinearIntersector {
            triangles: &tris,
            order: &[],
        };
        let mut rays = vec![];
        for (k, t) in tris.iter().enumerate() {
            let [a, b, c] = t.v.map(Vec3::from_array);
            let o = v3(&mut rng) * 14.0 - 2.0;
            let target = if is_degenerate(a, b, c) {
                a.lerp(b, 0.6)
            } else {
                (a + b + c) / 3.0
            };
            let ray = Ray::new(o, target - o);
            rays.push((ray, f32::INFINITY));
            if let Some(h) = lin.closest_hit(&ray, f32::INFINITY) {
                rays.push((ray, h.t));
                rays.push((ray, f32::from_bits(h.t.to_bits() - 1)));
            }
            if k % 3 == 0 {
                rays.push((Ray::new(o, target - o + 1e-7), 1.0));
            }
            if is_degenerate(a, b, c) {
                for j in 0..40 {
                    let o = v3(&mut rng) * 14.0 - 2.0;
                    let target = a.lerp(b, j as f32 / 40.0 + 0.01);
                    rays.push((Ray::new(o, target - o), f32::INFINITY));
                }
            }
        }
        for leaf in [1, 3] {
            assert!(agree(&tris, &merge_leaves(&nodes, leaf), &rays) > 100);
        }
    }

    #[test]
    fn ties_on_duplicated_triangles_go_to_the_lowest_index() {
        let mut rng = Rng::new(5, 6);
        // Each triangle three times, at scattered positions, so that the
        // copies land in different leaves and subtrees.
        let base = random_soup(&mut rng, 200);
        let mut tris: Vec<Triangle> = base.iter().chain(&base).chain(&base).copied().collect();
        for i in (1..tris.len()).rev() {
            tris.swap(i, rng.next_u32() as usize % (i + 1));
        }
        // Plus axis-aligned coincident quads: entry distances equal to hit
        // distances on a box face.
        let quad = |z: f32, dx: f32| {
            [
                Triangle {
                    v: [[dx, 0.0, z], [dx + 4.0, 0.0, z], [dx, 4.0, z]],
                },
                Triangle {
                    v: [[dx + 4.0, 0.0, z], [dx + 4.0, 4.0, z], [dx, 4.0, z]],
                },
            ]
        };
        for dx in [0.0, 2.0, 0.0, 1.0] {
            tris.extend(quad(5.0, dx));
        }
        let (tris, nodes) = build_bvh(&tris);
        for leaf in [1, 2, 4] {
            let binary = merge_leaves(&nodes, leaf);
            let mut rays: Vec<_> = (0..3000).map(|_| random_ray(&mut rng)).collect();
            for _ in 0..1000 {
                let o = Vec3::new(rng.uniform() * 6.0, rng.uniform() * 4.0, 9.0);
                let d = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, -1.0);
                rays.push((Ray::new(o, d), f32::INFINITY));
                // Straight down the z axis too: the entry distance is exact.
                rays.push((Ray::new(o, Vec3::NEG_Z), f32::INFINITY));
            }
            let hits = agree(&tris, &binary, &rays);
            assert!(hits > 1500, "{hits}");
        }
    }

    #[test]
    fn rays_grazing_box_faces_are_not_lost() {
        // Unit cubes' faces, each face its own leaf: every BVH box is flat
        // or has faces in the planes x, y, z = 0, 1, 2.
        let mut tris = vec![];
        for (cx, cy) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let p = |x: f32, y: f32, z: f32| [cx + x, cy + y, z];
            for z in [0.0, 1.0] {
                tris.push(Triangle {
                    v: [p(0.0, 0.0, z), p(1.0, 0.0, z), p(0.0, 1.0, z)],
                });
                tris.push(Triangle {
                    v: [p(1.0, 0.0, z), p(1.0, 1.0, z), p(0.0, 1.0, z)],
                });
            }
            for x in [0.0, 1.0] {
                tris.push(Triangle {
                    v: [p(x, 0.0, 0.0), p(x, 1.0, 0.0), p(x, 0.0, 1.0)],
                });
                tris.push(Triangle {
                    v: [p(x, 1.0, 0.0), p(x, 1.0, 1.0), p(x, 0.0, 1.0)],
                });
            }
        }
        let (tris, nodes) = build_bvh(&tris);
        let lin = LinearIntersector {
            triangles: &tris,
            order: &[],
        };
        let mut rays = vec![];
        let grid = [-0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5];
        let dirs = [
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, -1.0, 1.0),
            Vec3::new(1.0, 0.0, 1e-30),
        ];
        for &a in &grid {
            for &b in &grid {
                for &c in &[-1.0, 0.0, 0.5, 1.0, 3.0] {
                    for d in dirs {
                        // Origins on the slab planes, moving within them.
                        rays.push((Ray::new(Vec3::new(a, b, c), d), f32::INFINITY));
                        rays.push((Ray::new(Vec3::new(c, a, b), d), f32::INFINITY));
                    }
                }
            }
        }
        let hits = agree(&tris, &nodes, &rays);
        assert!(hits > rays.len() / 6, "{hits} of {}", rays.len());
        // Rays from anywhere aimed at points on the edges of the (flat) face
        // triangles: there the entry and exit distances of the flat boxes
        // are equal, and only the far scaling keeps rounding from culling.
        let mut rng = Rng::new(13, 14);
        let mut rays = vec![];
        for _ in 0..20000 {
            let t = &tris[rng.next_u32() as usize % tris.len()];
            let e = rng.next_u32() as usize % 3;
            let (a, b) = (Vec3::from(t.v[e]), Vec3::from(t.v[(e + 1) % 3]));
            let target = a + (b - a) * rng.uniform();
            let o = v3(&mut rng) * 8.0 - 3.0;
            rays.push((Ray::new(o, target - o), f32::INFINITY));
        }
        let hits = agree(&tris, &nodes, &rays);
        assert!(hits > rays.len() / 2, "{hits} of {}", rays.len());
        // A ray along the top face plane z = 1 hits the wall x = 1 at its edge.
        let ray = Ray::new(Vec3::new(-1.0, 0.5, 1.0), Vec3::X);
        assert!(lin.closest_hit(&ray, f32::INFINITY).is_some());
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn simd_child_test_equals_scalar_bit_for_bit() {
        // The SSE test needs only the x86_64 baseline; the whole traversal
        // in each variant is compared with the linear intersector above.
        let mut rng = Rng::new(7, 8);
        let pick = |rng: &mut Rng, xs: &[f32]| xs[rng.next_u32() as usize % xs.len()];
        let special = [0.0, -0.0, 1.0, -1.0, 0.5, 2.0];
        for k in 0..20000 {
            let mut node = Bvh4Node::EMPTY;
            for s in 0..4 {
                if rng.uniform() < 0.15 {
                    continue; // empty slot
                }
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for a in 0..3 {
                    let x = if rng.uniform() < 0.3 {
                        pick(&mut rng, &special)
                    } else {
                        rng.uniform() * 4.0 - 2.0
                    };
                    let w = if rng.uniform() < 0.2 {
                        0.0
                    } else {
                        rng.uniform()
                    };
                    lo[a] = x;
                    hi[a] = x + w;
                }
                node.set_slot_box(s, lo, hi);
                node.child[s] = s as u32;
            }
            let comp = |rng: &mut Rng| {
                if rng.uniform() < 0.25 {
                    pick(rng, &special)
                } else {
                    rng.uniform() * 6.0 - 3.0
                }
            };
            let o = Vec3::new(comp(&mut rng), comp(&mut rng), comp(&mut rng));
            let d = Vec3::new(comp(&mut rng), comp(&mut rng), comp(&mut rng));
            let ray = SlabRay4::new(&Ray::new(o, d));
            let limit = match k % 4 {
                0 => f32::INFINITY,
                1 => 0.0,
                _ => rng.uniform() * 3.0,
            };
            let (m0, t0) = Scalar::test(&node, &ray, limit);
            let (m1, t1) = Sse::test(&node, &ray, limit);
            assert_eq!(m0, m1, "{node:?} {ray:?} {limit}");
            for s in (0..4).filter(|s| m0 >> s & 1 == 1) {
                assert_eq!(t0[s].to_bits(), t1[s].to_bits());
            }
            // The quantised node: scalar equals SSE, and every box the
            // exact node enters, the outward-rounded one enters no later.
            if let Some(q) = Bvh4QNode::quantise(&node) {
                let (m2, t2) = Scalar::test_q(&q, &ray, limit);
                let (m3, t3) = Sse::test_q(&q, &ray, limit);
                assert_eq!(m2, m3, "{q:?} {ray:?} {limit}");
                for s in (0..4).filter(|s| m2 >> s & 1 == 1) {
                    assert_eq!(t2[s].to_bits(), t3[s].to_bits());
                }
                for s in (0..4).filter(|s| m0 >> s & 1 == 1) {
                    assert_eq!(m2 >> s & 1, 1, "{q:?} {node:?} {ray:?} {limit}");
                    assert!(t2[s] <= t0[s]);
                }
            }
            // Empty slots are never entered.
            for s in (0..4).filter(|&s| node.child[s] == BVH4_EMPTY) {
                assert_eq!(m0 >> s & 1, 0);
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn simd_8_wide_child_test_equals_scalar_bit_for_bit() {
        let mut rng = Rng::new(17, 18);
        let pick = |rng: &mut Rng, xs: &[f32]| xs[rng.next_u32() as usize % xs.len()];
        let special = [0.0, -0.0, 1.0, -1.0, 0.5, 2.0];
        let avx2 = Simd::Avx2.is_available();
        for k in 0..20000 {
            let used = 1 + rng.next_u32() as usize % 8;
            let slots: Vec<_> = (0..used)
                .map(|s| {
                    let mut lo = [0.0; 3];
                    let mut hi = [0.0; 3];
                    for a in 0..3 {
                        let x = if rng.uniform() < 0.3 {
                            pick(&mut rng, &special)
                        } else {
                            rng.uniform() * 4.0 - 2.0
                        };
                        let w = if rng.uniform() < 0.2 {
                            0.0
                        } else {
                            rng.uniform()
                        };
                        lo[a] = x;
                        hi[a] = x + w;
                    }
                    (lo, hi, s as u32, 1)
                })
                .collect();
            let node = Bvh8QNode::quantise(&slots).unwrap();
            let comp = |rng: &mut Rng| {
                if rng.uniform() < 0.25 {
                    pick(rng, &special)
                } else {
                    rng.uniform() * 6.0 - 3.0
                }
            };
            let o = Vec3::new(comp(&mut rng), comp(&mut rng), comp(&mut rng));
            let d = Vec3::new(comp(&mut rng), comp(&mut rng), comp(&mut rng));
            let ray = SlabRay4::new(&Ray::new(o, d));
            let limit = match k % 4 {
                0 => f32::INFINITY,
                1 => 0.0,
                _ => rng.uniform() * 3.0,
            };
            let (m0, t0) = Scalar::test_q8(&node, &ray, limit);
            let mut results = vec![Sse::test_q8(&node, &ray, limit)];
            if avx2 {
                results.push(Avx2::test_q8(&node, &ray, limit));
            }
            for (m1, t1) in results {
                assert_eq!(m0, m1, "{node:?} {ray:?} {limit}");
                for s in (0..8).filter(|s| m0 >> s & 1 == 1) {
                    assert_eq!(t0[s].to_bits(), t1[s].to_bits());
                }
            }
            // Empty slots are never entered; every exact box entered is
            // entered by its outward-rounded one, no later.
            assert_eq!(m0 >> used, 0);
            for (s, chunk) in slots.chunks(4).enumerate() {
                let mut exact = Bvh4Node::EMPTY;
                for (i, &(lo, hi, _, _)) in chunk.iter().enumerate() {
                    exact.set_slot_box(i, lo, hi);
                    exact.child[i] = 0;
                }
                let (me, te) = Scalar::test(&exact, &ray, limit);
                for i in (0..chunk.len()).filter(|i| me >> i & 1 == 1) {
                    assert_eq!(m0 >> (4 * s + i) & 1, 1, "{node:?} {ray:?} {limit}");
                    assert!(t0[4 * s + i] <= te[i]);
                }
            }
        }
    }

    /// A blob of `b` with the binary BVH collapsed into a Bvh4Nodes
    /// section, after `edit` has changed the wide nodes.
    fn with_bvh4(b: &SceneBuilder, edit: impl FnOnce(&mut Vec<Bvh4Node>)) -> Vec<u8> {
        let bytes = b.finish();
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let mut wide = collapse4(blob.bvh_nodes);
        edit(&mut wide);
        let mut w = BlobWriter::new();
        w.manifest(&blob.manifest);
        w.pod(SectionKind::Triangles, blob.triangles);
        w.pod(SectionKind::Shading, blob.shading);
        w.pod(SectionKind::TriInfo, blob.tri_info);
        w.pod(SectionKind::BvhNodes, blob.bvh_nodes);
        w.pod(SectionKind::Bvh4Nodes, &wide);
        w.finish(blob.features, blob.header.content_hash)
    }

    fn scene(n: usize) -> SceneBuilder {
        let mut rng = Rng::new(9, 10);
        let mut b = SceneBuilder::new();
        b.bvh = true;
        for t in random_soup(&mut rng, n) {
            b.triangle(t.v.map(Vec3::from_array), 0, formats::NO_LIGHT);
        }
        b
    }

    #[test]
    fn accel_uses_the_bvh4_section() {
        let b = scene(200);
        let bytes = with_bvh4(&b, |_| {});
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        assert!(blob.bvh4_nodes.len() > 1);
        let accel = crate::geometry::Accel::new(&blob);
        assert_eq!(accel.name(), "bvh4");
        let lin = LinearIntersector {
            triangles: blob.triangles,
            order: blob.tri_info,
        };
        let mut rng = Rng::new(11, 12);
        for _ in 0..500 {
            let (ray, t_max) = random_ray(&mut rng);
            assert_eq!(accel.closest_hit(&ray, t_max), lin.closest_hit(&ray, t_max));
            assert_eq!(accel.any_hit(&ray, t_max), lin.any_hit(&ray, t_max));
        }
    }

    #[test]
    fn invalid_bvh4_sections_are_rejected() {
        let b = scene(50);
        let parse = |bytes: Vec<u8>| {
            let buf = AlignedBuf::new(&bytes);
            Blob::parse(buf.as_bytes())
                .map(|_| ())
                .map_err(|e| e.to_string())
        };
        // Index of a node with an interior child, and that slot.
        let interior = |w: &Vec<Bvh4Node>| {
            (0..w.len())
                .flat_map(|i| (0..4).map(move |s| (i, s)))
                .find(|&(i, s)| !w[i].is_empty_slot(s) && w[i].count[s] == 0)
                .unwrap()
        };
        let leaf = |w: &Vec<Bvh4Node>| {
            (0..w.len())
                .flat_map(|i| (0..4).map(move |s| (i, s)))
                .find(|&(i, s)| w[i].count[s] > 0)
                .unwrap()
        };
        type Edit = Box<dyn Fn(&mut Vec<Bvh4Node>)>;
        let cases: Vec<(&str, Edit)> = vec![
            (
                "child before its parent",
                Box::new(move |w| {
                    let (i, s) = interior(w);
                    w[i].child[s] = i as u32;
                }),
            ),
            (
                "child out of range",
                Box::new(move |w| {
                    let (i, s) = interior(w);
                    w[i].child[s] = w.len() as u32;
                }),
            ),
            (
                "leaf past the triangles",
                Box::new(move |w| {
                    let (i, s) = leaf(w);
                    w[i].count[s] = u32::MAX;
                }),
            ),
            (
                "leaf overlapping another",
                Box::new(move |w| {
                    let (i, s) = leaf(w);
                    w[i].child[s] = if w[i].child[s] == 0 { 1 } else { 0 };
                }),
            ),
            (
                "non-finite box",
                Box::new(move |w| {
                    let (i, s) = leaf(w);
                    w[i].max_y[s] = f32::NAN;
                }),
            ),
            (
                "node without a parent",
                Box::new(move |w| w.push(Bvh4Node::EMPTY)),
            ),
            (
                "triangle in no leaf",
                Box::new(move |w| {
                    let (i, s) = leaf(w);
                    w[i].child[s] = BVH4_EMPTY;
                    w[i].count[s] = 0;
                }),
            ),
        ];
        assert_eq!(parse(with_bvh4(&b, |_| {})), Ok(()));
        for (what, edit) in cases {
            let r = parse(with_bvh4(&b, |w| edit(w)));
            assert!(
                r.as_ref().is_err_and(|e| e.contains("BVH4")),
                "{what}: {r:?}"
            );
        }
    }
}
