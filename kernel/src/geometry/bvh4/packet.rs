//! Eight coherent rays traced together, one per AVX2 lane (SIMD across
//! rays).
//!
//! A packet walks the BVH once with a mask of the lanes still interested
//! in each node: a child is entered when the box test passes for any
//! lane, and carries the mask of those lanes down. A leaf's triangles are
//! tested against all its lanes at once by a prefilter, the watertight
//! test's own first half (translation, permutation, shear, the edge
//! functions, their signs, the determinant and the range of the
//! scaled `t`) with the same operations in the same order, so it rejects
//! exactly what the scalar test rejects at those steps and nothing else;
//! the few lanes that pass (almost always real hits) then finish one at a
//! time from the lanes' values with the scalar test's own last steps
//! ([`Candidates::finish`]: the division, the range of `t`, the straddle bound;
//! the whole scalar test again for them cost the Cornell box's render
//! 4%), after the triangle's area check. The answers are those
//! of single queries: a closest hit is the smallest `(t, order)` over all
//! triangles whatever the visiting order, and the box tests are the
//! scalar ones (same planes, same arithmetic, same NaN rule) in lanes.
//!
//! Lanes of one packet need not agree on anything: each keeps its own
//! permutation (blends pick the axes per lane), its own limit and its own
//! answer. What a packet costs is the union of its rays' walks: for rays
//! that start together and point the same way (camera rays of neighbouring
//! pixels, shadow rays from them to one light) that is about one ray's
//! walk done for eight; for incoherent rays it is most of the tree, and a
//! packet is slower than eight single rays.

use super::{Hit, Ray, ShearedRay, TriHit, Triangle, Wide4Intersector, WideNode, FAR_SCALE};
use super::{LOOSE, STACK};
use crate::geometry::accel::keep_closest;
use crate::geometry::gamma;
use crate::geometry::triangle::{is_degenerate, Candidates, EDGE_ABS, EDGE_REL, LOOSEN};
use crate::simd8::{abs, high, le, load8, low, lt};
use glam::Vec3;
use std::arch::x86_64::*;
use std::mem::MaybeUninit;
use std::ptr::addr_of_mut;

/// Rays per packet: one per 32-bit lane of an AVX register.
const W: usize = 8;
const ALL: u32 = (1 << W) - 1;

/// The rays of a packet, one per lane. Lanes without a ray (a short last
/// packet, or a ray that needs no traversal) hold a placeholder and are
/// left out of every mask.
struct Lanes {
    o: [__m256; 3],
    inv_d: [__m256; 3],
    /// Per axis `a` of the sheared frame (x, y, z): lanes whose source axis
    /// `k[a]` is 0, and lanes whose source axis is 1 (masks).
    k_is0: [__m256; 3],
    k_is1: [__m256; 3],
    sx: __m256,
    sy: __m256,
    sz: __m256,
    rays: [Ray; W],
    t_max: [f32; W],
    /// Lanes that hold a ray to trace.
    active: u32,
}

/// Lane `i` from `a` where `k[i] == 0`, from `b` where it is 1, from `c`
/// otherwise.
#[inline(always)]
unsafe fn pick(is0: __m256, is1: __m256, a: __m256, b: __m256, c: __m256) -> __m256 {
    _mm256_blendv_ps(_mm256_blendv_ps(c, b, is1), a, is0)
}

/// The edge functions `x[i] y[j] - y[i] x[j]` for `(i, j)` = (1, 2),
/// (2, 0), (0, 1), lane by lane: the scalar test's
/// [`edge_function`](crate::geometry::triangle::edge_function), with its
/// filter, and its exact `f64` fallback for the whole triangle when a lane
/// needs it.
#[inline(always)]
unsafe fn edges(x: &[__m256; 3], y: &[__m256; 3]) -> ([__m256; 3], bool) {
    let (rel, tiny) = (_mm256_set1_ps(EDGE_REL), _mm256_set1_ps(EDGE_ABS));
    let mut e = [_mm256_setzero_ps(); 3];
    let mut sure = [_mm256_setzero_ps(); 3];
    for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        let p = _mm256_mul_ps(y[i], x[j]);
        let f = _mm256_fmsub_ps(x[i], y[j], p);
        let bound = _mm256_fmadd_ps(abs(p), rel, tiny);
        sure[k] = _mm256_cmp_ps::<_CMP_GT_OQ>(abs(f), bound);
        e[k] = _mm256_add_ps(f, _mm256_fnmadd_ps(y[i], x[j], p));
    }
    let all = _mm256_and_ps(_mm256_and_ps(sure[0], sure[1]), sure[2]);
    let all_sure = _mm256_movemask_ps(all) == 0xff;
    if !all_sure {
        for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let lo = _mm256_cvtpd_ps(_mm256_sub_pd(
                _mm256_mul_pd(low(x[i]), low(y[j])),
                _mm256_mul_pd(low(y[i]), low(x[j])),
            ));
            let hi = _mm256_cvtpd_ps(_mm256_sub_pd(
                _mm256_mul_pd(high(x[i]), high(y[j])),
                _mm256_mul_pd(high(y[i]), high(x[j])),
            ));
            e[k] = _mm256_blendv_ps(_mm256_set_m128(hi, lo), e[k], sure[k]);
        }
    }
    (e, all_sure)
}

/// All ones where `bits` is set, as a float mask.
#[inline(always)]
fn mask_of(bits: [bool; W]) -> [f32; W] {
    bits.map(|b| if b { f32::from_bits(u32::MAX) } else { 0.0 })
}

impl Lanes {
    /// The packet of `rays` (at most `W`); lanes whose ray needs no
    /// traversal (zero or non-finite direction) are not active.
    #[inline(always)]
    unsafe fn new(rays: &[(Ray, f32)]) -> Lanes {
        let placeholder = Ray::new(Vec3::ZERO, Vec3::Z);
        let mut lane_rays = [placeholder; W];
        let mut sheared = [ShearedRay::placeholder(); W];
        let mut t_max = [0.0f32; W];
        let mut active = 0;
        for (i, (ray, t)) in rays.iter().enumerate().take(W) {
            if let Some(s) = ShearedRay::new(ray) {
                lane_rays[i] = *ray;
                sheared[i] = s;
                t_max[i] = *t;
                active |= 1 << i;
            }
        }
        let o: [[f32; W]; 3] = std::array::from_fn(|a| lane_rays.map(|r| r.o[a]));
        let inv_d: [[f32; W]; 3] = std::array::from_fn(|a| lane_rays.map(|r| r.d.recip()[a]));
        let parts = sheared.map(|s| s.parts());
        let k_is = |a: usize, k: usize| mask_of(std::array::from_fn(|i| parts[i].0[a] == k));
        let (k0, k1) = (k_is(0, 0), k_is(0, 1));
        let (k2, k3) = (k_is(1, 0), k_is(1, 1));
        let (k4, k5) = (k_is(2, 0), k_is(2, 1));
        Lanes {
            o: [load8(&o[0]), load8(&o[1]), load8(&o[2])],
            inv_d: [load8(&inv_d[0]), load8(&inv_d[1]), load8(&inv_d[2])],
            k_is0: [load8(&k0), load8(&k2), load8(&k4)],
            k_is1: [load8(&k1), load8(&k3), load8(&k5)],
            sx: load8(&parts.map(|p| p.1)),
            sy: load8(&parts.map(|p| p.2)),
            sz: load8(&parts.map(|p| p.3)),
            rays: lane_rays,
            t_max,
            active,
        }
    }

    /// The lanes whose ray enters the box `(lo, hi)` within `[0, limit]`
    /// (as `Scalar::test` for one slot, in lanes), and their entry
    /// distances.
    #[inline(always)]
    unsafe fn enter(&self, lo: [f32; 3], hi: [f32; 3], limit: __m256) -> (u32, __m256) {
        let scale = _mm256_set1_ps(FAR_SCALE);
        let mut t0 = _mm256_setzero_ps();
        let mut t1 = limit;
        for a in 0..3 {
            let (l, h) = (_mm256_set1_ps(lo[a]), _mm256_set1_ps(hi[a]));
            // The near plane is the max plane where the inverse direction
            // is negative (its sign bit set, -0's -inf too), as `SlabRay4`.
            let inv = self.inv_d[a];
            let pn = _mm256_blendv_ps(l, h, inv);
            let pf = _mm256_blendv_ps(h, l, inv);
            let near = _mm256_mul_ps(_mm256_sub_ps(pn, self.o[a]), inv);
            let far = _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(pf, self.o[a]), inv), scale);
            t0 = _mm256_max_ps(near, t0);
            t1 = _mm256_min_ps(far, t1);
        }
        let m = _mm256_movemask_ps(le(t0, t1)) as u32;
        (m, t0)
    }

    /// The lanes the watertight test of `tri` may accept with their
    /// limits `limit`: it rejects every other lane at its edge-function or
    /// range steps (see the module docs). Where there is one, what its
    /// last steps read goes to `*out` (which may be uninitialised).
    #[inline(always)]
    unsafe fn candidates(&self, tri: &Triangle, limit: __m256, out: *mut Found) -> u32 {
        let zero = _mm256_setzero_ps();
        // Translate, permute, shear: (x, y, z) per vertex.
        let mut x = [zero; 3];
        let mut y = [zero; 3];
        let mut z = [zero; 3];
        for (j, p) in tri.v.iter().enumerate() {
            let dx = _mm256_sub_ps(_mm256_set1_ps(p[0]), self.o[0]);
            let dy = _mm256_sub_ps(_mm256_set1_ps(p[1]), self.o[1]);
            let dz = _mm256_sub_ps(_mm256_set1_ps(p[2]), self.o[2]);
            let lx = pick(self.k_is0[0], self.k_is1[0], dx, dy, dz);
            let ly = pick(self.k_is0[1], self.k_is1[1], dx, dy, dz);
            let lz = pick(self.k_is0[2], self.k_is1[2], dx, dy, dz);
            z[j] = lz;
            x[j] = _mm256_fmadd_ps(self.sx, lz, lx);
            y[j] = _mm256_fmadd_ps(self.sy, lz, ly);
        }
        // Edge functions, as the scalar test.
        let (e, all_sure) = edges(&x, &y);
        let det = _mm256_add_ps(_mm256_add_ps(e[0], e[1]), e[2]);
        let zs = [
            _mm256_mul_ps(z[0], self.sz),
            _mm256_mul_ps(z[1], self.sz),
            _mm256_mul_ps(z[2], self.sz),
        ];
        let ts = _mm256_fmadd_ps(
            e[2],
            zs[2],
            _mm256_fmadd_ps(e[1], zs[1], _mm256_mul_ps(e[0], zs[0])),
        );
        let loose = _mm256_mul_ps(_mm256_mul_ps(limit, det), _mm256_set1_ps(LOOSEN));
        // Mixed signs, and a zero determinant; where the filter vouched
        // for every edge function (none 0 or NaN), sign bits that differ,
        // and a determinant that cannot be 0 (as the AVX-512 blocks).
        let mixed_or_flat = if all_sure {
            _mm256_or_ps(_mm256_xor_ps(e[0], e[1]), _mm256_xor_ps(e[1], e[2]))
        } else {
            let neg = _mm256_or_ps(_mm256_or_ps(lt(e[0], zero), lt(e[1], zero)), lt(e[2], zero));
            let pos = _mm256_or_ps(_mm256_or_ps(lt(zero, e[0]), lt(zero, e[1])), lt(zero, e[2]));
            _mm256_or_ps(
                _mm256_and_ps(neg, pos),
                _mm256_cmp_ps::<_CMP_EQ_OQ>(det, zero),
            )
        };
        let neg_det = _mm256_and_ps(lt(det, zero), _mm256_or_ps(le(zero, ts), lt(ts, loose)));
        let pos_det = _mm256_and_ps(lt(zero, det), _mm256_or_ps(le(ts, zero), lt(loose, ts)));
        let reject = _mm256_or_ps(mixed_or_flat, _mm256_or_ps(neg_det, pos_det));
        let candidates = !(_mm256_movemask_ps(reject) as u32) & ALL;
        if candidates == 0 {
            return 0;
        }
        // What the scalar test's last steps read (`Found`).
        _mm256_storeu_ps(addr_of_mut!((*out).ts).cast::<f32>(), ts);
        _mm256_storeu_ps(addr_of_mut!((*out).det).cast::<f32>(), det);
        for (i, e) in e.iter().enumerate() {
            _mm256_storeu_ps(addr_of_mut!((*out).e[i]).cast::<f32>(), *e);
        }
        let ahead = _mm256_and_ps(
            _mm256_and_ps(lt(zero, zs[0]), lt(zero, zs[1])),
            lt(zero, zs[2]),
        );
        let ahead = _mm256_movemask_ps(ahead) as u32;
        if candidates & !ahead != 0 {
            let bound = straddle_bound(&x, &y, &z, &zs, &e);
            _mm256_storeu_ps(addr_of_mut!((*out).bound).cast::<f32>(), bound);
        }
        (*out).ahead = ahead;
        candidates
    }
}

/// A node or leaf still to visit, with the lanes that entered its box.
#[derive(Clone, Copy)]
struct Entry {
    child: u32,
    count: u32,
    lanes: u32,
}

/// What a packet query keeps: closest or any hit.
trait Query {
    type Out: Copy;
    /// The limits the lanes' triangles are tested against.
    fn limit(&self) -> &[f32; W];
    /// The limits the lanes' boxes are culled at.
    fn cull(&self) -> &[f32; W];
    /// Lane `l` hits triangle `i` at `h` (within its limit); `true` when
    /// the lane has its answer.
    fn hit(&mut self, l: usize, h: TriHit, i: u32) -> bool;
    fn out(&self, lane: usize) -> Self::Out;
}

/// What [`Lanes::candidates`] computed for a triangle's candidate lanes.
type Found = Candidates<W>;

/// pbrt-v4's straddle bound in lanes: [`straddle_bound`](crate::geometry::triangle::straddle_bound)
/// from the lanes' sheared `x`, `y`, unscaled `z`, scaled `zs` and edge
/// functions `e`, with the scalar operations in the same order.
#[inline(always)]
unsafe fn straddle_bound(
    x: &[__m256; 3],
    y: &[__m256; 3],
    z: &[__m256; 3],
    zs: &[__m256; 3],
    e: &[__m256; 3],
) -> __m256 {
    // (Functions, not closures: a closure is compiled without the
    // caller's target features wherever it is not inlined.)
    let (mx, my, mzw, mzs, me) = (max3(x), max3(y), max3(z), max3(zs), max3(e));
    let c = _mm256_set1_ps;
    let (add, mul) = (_mm256_add_ps, _mm256_mul_ps);
    let delta_z = mul(c(gamma(3)), mzs);
    let delta_x = mul(c(gamma(5)), add(mx, mzw));
    let delta_y = mul(c(gamma(5)), add(my, mzw));
    let delta_e = mul(
        c(2.0),
        add(
            add(mul(mul(c(gamma(2)), mx), my), mul(delta_y, mx)),
            mul(delta_x, my),
        ),
    );
    mul(
        c(3.0),
        add(
            add(mul(mul(c(gamma(3)), me), mzs), mul(delta_e, mzs)),
            mul(delta_z, me),
        ),
    )
}

/// The largest magnitude of three lanes' values.
#[inline(always)]
unsafe fn max3(v: &[__m256; 3]) -> __m256 {
    _mm256_max_ps(_mm256_max_ps(abs(v[0]), abs(v[1])), abs(v[2]))
}

/// Tests `tri` (blob index `i`) for the lanes `m` of `q`; returns the
/// lanes that have their answer. The lanes that pass the test's first
/// steps finish one at a time ([`Candidates::finish`]; a triangle with no area is
/// never hit).
#[inline(always)]
unsafe fn leaf<Q: Query>(q: &mut Q, lanes: &Lanes, tri: &Triangle, i: u32, m: u32) -> u32 {
    let mut found = MaybeUninit::<Found>::uninit();
    let f = found.as_mut_ptr();
    let mut c = lanes.candidates(tri, load8(q.limit()), f) & m;
    if c == 0 {
        return 0;
    }
    let [p0, p1, p2] = tri.v.map(Vec3::from_array);
    if is_degenerate(p0, p1, p2) {
        return 0;
    }
    let mut done = 0;
    while c != 0 {
        let l = c.trailing_zeros() as usize;
        c &= c - 1;
        // Safety: `candidates` wrote lane `l` of every field `finish`
        // reads, its bit being set.
        let h = Found::finish(f, l, q.limit()[l]);
        if let Some(h) = h {
            done |= (q.hit(l, h, i) as u32) << l;
        }
    }
    done
}

struct Closest<'o> {
    order: &'o [formats::TriInfo],
    best: [Option<Hit>; W],
    /// Triangles are tested against `limit` (exactly `t_max` until the
    /// first hit), boxes against `cull`; as the single walk.
    limit: [f32; W],
    cull: [f32; W],
    t_max: [f32; W],
}

impl Query for Closest<'_> {
    type Out = Option<Hit>;

    fn limit(&self) -> &[f32; W] {
        &self.limit
    }

    fn cull(&self) -> &[f32; W] {
        &self.cull
    }

    #[inline(always)]
    fn hit(&mut self, l: usize, h: TriHit, i: u32) -> bool {
        if keep_closest(self.order, &mut self.best[l], h, i) {
            self.limit[l] = self.t_max[l].min(h.t * LOOSE);
            self.cull[l] = self.limit[l] * LOOSE;
        }
        false
    }

    fn out(&self, lane: usize) -> Option<Hit> {
        self.best[lane]
    }
}

struct Any {
    limit: [f32; W],
    cull: [f32; W],
    hit: u32,
}

impl Query for Any {
    type Out = bool;

    fn limit(&self) -> &[f32; W] {
        &self.limit
    }

    fn cull(&self) -> &[f32; W] {
        &self.cull
    }

    #[inline(always)]
    fn hit(&mut self, l: usize, _h: TriHit, _i: u32) -> bool {
        self.hit |= 1 << l;
        true
    }

    fn out(&self, lane: usize) -> bool {
        self.hit >> lane & 1 != 0
    }
}

/// Walks the packet through the tree; `false` if the stack overflowed
/// (the caller then answers each ray alone).
#[inline(always)]
unsafe fn walk<N: WideNode, Q: Query>(bvh: &Wide4Intersector<N>, lanes: &Lanes, q: &mut Q) -> bool {
    let none = Entry {
        child: 0,
        count: 0,
        lanes: 0,
    };
    let mut stack = [none; STACK];
    let mut sp = 0;
    let mut cur = Entry {
        lanes: lanes.active,
        ..none
    };
    // Lanes with their answer (any hit).
    let mut done = 0u32;
    loop {
        if cur.count > 0 {
            let first = cur.child as usize;
            let tris = &bvh.triangles[first..first + cur.count as usize];
            for (i, tri) in (first as u32..).zip(tris) {
                done |= leaf(q, lanes, tri, i, cur.lanes & !done);
                if done & cur.lanes == cur.lanes {
                    break;
                }
            }
            if done == lanes.active {
                return true;
            }
        } else {
            let node = &bvh.nodes[cur.child as usize];
            let cull = load8(q.cull());
            let mut hits = [(0.0f32, none); 8];
            let mut n = 0;
            let mut used = node.used();
            let planes = node.planes();
            while used != 0 {
                let s = used.trailing_zeros() as usize;
                used &= used - 1;
                let lo = [planes[0][s], planes[1][s], planes[2][s]];
                let hi = [planes[3][s], planes[4][s], planes[5][s]];
                let (m, t0) = lanes.enter(lo, hi, cull);
                let m = m & cur.lanes & !done;
                if m == 0 {
                    continue;
                }
                let mut t = [0.0f32; W];
                _mm256_storeu_ps(t.as_mut_ptr(), t0);
                let e = (
                    t[m.trailing_zeros() as usize],
                    Entry {
                        child: node.child(s),
                        count: node.count(s),
                        lanes: m,
                    },
                );
                // Near to far by the first lane's entry distance.
                let mut j = n;
                while j > 0 && hits[j - 1].0 > e.0 {
                    hits[j] = hits[j - 1];
                    j -= 1;
                }
                hits[j] = e;
                n += 1;
            }
            if n > 0 {
                if sp + n - 1 > STACK {
                    return false;
                }
                for &(_, e) in hits[1..n].iter().rev() {
                    stack[sp] = e;
                    sp += 1;
                }
                cur = hits[0].1;
                continue;
            }
        }
        loop {
            if sp == 0 {
                return true;
            }
            sp -= 1;
            cur = stack[sp];
            cur.lanes &= !done;
            if cur.lanes != 0 {
                break;
            }
        }
    }
}

/// Closest hits of `rays` in packets of eight; `single` answers a ray
/// alone (after a stack overflow).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn closest_hits<N: WideNode>(
    bvh: &Wide4Intersector<N>,
    rays: &[(Ray, f32)],
    out: &mut [Option<Hit>],
    single: impl Fn(&Ray, f32) -> Option<Hit>,
) {
    for (rays, out) in rays.chunks(W).zip(out.chunks_mut(W)) {
        let lanes = Lanes::new(rays);
        let mut q = Closest {
            order: bvh.order,
            best: [None; W],
            limit: lanes.t_max,
            cull: lanes.t_max.map(|t| t * LOOSE),
            t_max: lanes.t_max,
        };
        let whole = bvh.nodes.is_empty() || lanes.active == 0 || walk(bvh, &lanes, &mut q);
        for (l, o) in out.iter_mut().enumerate() {
            *o = if whole {
                q.out(l)
            } else if lanes.active >> l & 1 != 0 {
                single(&lanes.rays[l], lanes.t_max[l])
            } else {
                None
            };
        }
    }
}

/// Any hits of `rays` in packets of eight; `single` answers a ray alone.
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn any_hits<N: WideNode>(
    bvh: &Wide4Intersector<N>,
    rays: &[(Ray, f32)],
    out: &mut [bool],
    single: impl Fn(&Ray, f32) -> bool,
) {
    for (rays, out) in rays.chunks(W).zip(out.chunks_mut(W)) {
        let lanes = Lanes::new(rays);
        let mut q = Any {
            limit: lanes.t_max,
            cull: lanes.t_max.map(|t| t * LOOSE),
            hit: 0,
        };
        let whole = bvh.nodes.is_empty() || lanes.active == 0 || walk(bvh, &lanes, &mut q);
        for (l, o) in out.iter_mut().enumerate() {
            *o = if whole {
                q.out(l)
            } else if lanes.active >> l & 1 != 0 {
                single(&lanes.rays[l], lanes.t_max[l])
            } else {
                false
            };
        }
    }
}
