//! Scenes of a few triangles traced without a tree: every triangle is
//! tested, sixteen at a time in SIMD lanes (SIMD across triangles).
//!
//! A BVH over a few dozen triangles still costs a ray several node tests,
//! a sorted stack and a branch per child and per leaf, most of them
//! unpredictable on incoherent rays (a bounce ray in a Cornell box: some
//! 630 instructions for 4 nodes and 17 leaves). Here a ray meets the
//! sixteen triangles of a block at once, without a branch: the
//! watertight test [`intersect_sheared`](super::intersect_sheared) runs
//! in lanes with the same operations in the same order (translation,
//! permutation, shear, the edge functions with their filter and `f64`
//! fallback, their signs, the determinant, the range of the scaled `t`,
//! and for a triangle that straddles the ray's origin the conservative
//! `t > 0` bound but for its factor `|1 / det|`); the one or two lanes
//! left then finish one at a time with the scalar test's own last steps
//! (`finish_hit`: `t` and the barycentrics from `1 / det`, the range of
//! `t`, the bound), so each lane's decision and hit are the scalar test's
//! bit for bit. A triangle with no area is never hit; that does not
//! depend on the ray, so its lane is switched off once, at construction.
//! The permutation is the ray's, the same in every lane, so a block stores
//! each vertex coordinate as its own row and the ray picks the rows.
//!
//! The answers are [`LinearIntersector`]'s: triangles are considered in
//! index order with the same shrinking limit (the best hit's `t`,
//! inclusive) and the same tie rule (`wins_tie`). Every block is tested
//! first, at the query's limit; a lane's hit is then judged at the limit
//! reached since by the scalar test's two range tests, the only steps of
//! that test that read the limit (it computes the same values), as the
//! linear intersector would test it there.
//!
//! [`Accel::for_render`](super::Accel::for_render) uses it for scenes of
//! at most [`FLAT_UPTO`] triangles on CPUs with AVX-512 (sixteen lanes).
//! Elsewhere those scenes keep their BVH: with AVX2 alone a block in two
//! halves of eight was slower than the tree (docs/performance.md).

use super::accel::{keep_closest, Hit, Intersector, LinearIntersector};
use super::bvh4::Bvh8QIntersector;
use super::triangle::{is_degenerate, Candidates, ShearedRay, LOOSEN};
use super::Ray;
use formats::{TriInfo, Triangle};
use glam::Vec3;
use std::mem::MaybeUninit;

/// Scenes of at most this many triangles are traced by
/// [`FlatIntersector`] (where it is faster than the BVH: see
/// docs/performance.md, "Tiny scenes without a tree").
pub const FLAT_UPTO: usize = 32;

/// Triangles per block: the lanes of an AVX-512 register.
const W: usize = 16;

/// Blocks of a scene of [`FLAT_UPTO`] triangles.
const MAX_BLOCKS: usize = FLAT_UPTO.div_ceil(W);

/// Sixteen triangles, one per lane: `v[j][a][l]` is coordinate `a` of
/// vertex `j` of the block's triangle `l`. Lanes past the scene's last
/// triangle repeat it; they and the lanes of triangles with no area are
/// off in `live`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Block {
    v: [[[f32; W]; 3]; 3],
    live: u32,
}

/// What a block's lanes computed for its candidates (bit `l` of the mask
/// [`x86::test`] returns), for the caller to finish one lane at a time;
/// the scaled `t` and the determinant are also what [`accepts_at`] reads
/// for a smaller limit.
type Lanes = Candidates<W>;

/// Whether the scalar test, having hit a triangle at `t` (scaled `t`
/// `ts`, determinant `det`) with some limit, hits it with the smaller
/// `limit` too: the same operations as its two range tests, the only
/// steps that read the limit.
#[inline(always)]
fn accepts_at(limit: f32, t: f32, ts: f32, det: f32) -> bool {
    let loose = limit * det * LOOSEN;
    !((det < 0.0 && ts < loose) || (det > 0.0 && ts > loose) || t > limit)
}

/// Tests every triangle, sixteen at a time (see the module docs).
#[derive(Clone, Debug)]
pub struct FlatIntersector<'a> {
    triangles: &'a [Triangle],
    order: &'a [TriInfo],
    blocks: Vec<Block>,
    /// The coherent batch queries go to this BVH when there is one: its
    /// packets trace eight camera rays for little more than one.
    coherent: Option<Bvh8QIntersector<'a>>,
}

/// Whether this CPU has the AVX-512 lanes [`FlatIntersector`] needs.
pub fn flat_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
impl<'a> FlatIntersector<'a> {
    /// Over `triangles` (at most [`FLAT_UPTO`]) with ties broken by
    /// `order` (as [`LinearIntersector::order`]); `None` without AVX-512
    /// ([`flat_available`]) or for more triangles.
    pub fn new(triangles: &'a [Triangle], order: &'a [TriInfo]) -> Option<FlatIntersector<'a>> {
        if !flat_available() || triangles.len() > FLAT_UPTO {
            return None;
        }
        let blocks = triangles
            .chunks(W)
            .map(|c| {
                let mut b = Block {
                    v: [[[0.0; W]; 3]; 3],
                    live: 0,
                };
                for l in 0..W {
                    let t = &c[l.min(c.len() - 1)];
                    for (j, p) in t.v.iter().enumerate() {
                        for (a, x) in p.iter().enumerate() {
                            b.v[j][a][l] = *x;
                        }
                    }
                    let [p0, p1, p2] = t.v.map(Vec3::from_array);
                    if l < c.len() && !is_degenerate(p0, p1, p2) {
                        b.live |= 1 << l;
                    }
                }
                b
            })
            .collect();
        Some(FlatIntersector {
            triangles,
            order,
            blocks,
            coherent: None,
        })
    }

    /// With the coherent batch queries ([`Intersector::closest_hits_coherent`],
    /// [`Intersector::any_hits_coherent`]) answered by `bvh`, a BVH over
    /// the same triangles and order (the same answers: both are the linear
    /// intersector's).
    pub fn with_coherent(self, bvh: Bvh8QIntersector<'a>) -> Self {
        FlatIntersector {
            coherent: Some(bvh),
            ..self
        }
    }

    /// The closest hit.
    #[inline(always)]
    fn closest(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let s = ShearedRay::new(ray)?;
        self.closest_lane(&LaneRay::new(&s), t_max)
    }

    /// For each prepared ray (`None`: one that hits nothing) the closest
    /// hit with `t` in `(0, t_max]`, as [`Intersector::closest_hits`]
    /// gives it for the ray: for a wavefront whose rays were made in SIMD
    /// lanes, which prepare them there too (eight divisions at once where
    /// each query did three).
    #[cfg(target_arch = "x86_64")]
    pub(crate) fn closest_prepared(
        &self,
        rays: &[(Option<LaneRay>, f32)],
        out: &mut [Option<Hit>],
    ) {
        // Safety: a `FlatIntersector` exists only where the CPU has
        // AVX-512 F (`new` checks it).
        unsafe { x86::closest_prepared(self, rays, out) }
    }

    /// [`FlatIntersector::closest`] of a ray already prepared.
    #[inline(always)]
    fn closest_lane(&self, r: &LaneRay, t_max: f32) -> Option<Hit> {
        let r = *r;
        // Every block's lanes first, at `t_max`. Not initialised: zeroing
        // them cost a tenth of a query.
        let mut lanes = [const { MaybeUninit::<Lanes>::uninit() }; MAX_BLOCKS];
        let mut masks = [0u32; MAX_BLOCKS];
        for ((block, lanes), mask) in self.blocks.iter().zip(&mut lanes).zip(&mut masks) {
            // Safety: AVX-512 is available (the entry points are compiled
            // with it and called only when it is); `lanes` is valid for
            // writes.
            *mask = unsafe {
                if t_max == f32::INFINITY {
                    x86::test::<false, false>(&r, block, t_max, lanes.as_mut_ptr())
                } else {
                    x86::test::<false, true>(&r, block, t_max, lanes.as_mut_ptr())
                }
            };
        }
        let mut best: Option<Hit> = None;
        let mut limit = t_max;
        for (k, (lanes, &mask)) in lanes.iter().zip(&masks).enumerate() {
            let lanes = lanes.as_ptr();
            let mut m = mask;
            while m != 0 {
                let l = m.trailing_zeros() as usize;
                m &= m - 1;
                let i = k * W + l;
                // Safety: `test` wrote lane `l` of a candidate, its bit
                // being set in `mask`.
                let Some(h) = (unsafe { Lanes::finish(lanes, l, t_max) }) else {
                    continue;
                };
                // The limit may have shrunk since the lanes were tested:
                // the scalar test at the new one computes the same values
                // and decides by its range tests alone.
                // Safety: as for `Lanes::finish`.
                let (ts, det) = unsafe { ((*lanes).ts[l], (*lanes).det[l]) };
                if limit != t_max && !accepts_at(limit, h.t, ts, det) {
                    continue;
                }
                if keep_closest(self.order, &mut best, h, i as u32) {
                    limit = h.t;
                }
            }
        }
        best
    }

    /// Whether anything is hit.
    #[inline(always)]
    fn any(&self, ray: &Ray, t_max: f32) -> bool {
        let Some(s) = ShearedRay::new(ray) else {
            return false;
        };
        self.any_lane(&LaneRay::new(&s), t_max)
    }

    /// [`FlatIntersector::any`] of a ray already prepared.
    #[inline(always)]
    fn any_lane(&self, r: &LaneRay, t_max: f32) -> bool {
        let r = *r;
        let mut lanes = MaybeUninit::<Lanes>::uninit();
        // A plain loop: `Iterator::any`'s closure would be compiled
        // without the caller's target features wherever it is not inlined.
        for block in &self.blocks {
            // Safety: as in `closest`.
            if unsafe { x86::test::<true, true>(&r, block, t_max, lanes.as_mut_ptr()) } != 0 {
                return true;
            }
        }
        false
    }

    /// [`FlatIntersector::blocked`] for rays prepared where they were made
    /// (`prepared[i]` is `rays[i]`'s, `None` for one that hits nothing;
    /// `rays` gives the limits).
    #[cfg(target_arch = "x86_64")]
    pub(crate) fn blocked_prepared(
        &self,
        prepared: &[Option<LaneRay>],
        rays: &[(Ray, f32)],
        live: &[bool],
        out: &mut [bool],
    ) -> usize {
        // Safety: a `FlatIntersector` exists only where the CPU has
        // AVX-512 F (`new` checks it).
        unsafe { x86::blocked_prepared(self, prepared, rays, live, out) }
    }

    /// For each ray with `live` set whether anything is hit (as
    /// [`Intersector::any_hits`]), and `true` for the others, which are
    /// not traced: a wavefront's shadow rays, some of whose entries hold
    /// no sample, without copying the others out first. Returns the rays
    /// traced.
    pub fn blocked(&self, rays: &[(Ray, f32)], live: &[bool], out: &mut [bool]) -> usize {
        #[cfg(target_arch = "x86_64")]
        // Safety: a `FlatIntersector` exists only where the CPU has
        // AVX-512 F (`new` checks it).
        unsafe {
            x86::blocked(self, rays, live, out)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let mut traced = 0;
            for (((ray, t_max), &l), o) in rays.iter().zip(live).zip(out) {
                *o = !l || {
                    traced += 1;
                    self.any_hit(ray, *t_max)
                };
            }
            traced
        }
    }

    /// The same answers, one triangle at a time (for tests).
    pub fn linear(&self) -> LinearIntersector<'a> {
        LinearIntersector {
            triangles: self.triangles,
            order: self.order,
        }
    }
}

/// The parts of a [`ShearedRay`] the lanes read: the permuted origin, the
/// permutation and the shear (a ray prepared for
/// `FlatIntersector::closest_prepared` and `blocked_prepared`).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub struct LaneRay {
    o: [f32; 3],
    /// The permutation (`u8`s: a prepared ray is stored per query).
    k: [u8; 3],
    sx: f32,
    sy: f32,
    sz: f32,
}

#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
impl LaneRay {
    #[inline(always)]
    fn new(s: &ShearedRay) -> LaneRay {
        let (k, sx, sy, sz) = s.parts();
        let o = s.origin();
        LaneRay::from_parts(k.map(|a| o[a]), k[2], sx, sy, sz)
    }

    /// The lane ray `ShearedRay::new` and [`LaneRay::new`] make of a ray
    /// whose direction's largest component is on axis `kz`, computed
    /// elsewhere with the same operations: the origin permuted as `k`
    /// (`kx = kz + 1`, `ky = kx + 1`, modulo 3) and `sx = -dx / dz`, `sy =
    /// -dy / dz`, `sz = 1 / dz`.
    #[inline(always)]
    pub(crate) fn from_parts(o: [f32; 3], kz: usize, sx: f32, sy: f32, sz: f32) -> LaneRay {
        let kx = (kz + 1) % 3;
        let k = [kx, (kx + 1) % 3, kz].map(|a| a as u8);
        LaneRay { o, k, sx, sy, sz }
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use lanes8::shear8;

/// Rays prepared in AVX2 lanes by the code that makes them.
#[cfg(target_arch = "x86_64")]
mod lanes8 {
    use super::LaneRay;
    use crate::simd8::*;
    use std::arch::x86_64::*;

    /// `ShearedRay::new` and [`LaneRay::new`] for eight rays from `o` along `d`
    /// in AVX2 lanes (which the caller must have):
    /// the origins permuted, the axis of each direction's largest component
    /// (x over y over z at ties), the shears `-dx / dz`, `-dy / dz`, `1 / dz`,
    /// and the lanes whose direction is finite with `dz` nonzero (the others
    /// hit nothing), each lane with the scalar operations.
    #[inline(always)]
    pub(crate) unsafe fn shear8(o: V3, d: V3) -> Sheared8 {
        let ad = d.abs();
        let (xy, xz, yz) = (gt(ad.x, ad.y), gt(ad.x, ad.z), gt(ad.y, ad.z));
        // kz = 0 where x beats y and z, else 1 where y beats z, else 2.
        let on_x = and(xy, xz);
        let on_y = _mm256_andnot_ps(xy, yz);
        // By kz = 0, 1, 2: (kx, ky) = (1, 2), (2, 0), (0, 1).
        let dz = select3(on_x, on_y, d.x, d.y, d.z);
        let dx = select3(on_x, on_y, d.y, d.z, d.x);
        let dy = select3(on_x, on_y, d.z, d.x, d.y);
        let ox = select3(on_x, on_y, o.y, o.z, o.x);
        let oy = select3(on_x, on_y, o.z, o.x, o.y);
        let oz = select3(on_x, on_y, o.x, o.y, o.z);
        let neg = _mm256_set1_ps(-0.0);
        let sx = _mm256_div_ps(_mm256_xor_ps(dx, neg), dz);
        let sy = _mm256_div_ps(_mm256_xor_ps(dy, neg), dz);
        let sz = _mm256_div_ps(_mm256_set1_ps(1.0), dz);
        let ok = and(not(eq(dz, _mm256_setzero_ps())), d.finite());
        let kz = _mm256_sub_epi32(
            _mm256_set1_epi32(2),
            _mm256_add_epi32(
                _mm256_and_si256(_mm256_castps_si256(on_x), _mm256_set1_epi32(2)),
                _mm256_and_si256(_mm256_castps_si256(on_y), _mm256_set1_epi32(1)),
            ),
        );
        let mut k = [0i32; W];
        _mm256_storeu_si256(k.as_mut_ptr().cast(), kz);
        let (mut os, mut ss) = ([[0.0f32; W]; 3], [[0.0f32; W]; 3]);
        for (out, v) in os.iter_mut().zip([ox, oy, oz]) {
            _mm256_storeu_ps(out.as_mut_ptr(), v);
        }
        for (out, v) in ss.iter_mut().zip([sx, sy, sz]) {
            _mm256_storeu_ps(out.as_mut_ptr(), v);
        }
        Sheared8 {
            o: os,
            kz: k,
            s: ss,
            ok: _mm256_movemask_ps(ok) as u32,
        }
    }

    /// Eight rays as [`shear8`] prepares them, lane by lane.
    pub(crate) struct Sheared8 {
        o: [[f32; W]; 3],
        kz: [i32; W],
        s: [[f32; W]; 3],
        ok: u32,
    }

    impl Sheared8 {
        /// Lane `j` as a [`LaneRay`] (`None`: it hits nothing).
        #[inline(always)]
        pub(crate) fn lane(&self, j: usize) -> Option<LaneRay> {
            if self.ok >> j & 1 == 0 {
                return None;
            }
            let (o, s) = (&self.o, &self.s);
            let o = [o[0][j], o[1][j], o[2][j]];
            Some(LaneRay::from_parts(
                o,
                self.kz[j] as usize,
                s[0][j],
                s[1][j],
                s[2][j],
            ))
        }
    }

    /// `a` where `kz0`, else `b` where `kz1`, else `c`.
    #[inline(always)]
    unsafe fn select3(kz0: __m256, kz1: __m256, a: __m256, b: __m256, c: __m256) -> __m256 {
        _mm256_blendv_ps(_mm256_blendv_ps(c, b, kz1), a, kz0)
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;
    use crate::geometry::gamma;
    use crate::geometry::triangle::{EDGE_ABS, EDGE_REL};
    use std::arch::x86_64::*;
    use std::ptr::addr_of_mut;

    // Helpers as functions, not closures: a closure is compiled without
    // the caller's target features wherever LLVM does not inline it (then
    // every intrinsic in it is a call), and it declined to in a larger
    // caller. Functions marked `inline(always)` are always inlined.
    #[inline(always)]
    unsafe fn lt(a: __m512, b: __m512) -> __mmask16 {
        _mm512_cmp_ps_mask::<_CMP_LT_OQ>(a, b)
    }

    #[inline(always)]
    unsafe fn le(a: __m512, b: __m512) -> __mmask16 {
        _mm512_cmp_ps_mask::<_CMP_LE_OQ>(a, b)
    }

    #[inline(always)]
    unsafe fn c(x: f32) -> __m512 {
        _mm512_set1_ps(x)
    }

    /// Lanes 0-7 and 8-15 as `f64`.
    #[inline(always)]
    unsafe fn low(v: __m512) -> __m512d {
        _mm512_cvtps_pd(_mm512_castps512_ps256(v))
    }

    #[inline(always)]
    unsafe fn high(v: __m512) -> __m512d {
        _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(
            _mm512_castps_pd(v),
        )))
    }

    /// The largest magnitude of three lanes' values.
    #[inline(always)]
    unsafe fn max3(v: [__m512; 3]) -> __m512 {
        _mm512_max_ps(
            _mm512_abs_ps(v[0]),
            _mm512_max_ps(_mm512_abs_ps(v[1]), _mm512_abs_ps(v[2])),
        )
    }

    /// The edge functions `x[i] y[j] - y[i] x[j]` for `(i, j)` = (1, 2),
    /// (2, 0), (0, 1), lane by lane: the scalar test's
    /// [`edge_function`](crate::geometry::triangle::edge_function), with
    /// its filter, and its exact `f64` fallback for the whole block when a
    /// lane needs it.
    #[inline(always)]
    unsafe fn edges(x: &[__m512; 3], y: &[__m512; 3]) -> ([__m512; 3], bool) {
        let (rel, tiny) = (_mm512_set1_ps(EDGE_REL), _mm512_set1_ps(EDGE_ABS));
        let mut e = [_mm512_setzero_ps(); 3];
        let mut sure = [0; 3];
        for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let p = _mm512_mul_ps(y[i], x[j]);
            let f = _mm512_fmsub_ps(x[i], y[j], p);
            let bound = _mm512_fmadd_ps(_mm512_abs_ps(p), rel, tiny);
            sure[k] = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(_mm512_abs_ps(f), bound);
            e[k] = _mm512_add_ps(f, _mm512_fnmadd_ps(y[i], x[j], p));
        }
        let all_sure = sure[0] & sure[1] & sure[2] == 0xffff;
        if !all_sure {
            for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
                let lo = _mm512_cvtpd_ps(_mm512_sub_pd(
                    _mm512_mul_pd(low(x[i]), low(y[j])),
                    _mm512_mul_pd(low(y[i]), low(x[j])),
                ));
                let hi = _mm512_cvtpd_ps(_mm512_sub_pd(
                    _mm512_mul_pd(high(x[i]), high(y[j])),
                    _mm512_mul_pd(high(y[i]), high(x[j])),
                ));
                let exact = _mm512_castpd_ps(_mm512_insertf64x4::<1>(
                    _mm512_castpd256_pd512(_mm256_castps_pd(lo)),
                    _mm256_castps_pd(hi),
                ));
                e[k] = _mm512_mask_blend_ps(sure[k], exact, e[k]);
            }
        }
        (e, all_sure)
    }

    /// The conservative bound on `t` of pbrt-v4 §6.8.7 (for a triangle
    /// that straddles the ray's origin), as the scalar test computes it,
    /// but for the factor `|1 / det|`.
    #[inline(always)]
    unsafe fn straddle_bound(
        x: &[__m512; 3],
        y: &[__m512; 3],
        z: &[__m512; 3],
        zs: &[__m512; 3],
        e: &[__m512; 3],
    ) -> __m512 {
        let max_z_world = max3(*z);
        let max_zt = max3(*zs);
        let delta_z = _mm512_mul_ps(c(gamma(3)), max_zt);
        let max_xt = max3(*x);
        let max_yt = max3(*y);
        let delta_x = _mm512_mul_ps(c(gamma(5)), _mm512_add_ps(max_xt, max_z_world));
        let delta_y = _mm512_mul_ps(c(gamma(5)), _mm512_add_ps(max_yt, max_z_world));
        let delta_e = _mm512_mul_ps(
            c(2.0),
            _mm512_add_ps(
                _mm512_add_ps(
                    _mm512_mul_ps(_mm512_mul_ps(c(gamma(2)), max_xt), max_yt),
                    _mm512_mul_ps(delta_y, max_xt),
                ),
                _mm512_mul_ps(delta_x, max_yt),
            ),
        );
        let max_e = max3(*e);
        _mm512_mul_ps(
            c(3.0),
            _mm512_add_ps(
                _mm512_add_ps(
                    _mm512_mul_ps(_mm512_mul_ps(c(gamma(3)), max_e), max_zt),
                    _mm512_mul_ps(delta_e, max_zt),
                ),
                _mm512_mul_ps(delta_z, max_e),
            ),
        )
    }

    /// The watertight test of a block's live lanes at `limit` up to the
    /// range of the scaled `t`: the mask of the lanes still candidates,
    /// with what the test's last steps ([`Candidates::finish`]) read of them
    /// written to `*out` (which may be uninitialised). `EARLY` (any hit):
    /// those last steps too, lane by lane up to the first hit, and the mask
    /// of that lane (or 0). `BOUNDED` unless `limit` is infinite.
    ///
    /// # Safety
    /// The CPU must have AVX-512 F; `out` must be valid for writes.
    #[inline(always)]
    pub(super) unsafe fn test<const EARLY: bool, const BOUNDED: bool>(
        r: &LaneRay,
        b: &Block,
        limit: f32,
        out: *mut Lanes,
    ) -> u32 {
        let zero = _mm512_setzero_ps();
        let (ox, oy, oz) = (
            _mm512_set1_ps(r.o[0]),
            _mm512_set1_ps(r.o[1]),
            _mm512_set1_ps(r.o[2]),
        );
        let (sx, sy, sz) = (
            _mm512_set1_ps(r.sx),
            _mm512_set1_ps(r.sy),
            _mm512_set1_ps(r.sz),
        );
        let [kx, ky, kz] = r.k.map(usize::from);
        let mut x = [zero; 3];
        let mut y = [zero; 3];
        let mut z = [zero; 3];
        for j in 0..3 {
            let lx = _mm512_sub_ps(_mm512_load_ps(b.v[j][kx].as_ptr()), ox);
            let ly = _mm512_sub_ps(_mm512_load_ps(b.v[j][ky].as_ptr()), oy);
            let lz = _mm512_sub_ps(_mm512_load_ps(b.v[j][kz].as_ptr()), oz);
            z[j] = lz;
            x[j] = _mm512_fmadd_ps(sx, lz, lx);
            y[j] = _mm512_fmadd_ps(sy, lz, ly);
        }
        let (e, all_sure) = edges(&x, &y);
        // Mixed signs (the ray misses), and a zero determinant. Where the
        // filter vouched for every edge function, none is 0 or NaN, so
        // the signs are mixed exactly where the sign bits differ, and
        // three nonzero values of one sign do not sum to 0.
        let det = _mm512_add_ps(_mm512_add_ps(e[0], e[1]), e[2]);
        let mixed_or_flat = if all_sure {
            let differ = _mm512_ternarylogic_epi32::<0x7e>(
                _mm512_castps_si512(e[0]),
                _mm512_castps_si512(e[1]),
                _mm512_castps_si512(e[2]),
            );
            _mm512_cmplt_epi32_mask(differ, _mm512_setzero_si512())
        } else {
            let neg = lt(e[0], zero) | lt(e[1], zero) | lt(e[2], zero);
            let pos = lt(zero, e[0]) | lt(zero, e[1]) | lt(zero, e[2]);
            (neg & pos) | _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(det, zero)
        };
        let zs = [
            _mm512_mul_ps(z[0], sz),
            _mm512_mul_ps(z[1], sz),
            _mm512_mul_ps(z[2], sz),
        ];
        let ts = _mm512_fmadd_ps(
            e[2],
            zs[2],
            _mm512_fmadd_ps(e[1], zs[1], _mm512_mul_ps(e[0], zs[0])),
        );
        // The range of the scaled `t`. At an infinite limit (`!BOUNDED`:
        // bounce rays) `loose` is an infinity or NaN and both of its
        // comparisons are false, so they are left out.
        let (neg_det, pos_det) = if BOUNDED {
            let lim = _mm512_set1_ps(limit);
            let loose = _mm512_mul_ps(_mm512_mul_ps(lim, det), _mm512_set1_ps(LOOSEN));
            (
                lt(det, zero) & (le(zero, ts) | lt(ts, loose)),
                lt(zero, det) & (le(ts, zero) | lt(loose, ts)),
            )
        } else {
            (lt(det, zero) & le(zero, ts), lt(zero, det) & le(ts, zero))
        };
        let early = mixed_or_flat | neg_det | pos_det;
        let candidates = !(early as u32) & b.live;
        if EARLY && candidates == 0 {
            // No lane is left for `t`: the rest is skipped (most blocks of
            // a shadow ray end here).
            return 0;
        }
        // The few lanes left finish one at a time ([`Candidates::finish`]: the
        // division and the tests after it in the scalar test's
        // operations; one lane's division is the same correctly rounded
        // quotient), instead of a 16-lane division: closest hits in the
        // caller, any hit here up to the first.
        _mm512_store_ps(addr_of_mut!((*out).ts).cast::<f32>(), ts);
        _mm512_store_ps(addr_of_mut!((*out).det).cast::<f32>(), det);
        for (i, e) in e.iter().enumerate() {
            _mm512_store_ps(addr_of_mut!((*out).e[i]).cast::<f32>(), *e);
        }
        let ahead = (lt(zero, zs[0]) & lt(zero, zs[1]) & lt(zero, zs[2])) as u32;
        // The conservative `t > 0` bound of a triangle that straddles the
        // origin, for the lanes that need it: all of it but |1 / det|.
        if candidates & !ahead != 0 {
            let partial = straddle_bound(&x, &y, &z, &zs, &e);
            _mm512_store_ps(addr_of_mut!((*out).bound).cast::<f32>(), partial);
        }
        (*out).ahead = ahead;
        if !EARLY {
            return candidates;
        }
        let mut m = candidates;
        while m != 0 {
            let l = m.trailing_zeros() as usize;
            m &= m - 1;
            // Safety: `out` holds lane `l` of a candidate (written above).
            if Lanes::finish(out, l, limit).is_some() {
                return 1 << l;
            }
        }
        0
    }

    /// `FlatIntersector::closest` and `any`, one ray or a batch, compiled
    /// with AVX-512 F enabled (so that everything they inline is too).
    ///
    /// # Safety
    /// The CPU must support AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn closest(
        f: &FlatIntersector,
        rays: &[(Ray, f32)],
        out: &mut [Option<Hit>],
    ) {
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = f.closest(ray, *t_max);
        }
    }

    /// [`FlatIntersector::closest_prepared`].
    ///
    /// # Safety
    /// The CPU must support AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn closest_prepared(
        f: &FlatIntersector,
        rays: &[(Option<LaneRay>, f32)],
        out: &mut [Option<Hit>],
    ) {
        // A plain match: a closure would be compiled without the target
        // features wherever it is not inlined.
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = match ray {
                Some(r) => f.closest_lane(r, *t_max),
                None => None,
            };
        }
    }

    /// See [`closest`].
    ///
    /// # Safety
    /// The CPU must support AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn any(f: &FlatIntersector, rays: &[(Ray, f32)], out: &mut [bool]) {
        for ((ray, t_max), o) in rays.iter().zip(out) {
            *o = f.any(ray, *t_max);
        }
    }

    /// [`FlatIntersector::blocked_prepared`].
    ///
    /// # Safety
    /// The CPU must support AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn blocked_prepared(
        f: &FlatIntersector,
        prepared: &[Option<LaneRay>],
        rays: &[(Ray, f32)],
        live: &[bool],
        out: &mut [bool],
    ) -> usize {
        let mut traced = 0;
        for (((r, (_, t_max)), &l), o) in prepared.iter().zip(rays).zip(live).zip(out) {
            *o = !l || {
                traced += 1;
                match r {
                    Some(r) => f.any_lane(r, *t_max),
                    None => false,
                }
            };
        }
        traced
    }

    /// [`FlatIntersector::blocked`].
    ///
    /// # Safety
    /// The CPU must support AVX-512 F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn blocked(
        f: &FlatIntersector,
        rays: &[(Ray, f32)],
        live: &[bool],
        out: &mut [bool],
    ) -> usize {
        let mut traced = 0;
        for (((ray, t_max), &l), o) in rays.iter().zip(live).zip(out) {
            *o = !l || {
                traced += 1;
                f.any(ray, *t_max)
            };
        }
        traced
    }
}

// Safety (every `unsafe` call below): a `FlatIntersector` exists only
// where the CPU has AVX-512 F (`FlatIntersector::new` checks it).
#[cfg(target_arch = "x86_64")]
impl Intersector for FlatIntersector<'_> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut out = [None];
        self.closest_hits(&[(*ray, t_max)], &mut out);
        out[0]
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        let mut out = [false];
        self.any_hits(&[(*ray, t_max)], &mut out);
        out[0]
    }

    fn closest_hits(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        unsafe { x86::closest(self, rays, out) }
    }

    fn any_hits(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        unsafe { x86::any(self, rays, out) }
    }

    fn closest_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [Option<Hit>]) {
        match &self.coherent {
            Some(b) => b.closest_hits_coherent(rays, out),
            None => self.closest_hits(rays, out),
        }
    }

    fn any_hits_coherent(&self, rays: &[(Ray, f32)], out: &mut [bool]) {
        match &self.coherent {
            Some(b) => b.any_hits_coherent(rays, out),
            None => self.any_hits(rays, out),
        }
    }
}

/// Off x86_64 AVX-512 is never available, so no `FlatIntersector` is ever
/// made; the trait is implemented for the types to line up.
#[cfg(not(target_arch = "x86_64"))]
impl Intersector for FlatIntersector<'_> {
    fn closest_hit(&self, ray: &Ray, t_max: f32) -> Option<Hit> {
        self.linear().closest_hit(ray, t_max)
    }

    fn any_hit(&self, ray: &Ray, t_max: f32) -> bool {
        self.linear().any_hit(ray, t_max)
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// Whether this CPU can run the flat intersector (it is not used
    /// where it cannot, so there is nothing to test).
    fn available() -> bool {
        let ok = flat_available();
        if !ok {
            eprintln!("no AVX-512 on this CPU: the flat intersector is not used here");
        }
        ok
    }

    fn v(rng: &mut Rng) -> Vec3 {
        Vec3::new(rng.uniform(), rng.uniform(), rng.uniform())
    }

    /// Triangles at `scale` in a unit box, with the hard cases mixed in:
    /// exact duplicates (ties), triangles sharing edges, degenerate ones
    /// (a point, collinear vertices), and some far smaller than the rest.
    fn soup(rng: &mut Rng, n: usize, scale: f32) -> Vec<Triangle> {
        let mut tris: Vec<Triangle> = Vec::with_capacity(n);
        while tris.len() < n {
            let c = v(rng);
            let size = if rng.uniform() < 0.2 { 1e-3 } else { 0.5 };
            let mut t = Triangle {
                v: [0; 3].map(|_| (c + (v(rng) - 0.5) * size).to_array()),
            };
            match (rng.uniform() * 10.0) as u32 {
                0 if !tris.is_empty() => t = tris[(rng.uniform() * tris.len() as f32) as usize],
                1 if !tris.is_empty() => {
                    let o = tris[tris.len() - 1];
                    t.v[0] = o.v[2];
                    t.v[1] = o.v[1];
                }
                2 => t.v[2] = t.v[1],
                3 => {
                    let (a, b) = (Vec3::from(t.v[0]), Vec3::from(t.v[1]));
                    t.v[2] = a.lerp(b, 0.25).to_array();
                }
                _ => {}
            }
            tris.push(Triangle {
                v: t.v.map(|p| (Vec3::from(p) * scale).to_array()),
            });
        }
        tris
    }

    /// Rays from inside and outside the box, aimed at random points, at
    /// vertices and at edge points (where a test that is not exact
    /// differs), some unnormalised, a few with zero or non-finite
    /// directions; limits infinite, short, or exactly a hit's `t`.
    fn rays(rng: &mut Rng, tris: &[Triangle], scale: f32, n: usize) -> Vec<(Ray, f32)> {
        let lin = LinearIntersector {
            triangles: tris,
            order: &[],
        };
        (0..n)
            .map(|k| {
                let o = (v(rng) * 1.6 - 0.3) * scale;
                let t = &tris[(rng.uniform() * tris.len() as f32) as usize];
                let p = t.v.map(Vec3::from_array);
                let target = match k % 4 {
                    0 => p[(rng.uniform() * 3.0) as usize % 3],
                    1 => p[0].lerp(p[1], rng.uniform()),
                    2 => (v(rng) * 1.2 - 0.1) * scale,
                    _ => {
                        p[0] + rng.uniform() * (p[1] - p[0]) * 0.5
                            + rng.uniform() * (p[2] - p[0]) * 0.5
                    }
                };
                let d = match k % 97 {
                    0 => Vec3::ZERO,
                    1 => Vec3::new(f32::NAN, 1.0, 0.0),
                    2 => Vec3::new(f32::INFINITY, 1.0, 0.0),
                    _ => target - o,
                };
                let d = if k % 3 == 0 { d.normalize_or_zero() } else { d };
                let ray = Ray::new(o, d);
                let t_max = match k % 5 {
                    0 => 1.0,
                    1 => lin.closest_hit(&ray, f32::INFINITY).map_or(0.5, |h| h.t),
                    2 => rng.uniform() * 2.0,
                    _ => f32::INFINITY,
                };
                (ray, t_max)
            })
            .collect()
    }

    /// `rays` prepared eight at a time by [`shear8`], as the wavefront
    /// prepares its rays (scalar, where the CPU lacks AVX2).
    fn prepare(rays: &[(Ray, f32)]) -> Vec<(Option<LaneRay>, f32)> {
        let mut out = Vec::with_capacity(rays.len());
        for chunk in rays.chunks(8) {
            if !is_x86_feature_detected!("avx2") {
                out.extend(
                    chunk
                        .iter()
                        .map(|(r, t)| (ShearedRay::new(r).map(|s| LaneRay::new(&s)), *t)),
                );
                continue;
            }
            let mut o = [[0.0f32; 8]; 3];
            let mut d = [[0.0f32; 8]; 3];
            for (i, (r, _)) in chunk.iter().enumerate() {
                for a in 0..3 {
                    o[a][i] = r.o[a];
                    d[a][i] = r.d[a];
                }
            }
            // Safety: AVX2 is checked above.
            let s = unsafe {
                use crate::simd8::V3;
                shear8(V3::load(&o), V3::load(&d))
            };
            out.extend(chunk.iter().enumerate().map(|(i, (_, t))| (s.lane(i), *t)));
        }
        out
    }

    /// `shear8` gives each lane what `ShearedRay::new` and `LaneRay::new`
    /// give the ray, bit for bit: directions with ties between their
    /// largest components (either sign, zeros of either sign), axis
    /// aligned, tiny and huge, zero and not finite.
    #[test]
    fn rays_sheared_in_lanes_equal_rays_sheared_alone() {
        if !is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = Rng::new(12, 34);
        let special = [
            Vec3::new(1.0, 1.0, 0.5),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(-2.0, 2.0, -2.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(-0.0, 2.0, 2.0),
            Vec3::new(3.0, -0.0, 0.0),
            Vec3::new(1e-30, -1e-30, 1e-31),
            Vec3::new(1e30, 1e30, -1e30),
            Vec3::ZERO,
            Vec3::new(f32::NAN, 1.0, 0.0),
            Vec3::new(0.0, f32::NEG_INFINITY, 1.0),
        ];
        let mut rays: Vec<(Ray, f32)> = special
            .iter()
            .map(|&d| (Ray::new(v(&mut rng) * 5.0 - 2.0, d), 1.0))
            .collect();
        rays.extend((0..1000).map(|_| (Ray::new(v(&mut rng) * 9.0, v(&mut rng) - 0.5), 1.0)));
        let bits = |r: Option<LaneRay>| {
            r.map(|r| {
                let f = [r.o[0], r.o[1], r.o[2], r.sx, r.sy, r.sz].map(f32::to_bits);
                (f, r.k)
            })
        };
        for ((ray, _), (got, _)) in rays.iter().zip(prepare(&rays)) {
            let want = ShearedRay::new(ray).map(|s| LaneRay::new(&s));
            assert_eq!(bits(got), bits(want), "{ray:?}");
        }
    }

    /// Closest and any hits, single and batched, equal the linear
    /// intersector's on every block size around the lane counts, at tiny,
    /// unit and huge scales; so do the queries of prepared rays.
    #[test]
    fn answers_equal_the_linear_intersector() {
        let mut rng = Rng::new(5, 9);
        if !available() {
            return;
        }
        let more = soup(&mut rng, FLAT_UPTO + 1, 1.0);
        assert!(FlatIntersector::new(&more, &[]).is_none());
        for n in [1, 2, 7, 8, 9, 15, 16, 17, 31, 32] {
            for scale in [1e-25f32, 1e-4, 1.0, 3e3, 1e25] {
                let tris = soup(&mut rng, n, scale);
                let order: Vec<TriInfo> = (0..n)
                    .map(|i| TriInfo {
                        material: 0,
                        light: formats::NO_LIGHT,
                        source: ((i * 7) % n) as u32,
                    })
                    .collect();
                for order in [&[][..], &order[..]] {
                    let flat = FlatIntersector::new(&tris, order).unwrap();
                    let lin = flat.linear();
                    let rays = rays(&mut rng, &tris, scale, 600);
                    let mut hits = vec![None; rays.len()];
                    let mut any = vec![false; rays.len()];
                    flat.closest_hits(&rays, &mut hits);
                    flat.any_hits(&rays, &mut any);
                    let live: Vec<bool> = (0..rays.len()).map(|i| i % 3 != 1).collect();
                    let mut blocked = vec![false; rays.len()];
                    let traced = flat.blocked(&rays, &live, &mut blocked);
                    assert_eq!(traced, live.iter().filter(|&&l| l).count());
                    for (i, &b) in blocked.iter().enumerate() {
                        assert_eq!(b, !live[i] || any[i], "n {n} scale {scale} ray {i}");
                    }
                    // The same rays prepared in lanes, as the renderer's
                    // wavefront prepares them.
                    let prepared = prepare(&rays);
                    let mut hits_p = vec![None; rays.len()];
                    flat.closest_prepared(&prepared, &mut hits_p);
                    let lanes: Vec<Option<LaneRay>> = prepared.iter().map(|p| p.0).collect();
                    let mut blocked_p = vec![false; rays.len()];
                    let traced_p = flat.blocked_prepared(&lanes, &rays, &live, &mut blocked_p);
                    assert_eq!(
                        (traced_p, &blocked_p),
                        (traced, &blocked),
                        "n {n} scale {scale}"
                    );
                    assert_eq!(hits_p, hits, "n {n} scale {scale}");
                    for (i, (ray, t_max)) in rays.iter().enumerate() {
                        let want = lin.closest_hit(ray, *t_max);
                        let ctx = format!("n {n} scale {scale} ray {ray:?} t_max {t_max}");
                        assert_eq!(flat.closest_hit(ray, *t_max), want, "{ctx}");
                        assert_eq!(hits[i], want, "{ctx}");
                        assert_eq!(flat.any_hit(ray, *t_max), lin.any_hit(ray, *t_max), "{ctx}");
                        assert_eq!(any[i], want.is_some(), "{ctx}");
                    }
                }
            }
        }
    }

    /// Rays from inside a closed mesh (an octahedron split at its edges
    /// and vertices) always hit it: the lanes lose no hit at a shared edge.
    #[test]
    fn rays_from_inside_a_closed_mesh_all_hit() {
        let (v6, faces) = crate::testutil::octahedron();
        let tris: Vec<Triangle> = faces
            .iter()
            .map(|f| Triangle {
                v: f.map(|i| v6[i].to_array()),
            })
            .collect();
        let mut rng = Rng::new(2, 4);
        if !available() {
            return;
        }
        let flat = FlatIntersector::new(&tris, &[]).unwrap();
        for _ in 0..20_000 {
            let o = (v(&mut rng) - 0.5) * 0.5;
            let k = (rng.uniform() * 6.0) as usize % 6;
            let target = if rng.uniform() < 0.5 {
                v6[k]
            } else {
                v6[k].lerp(v6[(k + 2) % 6], rng.uniform())
            };
            let ray = Ray::new(o, target - o);
            assert!(flat.closest_hit(&ray, f32::INFINITY).is_some(), "{ray:?}");
            assert!(flat.any_hit(&ray, f32::INFINITY), "{ray:?}");
        }
    }
}
