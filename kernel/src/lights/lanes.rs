//! Area-light samples of diffuse surfaces finished eight at a time, one
//! per AVX2 lane (SIMD across the light samples of a wavefront round).
//!
//! A variant whose materials are one diffuse lobe evaluates every light
//! sample the same way, so the part of [`super::sample`] and
//! [`super::direct_samples_v`] after the point on the light is chosen (the
//! point and its error bound, the direction and distance, the densities,
//! the incident term, the shadow ray with both ends offset, the BSDF
//! value, the MIS weight and the contribution) runs in lanes over all the
//! round's area-light samples. The choice of triangle stays per sample
//! ([`Pending::queue`], scalar: a CDF search, in the order the samples are
//! drawn); the choice between solid angle and area runs in `f64` lanes
//! (`choose`), and the point is then drawn one sample at a time (the
//! spherical construction for the few close emitters, by area for the
//! rest).
//!
//! Every lane does the scalar code's operations in the same order (`f32`
//! and `f64` lane arithmetic is IEEE like the scalar one; the one-ulp
//! steps of the offsets are integer arithmetic on the bits), so the
//! results are the same bit for bit: `render` tests compare the images.

use super::{EmitterGeom, Lights, SHADOW_EPSILON};
use crate::geometry::flat::{shear8, LaneRay};
use crate::geometry::{gamma, Ray};
use crate::sampling::{spherical_range_tans, SphericalTriangle, MIN_SPHERICAL_SAMPLE_AREA};
use crate::simd8::*;
use formats::Blob;
use formats::Light;
use glam::DVec3;
use glam::Vec3;
use std::arch::x86_64::*;
use std::f32::consts::FRAC_1_PI;

/// Area-light samples whose triangle is chosen, waiting for [`finish`]
/// to pick the point on it and the rest: eight to a chunk, stored lane by
/// lane so that `finish` loads each quantity of eight samples at once
/// (and `Pending::queue_lanes` stores eight, across two chunks where
/// they straddle).
#[derive(Clone, Debug, Default)]
pub struct Pending {
    chunks: Vec<Chunk>,
    len: usize,
}

/// Eight pending samples, one per lane (in the last chunk, lanes past the
/// queue's end hold zeros or an earlier round's values: they are computed
/// and never written out).
#[derive(Clone, Copy, Debug, Default)]
struct Chunk {
    /// The shadow entry each fills (`rays[slot]`, `contrib[slot]`).
    slot: [u32; W],
    /// The surface point, its error bound, its geometric normal on the
    /// arriving side, and its diffuse lobe.
    p: [[f32; W]; 3],
    p_err: [[f32; W]; 3],
    ng: [[f32; W]; 3],
    albedo: [[f32; W]; 3],
    n: [[f32; W]; 3],
    /// The chosen triangle: its probability, its index in
    /// `Lights::emitters`, and the two numbers that pick the point on it
    /// ([`choose`]).
    p_tri: [f32; W],
    emitter: [u32; W],
    u: [[f32; W]; 2],
    /// All ones where the contribution is weighted against BSDF sampling.
    mis: [f32; W],
}

/// A chunk's emitter triangles, one per lane, gathered from
/// [`EmitterColumns`] by the chunk's `emitter` indices when it is
/// finished (into one buffer reused chunk after chunk, which stays in the
/// L1 cache): the triangle, its front normal and area, its light's
/// radiance, attenuation and area, and what the choice between solid
/// angle and area reads of it (`TriangleSetup` and the cross product of
/// its edges).
#[derive(Clone, Copy, Debug, Default)]
struct Emitters {
    v: [[[f32; W]; 3]; 3],
    n_light: [[f32; W]; 3],
    area: [f64; W],
    radiance: [[f32; W]; 3],
    att: [[f32; W]; 3],
    light_area: [f32; W],
    centroid: [[f64; W]; 3],
    max_edge2: [f64; W],
    cross: [[f64; W]; 3],
}

/// The emitter triangles as the lanes read them, one column per
/// quantity, indexed by emitter (`Lights::emitters`): the triangle, its
/// front normal, area, centroid, longest squared edge and edge cross
/// product, and its light's radiance, attenuation and area. A chunk's
/// lanes gather them by index (`EmitterColumns::gather`): one gather
/// for eight samples where queueing copied these thirty numbers per
/// sample (the gathers took 3% off the Cornell box's render).
#[derive(Clone, Debug, Default)]
pub struct EmitterColumns {
    v: [[Vec<f32>; 3]; 3],
    n: [Vec<f32>; 3],
    radiance: [Vec<f32>; 3],
    att: [Vec<f32>; 3],
    light_area: Vec<f32>,
    area: Vec<f64>,
    centroid: [Vec<f64>; 3],
    max_edge2: Vec<f64>,
    cross: [Vec<f64>; 3],
    /// What [`Pending::queue_lanes`] reads: the light's CDF up to the
    /// triangle (`EmitterTri::cdf`), the largest coordinate magnitude
    /// (`EmitterGeom::reach`), and all ones where the triangle can be
    /// sampled at all (positive area, a normal).
    cdf: Vec<f32>,
    reach: Vec<f32>,
    usable: Vec<f32>,
    /// Eight emitters at most: `gather` permutes registers instead.
    small: bool,
}

impl EmitterColumns {
    pub(super) fn new(blob: &Blob, emitters: &[EmitterGeom]) -> EmitterColumns {
        let mut c = EmitterColumns::default();
        let n = emitters.len();
        // The light of each emitter triangle (the area lights' ranges,
        // disjoint: `Blob::parse` checks that each triangle of a light's
        // range is that light's).
        let mut light = vec![None; n];
        for l in &blob.manifest.lights {
            if let &Light::Area { first, count, .. } = l {
                let range = first as usize..(first as usize).saturating_add(count as usize);
                for e in light.get_mut(range).into_iter().flatten() {
                    *e = Some(l);
                }
            }
        }
        for (g, l) in emitters.iter().zip(light) {
            let (radiance, att, light_area) = match l {
                Some(&Light::Area {
                    radiance,
                    attenuation,
                    area,
                    ..
                }) => (radiance, attenuation, area),
                _ => ([0.0; 3], [0.0; 3], 0.0),
            };
            for a in 0..3 {
                for j in 0..3 {
                    c.v[j][a].push(g.v[j][a]);
                }
                c.n[a].push(g.n[a]);
                c.radiance[a].push(radiance[a]);
                c.att[a].push(att[a]);
                c.centroid[a].push(g.setup.centroid[a]);
                c.cross[a].push(g.cross[a]);
            }
            c.light_area.push(light_area);
            c.area.push(g.area);
            c.max_edge2.push(g.setup.max_edge2);
            c.reach.push(g.reach);
            // pick_emitter's refusals that depend on the triangle alone.
            let usable = !(g.area <= 0.0 || g.n == Vec3::ZERO);
            c.usable.push(if usable { ONES } else { 0.0 });
        }
        c.cdf = blob.emitter_tris.iter().map(|e| e.cdf).collect();
        // Padding: `pick` loads eight entries from any light's first, and
        // `permute` eight from the first.
        let cols = (c.v.iter_mut().flatten().chain(&mut c.n))
            .chain(c.radiance.iter_mut().chain(&mut c.att))
            .chain([&mut c.reach, &mut c.usable, &mut c.cdf, &mut c.light_area]);
        for col in cols {
            col.resize(n + W, 0.0);
        }
        let cols64 =
            (c.centroid.iter_mut().chain(&mut c.cross)).chain([&mut c.area, &mut c.max_edge2]);
        for col in cols64 {
            col.resize(n + W, 0.0);
        }
        c.small = n <= W;
        c
    }

    /// Fills the emitter fields of `ch`'s first `lanes` lanes from their
    /// `emitter` indices (the other lanes get zeros, or emitter 0's
    /// fields).
    ///
    /// # Safety
    /// The CPU must support AVX2; the first `lanes` indices of `ch` must
    /// be in bounds (`queue` checks them).
    #[target_feature(enable = "avx2")]
    unsafe fn gather(&self, ch: &Chunk, lanes: usize, em: &mut Emitters) {
        let on: [i32; W] = std::array::from_fn(|i| if i < lanes { -1 } else { 0 });
        let on = _mm256_loadu_si256(on.as_ptr().cast());
        let idx = _mm256_and_si256(_mm256_loadu_si256(ch.emitter.as_ptr().cast()), on);
        if self.small {
            return self.permute(idx, em);
        }
        let g32 = |col: &[f32], out: &mut [f32; W]| {
            let v = _mm256_mask_i32gather_ps::<4>(
                _mm256_setzero_ps(),
                col.as_ptr(),
                idx,
                _mm256_castsi256_ps(on),
            );
            _mm256_storeu_ps(out.as_mut_ptr(), v);
        };
        let (idx_lo, idx_hi) = (
            _mm256_castsi256_si128(idx),
            _mm256_extracti128_si256::<1>(idx),
        );
        let (on_lo, on_hi) = (
            _mm256_cvtepi32_epi64(_mm256_castsi256_si128(on)),
            _mm256_cvtepi32_epi64(_mm256_extracti128_si256::<1>(on)),
        );
        let g64 = |col: &[f64], out: &mut [f64; W]| {
            let zero = _mm256_setzero_pd();
            let lo = _mm256_mask_i32gather_pd::<8>(
                zero,
                col.as_ptr(),
                idx_lo,
                _mm256_castsi256_pd(on_lo),
            );
            let hi = _mm256_mask_i32gather_pd::<8>(
                zero,
                col.as_ptr(),
                idx_hi,
                _mm256_castsi256_pd(on_hi),
            );
            _mm256_storeu_pd(out.as_mut_ptr(), lo);
            _mm256_storeu_pd(out.as_mut_ptr().add(4), hi);
        };
        for a in 0..3 {
            for j in 0..3 {
                g32(&self.v[j][a], &mut em.v[j][a]);
            }
            g32(&self.n[a], &mut em.n_light[a]);
            g32(&self.radiance[a], &mut em.radiance[a]);
            g32(&self.att[a], &mut em.att[a]);
            g64(&self.centroid[a], &mut em.centroid[a]);
            g64(&self.cross[a], &mut em.cross[a]);
        }
        g32(&self.light_area, &mut em.light_area);
        g64(&self.area, &mut em.area);
        g64(&self.max_edge2, &mut em.max_edge2);
    }

    /// [`EmitterColumns::gather`] where there are eight emitters at most:
    /// each `f32` column is one register, permuted by the indices `idx`;
    /// each `f64` column two, permuted by index pairs and blended.
    #[target_feature(enable = "avx2")]
    unsafe fn permute(&self, idx: __m256i, em: &mut Emitters) {
        for a in 0..3 {
            for j in 0..3 {
                permute32(&self.v[j][a], idx, &mut em.v[j][a]);
            }
            permute32(&self.n[a], idx, &mut em.n_light[a]);
            permute32(&self.radiance[a], idx, &mut em.radiance[a]);
            permute32(&self.att[a], idx, &mut em.att[a]);
        }
        permute32(&self.light_area, idx, &mut em.light_area);
        // Lanes 4 h .. 4 h + 4: the two halves of each f64 at 2 (e & 3)
        // and 2 (e & 3) + 1 of the register for e < 4 or e >= 4.
        let halves = [
            _mm256_castsi256_si128(idx),
            _mm256_extracti128_si256::<1>(idx),
        ];
        let pairs = [pair_index(halves[0]), pair_index(halves[1])];
        for a in 0..3 {
            permute64(&self.centroid[a], &pairs, &mut em.centroid[a]);
            permute64(&self.cross[a], &pairs, &mut em.cross[a]);
        }
        permute64(&self.area, &pairs, &mut em.area);
        permute64(&self.max_edge2, &pairs, &mut em.max_edge2);
    }
}

/// `col[e]` per lane from two registers (`col` has eight entries at
/// least), by the [`pair_index`] of each half of the lanes.
#[inline(always)]
unsafe fn permute64(col: &[f64], pairs: &[(__m256i, __m256d); 2], out: &mut [f64; W]) {
    debug_assert!(col.len() >= W);
    let lo = _mm256_castpd_ps(_mm256_loadu_pd(col.as_ptr()));
    let hi = _mm256_castpd_ps(_mm256_loadu_pd(col.as_ptr().add(4)));
    for (h, &(pair, upper)) in pairs.iter().enumerate() {
        let a = _mm256_castps_pd(_mm256_permutevar8x32_ps(lo, pair));
        let b = _mm256_castps_pd(_mm256_permutevar8x32_ps(hi, pair));
        _mm256_storeu_pd(out.as_mut_ptr().add(4 * h), _mm256_blendv_pd(a, b, upper));
    }
}

/// For four emitter indices `e` below 8, the `f32` lanes `2 (e & 3)` and
/// `2 (e & 3) + 1` (an `f64` of a four-entry register) and the lanes
/// whose `e` is in the upper register.
#[inline(always)]
unsafe fn pair_index(e: __m128i) -> (__m256i, __m256d) {
    let e = _mm256_cvtepi32_epi64(e);
    let low = _mm256_slli_epi64::<1>(_mm256_and_si256(e, _mm256_set1_epi64x(3)));
    let high = _mm256_slli_epi64::<32>(_mm256_add_epi64(low, _mm256_set1_epi64x(1)));
    let upper = _mm256_cmpgt_epi64(e, _mm256_set1_epi64x(3));
    (_mm256_or_si256(low, high), _mm256_castsi256_pd(upper))
}

/// `col[idx]` per lane into `out`, from one register ([`pick`] from the
/// column's start; `col` has eight entries at least).
#[inline(always)]
unsafe fn permute32(col: &[f32], idx: __m256i, out: &mut [f32; W]) {
    _mm256_storeu_ps(out.as_mut_ptr(), pick(col, 0, true, idx));
}

/// The points [`choose`] picks on a chunk's triangles: barycentrics, the
/// solid angle drawn in (NaN when drawn by area), all ones where drawn by
/// solid angle, and the lanes that have a point (bit `i`).
struct Chosen {
    bary: [[f32; W]; 3],
    omega: [f64; W],
    sph: [f32; W],
    /// Whether any lane's point was drawn by solid angle (else the
    /// densities by solid angle, which only those lanes keep, are not
    /// computed).
    any_sph: bool,
    alive: u32,
}

/// A shading point as its light samples need it: the point, its error
/// bound and geometric normal (arriving side), and its one diffuse lobe.
#[derive(Clone, Copy, Debug)]
pub struct At {
    pub p: Vec3,
    pub p_err: Vec3,
    pub ng: Vec3,
    pub albedo: Vec3,
    pub n: Vec3,
    /// Whether contributions are weighted against BSDF sampling (MIS).
    pub mis: bool,
}

/// Eight shading points as [`Pending::queue_lanes`] takes them, lane by
/// lane ([`At`]'s fields; `mis` all ones where weighted).
#[derive(Clone, Copy)]
pub(crate) struct AtLanes {
    pub(crate) p: V3,
    pub(crate) p_err: V3,
    pub(crate) ng: V3,
    pub(crate) albedo: V3,
    pub(crate) n: V3,
    pub(crate) mis: __m256,
}

/// `col[first + k]` for each lane's `k` (in bounds: `queue_lanes` checks
/// the light's range; the columns have `W` entries of padding): by a
/// permutation of `col[first .. first + W]` where the light is `small`
/// (eight triangles at most), else by a gather.
#[inline(always)]
unsafe fn pick(col: &[f32], first: usize, small: bool, k: __m256i) -> __m256 {
    debug_assert!(first + W <= col.len());
    let base = col.as_ptr().add(first);
    if small {
        _mm256_permutevar8x32_ps(_mm256_loadu_ps(base), k)
    } else {
        _mm256_i32gather_ps::<4>(base, k)
    }
}

/// The stores of [`Pending::queue_lanes`]: a quantity's eight lanes
/// permuted by `perm` (compacted, then turned to start at the first free
/// lane), stored in the lanes `here` of the chunk and, if they `spill`
/// over its end, the lanes `there` of the next.
struct Put {
    perm: __m256i,
    here: __m256i,
    there: __m256i,
    spill: bool,
}

impl Put {
    #[inline(always)]
    unsafe fn f32(&self, a: &mut [f32; W], b: &mut [f32; W], v: __m256) {
        let v = _mm256_permutevar8x32_ps(v, self.perm);
        _mm256_maskstore_ps(a.as_mut_ptr(), self.here, v);
        if self.spill {
            _mm256_maskstore_ps(b.as_mut_ptr(), self.there, v);
        }
    }

    #[inline(always)]
    unsafe fn u32(&self, a: &mut [u32; W], b: &mut [u32; W], v: __m256i) {
        let v = _mm256_permutevar8x32_epi32(v, self.perm);
        _mm256_maskstore_epi32(a.as_mut_ptr().cast(), self.here, v);
        if self.spill {
            _mm256_maskstore_epi32(b.as_mut_ptr().cast(), self.there, v);
        }
    }

    /// Lane values already in place: `v` in this chunk, `v + next` in
    /// the next.
    #[inline(always)]
    unsafe fn u32_unpermuted(&self, a: &mut [u32; W], b: &mut [u32; W], v: __m256i, next: __m256i) {
        _mm256_maskstore_epi32(a.as_mut_ptr().cast(), self.here, v);
        if self.spill {
            _mm256_maskstore_epi32(b.as_mut_ptr().cast(), self.there, _mm256_add_epi32(v, next));
        }
    }
}

/// For each mask of eight lanes, the lanes set in it in order (then
/// zeros): the permutation that packs the lanes a mask keeps.
static COMPACT: [[u32; W]; 256] = {
    let mut t = [[0u32; W]; 256];
    let mut m = 0;
    while m < 256 {
        let (mut i, mut k) = (0, 0);
        while i < W {
            if m >> i & 1 != 0 {
                t[m][k] = i as u32;
                k += 1;
            }
            i += 1;
        }
        m += 1;
    }
    t
};

impl Pending {
    /// Empties the queue, keeping its chunks for reuse (lanes past `len`
    /// are never read).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Makes room for eight more samples (a chunk past the one `len` is
    /// in, as the lane stores need).
    #[inline(always)]
    fn room(&mut self) {
        while self.chunks.len() < self.len / W + 2 {
            self.chunks.push(Chunk::default());
        }
    }

    /// The first half of an area-light sample of light `li` at `at` with
    /// numbers `u`, as [`super::sample`] does it: the triangle by the CDF
    /// (`pick_emitter`; the point on it is drawn in [`finish`]); queued for
    /// entry `slot`. `false` (nothing queued) where the scalar code gives
    /// no sample whatever the point; a sample whose point cannot be drawn
    /// is queued and left dead by [`finish`].
    #[inline(always)]
    pub fn queue(&mut self, lights: &Lights, li: usize, at: &At, u: [f32; 3], slot: u32) -> bool {
        let Some(&Light::Area { first, count, .. }) = lights.blob.manifest.lights.get(li) else {
            return false;
        };
        // Nothing to queue where the sample gives nothing whatever its
        // point (the scalar code's `None`; an unlit triangle would be left
        // dead by `finish`).
        let Some((e, p_tri)) = super::pick_emitter(lights, first, count, u[0], at.p, at.ng) else {
            return false;
        };
        let (chunk, lane) = (self.len / W, self.len % W);
        if chunk == self.chunks.len() {
            self.chunks.push(Chunk::default());
        }
        self.len += 1;
        let c = &mut self.chunks[chunk];
        c.slot[lane] = slot;
        for a in 0..3 {
            c.p[a][lane] = at.p[a];
            c.p_err[a][lane] = at.p_err[a];
            c.ng[a][lane] = at.ng[a];
            c.albedo[a][lane] = at.albedo[a];
            c.n[a][lane] = at.n[a];
        }
        c.emitter[lane] = e as u32;
        c.u[0][lane] = u[1];
        c.u[1][lane] = u[2];
        c.p_tri[lane] = p_tri;
        c.mis[lane] = if at.mis { ONES } else { 0.0 };
        true
    }

    /// [`Pending::queue`] for eight shading points at once, the lanes of
    /// `on`: each lane's triangle of light `li` by the CDF (a binary
    /// search in lanes, the scalar one's steps), the same refusals, and
    /// the samples kept stored in lane order with shadow entries `slot`,
    /// `slot + 1`, ... Returns the lanes kept (bit `i`).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn queue_lanes(
        &mut self,
        lights: &Lights,
        li: usize,
        at: &AtLanes,
        u: [__m256; 3],
        on: u32,
        slot: u32,
    ) -> u32 {
        let Some(&Light::Area { first, count, .. }) = lights.blob.manifest.lights.get(li) else {
            return 0;
        };
        let cols = &lights.columns;
        let end = (first as usize).checked_add(count as usize);
        if count == 0
            || end.is_none_or(|end| end > lights.emitters.len())
            || end > Some(i32::MAX as usize)
        {
            return 0;
        }
        // sample_cdf: the first entry above u, and its probability. A
        // light of eight triangles at most has each column in one register
        // (`pick` permutes it); larger ones are gathered.
        let (first, small) = (first as usize, count as usize <= W);
        let cdf = &cols.cdf;
        let one = _mm256_set1_epi32(1);
        let (mut lo, mut hi) = (_mm256_setzero_si256(), _mm256_set1_epi32(count as i32 - 1));
        loop {
            let active = _mm256_cmpgt_epi32(hi, lo);
            if _mm256_movemask_epi8(active) == 0 {
                break;
            }
            // In range on every lane (lo <= mid <= hi).
            let mid = _mm256_add_epi32(lo, _mm256_srli_epi32::<1>(_mm256_sub_epi32(hi, lo)));
            let c = pick(cdf, first, small, mid);
            let left = _mm256_castps_si256(lt(u[0], c));
            hi = _mm256_blendv_epi8(hi, mid, _mm256_and_si256(active, left));
            lo = _mm256_blendv_epi8(
                lo,
                _mm256_add_epi32(mid, one),
                _mm256_andnot_si256(left, active),
            );
        }
        let at_lo = pick(cdf, first, small, lo);
        let after_first = _mm256_cmpgt_epi32(lo, _mm256_setzero_si256());
        let before = _mm256_max_epi32(_mm256_sub_epi32(lo, one), _mm256_setzero_si256());
        let prev = _mm256_and_ps(
            pick(cdf, first, small, before),
            _mm256_castsi256_ps(after_first),
        );
        let p_tri = _mm256_sub_ps(at_lo, prev);
        let e = _mm256_add_epi32(lo, _mm256_set1_epi32(first as i32));
        // The refusals: no probability, a triangle that cannot be
        // sampled, and EmitterGeom::unlit (operation for operation).
        let zero = _mm256_setzero_ps();
        let v0 = V3 {
            x: pick(&cols.v[0][0], first, small, lo),
            y: pick(&cols.v[0][1], first, small, lo),
            z: pick(&cols.v[0][2], first, small, lo),
        };
        let v1 = V3 {
            x: pick(&cols.v[1][0], first, small, lo),
            y: pick(&cols.v[1][1], first, small, lo),
            z: pick(&cols.v[1][2], first, small, lo),
        };
        let v2 = V3 {
            x: pick(&cols.v[2][0], first, small, lo),
            y: pick(&cols.v[2][1], first, small, lo),
            z: pick(&cols.v[2][2], first, small, lo),
        };
        let n = V3 {
            x: pick(&cols.n[0], first, small, lo),
            y: pick(&cols.n[1], first, small, lo),
            z: pick(&cols.n[2], first, small, lo),
        };
        let pa = at.p.abs();
        let scale = _mm256_add_ps(
            _mm256_max_ps(_mm256_max_ps(pa.x, pa.y), pa.z),
            pick(&cols.reach, first, small, lo),
        );
        let tol = _mm256_mul_ps(_mm256_set1_ps(1e-5), scale);
        let neg_tol = _mm256_xor_ps(tol, _mm256_set1_ps(-0.0));
        let behind_light = lt(n.dot(at.p.sub(v0)), neg_tol);
        let away0 = lt(at.ng.dot(v0.sub(at.p)), neg_tol);
        let away1 = lt(at.ng.dot(v1.sub(at.p)), neg_tol);
        let away2 = lt(at.ng.dot(v2.sub(at.p)), neg_tol);
        let unlit = and(
            or(behind_light, and(and(away0, away1), away2)),
            gt(tol, zero),
        );
        let keep = and(
            and(not(le(p_tri, zero)), pick(&cols.usable, first, small, lo)),
            not(unlit),
        );
        let keep = _mm256_movemask_ps(keep) as u32 & on;
        // The kept lanes, in order, at `len`: lanes `o ..` of its chunk
        // and, past the chunk's end, the first lanes of the next.
        self.room();
        let (c, o) = (self.len / W, self.len % W);
        let kept = keep.count_ones() as usize;
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let compact = _mm256_loadu_si256(COMPACT[keep as usize].as_ptr().cast());
        let from = _mm256_and_si256(
            _mm256_sub_epi32(iota, _mm256_set1_epi32(o as i32)),
            _mm256_set1_epi32(W as i32 - 1),
        );
        let perm = _mm256_permutevar8x32_epi32(compact, from);
        let end = _mm256_set1_epi32((o + kept) as i32);
        let here = _mm256_andnot_si256(
            _mm256_cmpgt_epi32(_mm256_set1_epi32(o as i32), iota),
            _mm256_cmpgt_epi32(end, iota),
        );
        let spill = o + kept > W;
        let there = _mm256_cmpgt_epi32(_mm256_sub_epi32(end, _mm256_set1_epi32(W as i32)), iota);
        let (a, b) = self.chunks.split_at_mut(c + 1);
        let (a, b) = (&mut a[c], &mut b[0]);
        let put = Put {
            perm,
            here,
            there,
            spill,
        };
        for (fa, fb, v) in [
            (&mut a.p, &mut b.p, at.p),
            (&mut a.p_err, &mut b.p_err, at.p_err),
            (&mut a.ng, &mut b.ng, at.ng),
            (&mut a.albedo, &mut b.albedo, at.albedo),
            (&mut a.n, &mut b.n, at.n),
        ] {
            put.f32(&mut fa[0], &mut fb[0], v.x);
            put.f32(&mut fa[1], &mut fb[1], v.y);
            put.f32(&mut fa[2], &mut fb[2], v.z);
        }
        put.f32(&mut a.u[0], &mut b.u[0], u[1]);
        put.f32(&mut a.u[1], &mut b.u[1], u[2]);
        put.f32(&mut a.p_tri, &mut b.p_tri, p_tri);
        put.f32(&mut a.mis, &mut b.mis, at.mis);
        put.u32(&mut a.emitter, &mut b.emitter, e);
        let slots = _mm256_add_epi32(
            _mm256_sub_epi32(iota, _mm256_set1_epi32(o as i32)),
            _mm256_set1_epi32(slot as i32),
        );
        // Lane `t` of the next chunk is sample `W - o + t` of the eight.
        put.u32_unpermuted(&mut a.slot, &mut b.slot, slots, _mm256_set1_epi32(W as i32));
        self.len += kept;
        keep
    }
}

/// Finishes `pending`: for each sample, the shadow ray and contribution
/// go to `rays[slot]` and `contrib[slot]` with `live[slot]` set when the
/// scalar code would have queued them, else `live[slot]` is cleared.
/// Returns the samples dropped for a non-finite contribution (the scalar
/// code's `guarded`).
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub unsafe fn finish(
    pending: &mut Pending,
    lights: &Lights,
    rays: &mut [(Ray, f32)],
    contrib: &mut [Vec3],
    live: &mut [bool],
    prepared: Option<&mut Vec<Option<LaneRay>>>,
) -> u64 {
    let mut prepared = prepared;
    if let Some(p) = prepared.as_deref_mut() {
        p.clear();
        p.resize(rays.len(), None);
    }
    let mut guarded = 0;
    let mut em = Emitters::default();
    for (k, chunk) in pending
        .chunks
        .iter()
        .enumerate()
        .take(pending.len.div_ceil(W))
    {
        let lanes = (pending.len - k * W).min(W);
        lights.columns.gather(chunk, lanes, &mut em);
        let chosen = choose(chunk, &em, lanes, lights);
        let out = Out {
            rays: &mut *rays,
            contrib: &mut *contrib,
            live: &mut *live,
            prepared: prepared.as_deref_mut().map(|p| &mut p[..]),
        };
        guarded += finish_chunk(chunk, &em, &chosen, lanes, out);
    }
    guarded
}

/// The point on each lane's triangle, as the scalar code picks it
/// ([`super::sample`]): by solid angle where
/// [`SphericalTriangle::for_sampling_from`] says so, else by area. That
/// decision (the small-triangle estimate, then the range test on
/// Van Oosterom and Strackee's numerator and denominator) runs in `f64`
/// lanes with the scalar operations in the same order; the few triangles
/// it sends to solid angle are built and sampled one at a time, the others
/// sampled by area.
#[target_feature(enable = "avx2")]
unsafe fn choose(ch: &Chunk, em: &Emitters, lanes: usize, lights: &Lights) -> Chosen {
    let mut spherical = 0u32;
    for h in 0..2 {
        spherical |= (solid_angle_half(ch, em, h) as u32) << (4 * h);
    }
    let mut c = Chosen {
        bary: [[0.0; W]; 3],
        omega: [f64::NAN; W],
        sph: [0.0; W],
        any_sph: false,
        alive: (1u32 << lanes) - 1,
    };
    // By area, every lane: sample_uniform_triangle in lanes, its branch a
    // blend.
    let (u0, u1) = (load8(&ch.u[0]), load8(&ch.u[1]));
    // `u / 2` as `u * 0.5`: the same correctly rounded value of u/2.
    let half = _mm256_set1_ps(0.5);
    let first = lt(u0, u1);
    let h0 = _mm256_mul_ps(u0, half);
    let h1 = _mm256_mul_ps(u1, half);
    let b0 = _mm256_blendv_ps(_mm256_sub_ps(u0, h1), h0, first);
    let b1 = _mm256_blendv_ps(h1, _mm256_sub_ps(u1, h0), first);
    let b2 = _mm256_sub_ps(_mm256_sub_ps(_mm256_set1_ps(1.0), b0), b1);
    for (lane, b) in c.bary.iter_mut().zip([b0, b1, b2]) {
        _mm256_storeu_ps(lane.as_mut_ptr(), b);
    }
    // By solid angle, the few lanes `solid_angle_half` picked, one at a
    // time (a lane whose spherical triangle has no area keeps its point
    // by area; one whose sample fails has none).
    let mut m = spherical & c.alive;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        let g = &lights.emitters[ch.emitter[i] as usize];
        let p = DVec3::new(ch.p[0][i] as f64, ch.p[1][i] as f64, ch.p[2][i] as f64);
        let s = SphericalTriangle::new(g.dv, p);
        if s.omega <= 0.0 || s.omega.is_nan() {
            continue;
        }
        match s.sample([ch.u[0][i], ch.u[1][i]]) {
            Some(b) => {
                c.omega[i] = s.omega;
                c.sph[i] = ONES;
                c.any_sph = true;
                for (lane, b) in c.bary.iter_mut().zip(b) {
                    lane[i] = b;
                }
            }
            None => c.alive &= !(1 << i),
        }
    }
    c
}

/// Lanes `4 h .. 4 h + 4`: where [`SphericalTriangle::for_sampling_from`]
/// gets as far as building the spherical triangle (bit `i` for lane
/// `4 h + i`), with its operations in the same order.
#[inline(always)]
unsafe fn solid_angle_half(ch: &Chunk, em: &Emitters, h: usize) -> i32 {
    let ld = |a: &[f64; W]| _mm256_loadu_pd(a.as_ptr().add(4 * h));
    let ldf = |a: &[f32; W]| _mm256_cvtps_pd(_mm_loadu_ps(a.as_ptr().add(4 * h)));
    let (add, sub, mul) = (
        |a, b| _mm256_add_pd(a, b),
        |a, b| _mm256_sub_pd(a, b),
        |a, b| _mm256_mul_pd(a, b),
    );
    let dot = |a: [__m256d; 3], b: [__m256d; 3]| {
        add(add(mul(a[0], b[0]), mul(a[1], b[1])), mul(a[2], b[2]))
    };
    let abs = |v| _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
    let p = [ldf(&ch.p[0]), ldf(&ch.p[1]), ldf(&ch.p[2])];
    let centroid = [
        ld(&em.centroid[0]),
        ld(&em.centroid[1]),
        ld(&em.centroid[2]),
    ];
    let cross = [ld(&em.cross[0]), ld(&em.cross[1]), ld(&em.cross[2])];
    let to = [0, 1, 2].map(|a| sub(centroid[a], p[a]));
    let d2 = dot(to, to);
    let small = _mm256_cmp_pd::<_CMP_LT_OQ>(mul(_mm256_set1_pd(4.0), ld(&em.max_edge2)), d2);
    let estimate = _mm256_div_pd(
        mul(_mm256_set1_pd(0.5), abs(dot(cross, to))),
        mul(d2, _mm256_sqrt_pd(d2)),
    );
    let by_area = _mm256_and_pd(
        small,
        _mm256_cmp_pd::<_CMP_LT_OQ>(estimate, _mm256_set1_pd(0.25 * MIN_SPHERICAL_SAMPLE_AREA)),
    );
    let vert = |j: usize| [0, 1, 2].map(|a| sub(ldf(&em.v[j][a]), p[a]));
    let (a, b, c) = (vert(0), vert(1), vert(2));
    let (la, lb, lc) = (
        _mm256_sqrt_pd(dot(a, a)),
        _mm256_sqrt_pd(dot(b, b)),
        _mm256_sqrt_pd(dot(c, c)),
    );
    let bxc = [
        sub(mul(b[1], c[2]), mul(c[1], b[2])),
        sub(mul(b[2], c[0]), mul(c[2], b[0])),
        sub(mul(b[0], c[1]), mul(c[0], b[1])),
    ];
    let num = abs(dot(a, bxc));
    let den = add(
        add(
            add(mul(mul(la, lb), lc), mul(dot(a, b), lc)),
            mul(dot(a, c), lb),
        ),
        mul(dot(b, c), la),
    );
    let (tan_min, tan_max) = spherical_range_tans();
    let zero = _mm256_setzero_pd();
    let above_min = _mm256_or_pd(
        _mm256_cmp_pd::<_CMP_LE_OQ>(den, zero),
        _mm256_cmp_pd::<_CMP_GE_OQ>(num, mul(_mm256_set1_pd(tan_min), den)),
    );
    let below_max = _mm256_or_pd(
        _mm256_cmp_pd::<_CMP_GE_OQ>(den, zero),
        _mm256_cmp_pd::<_CMP_GE_OQ>(num, mul(_mm256_set1_pd(tan_max), sub(zero, den))),
    );
    let inf = _mm256_set1_pd(f64::INFINITY);
    let finite = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_LT_OQ>(abs(num), inf),
        _mm256_cmp_pd::<_CMP_LT_OQ>(abs(den), inf),
    );
    let in_range = _mm256_and_pd(_mm256_and_pd(above_min, below_max), finite);
    _mm256_movemask_pd(_mm256_andnot_pd(by_area, in_range))
}

#[target_feature(enable = "avx2")]
unsafe fn finish_chunk(ch: &Chunk, em: &Emitters, chosen: &Chosen, lanes: usize, out: Out) -> u64 {
    let (p, p_err, ng) = (V3::load(&ch.p), V3::load(&ch.p_err), V3::load(&ch.ng));
    let (albedo, n) = (V3::load(&ch.albedo), V3::load(&ch.n));
    let (v0, v1, v2) = (V3::load(&em.v[0]), V3::load(&em.v[1]), V3::load(&em.v[2]));
    let n_light = V3::load(&em.n_light);
    let (bary, p_tri, omega, area) = (&chosen.bary, &ch.p_tri, &chosen.omega, &em.area);
    let (radiance, att, light_area) = (&em.radiance, &em.att, &em.light_area);
    let zero = _mm256_setzero_ps();

    // hit_point(bary, v0, v1, v2).
    let (a, c, e) = (
        v0.scale(load8(&bary[0])),
        v1.scale(load8(&bary[1])),
        v2.scale(load8(&bary[2])),
    );
    let q = a.add(c).add(e);
    let q_err = a
        .abs()
        .add(c.abs())
        .add(e.abs())
        .scale(_mm256_set1_ps(gamma(7)));
    // toward(p, q).
    let to = q.sub(p);
    let d = _mm256_sqrt_ps(to.dot(to));
    let mut ok = and(gt(d, zero), finite(d));
    let wi = to.div(d);
    // Front faces emit only.
    let cos_light = n_light.dot(wi.neg());
    ok = and(ok, gt(cos_light, zero));
    // The solid-angle density, in f64 as the scalar code.
    let om = (
        _mm256_loadu_pd(omega.as_ptr()),
        _mm256_loadu_pd(omega.as_ptr().add(4)),
    );
    let ar = (
        _mm256_loadu_pd(area.as_ptr()),
        _mm256_loadu_pd(area.as_ptr().add(4)),
    );
    let pt = load8(p_tri);
    let by_solid_angle = (
        _mm256_cmp_pd::<_CMP_ORD_Q>(om.0, om.0),
        _mm256_cmp_pd::<_CMP_ORD_Q>(om.1, om.1),
    );
    let dd = (low(d), high(d));
    let cl = (low(cos_light), high(cos_light));
    let pt2 = (low(pt), high(pt));
    let pdf = if chosen.any_sph {
        narrow(
            pdf_half(pt2.0, om.0, ar.0, dd.0, cl.0, by_solid_angle.0),
            pdf_half(pt2.1, om.1, ar.1, dd.1, cl.1, by_solid_angle.1),
        )
    } else {
        narrow(
            pdf_area_half(pt2.0, ar.0, dd.0, cl.0),
            pdf_area_half(pt2.1, ar.1, dd.1, cl.1),
        )
    };
    ok = and(ok, and(finite(pdf), gt(pdf, zero)));
    // attenuated(L (d^2 / pdf), att, d).
    let dsq = _mm256_mul_ps(d, d);
    let value = V3::load(radiance).scale(_mm256_div_ps(dsq, pdf));
    let att = V3::load(att);
    let a_d = _mm256_add_ps(
        _mm256_add_ps(att.x, _mm256_mul_ps(att.y, d)),
        _mm256_mul_ps(_mm256_mul_ps(att.z, d), d),
    );
    ok = and(ok, gt(a_d, zero));
    let incident = value.div(a_d);
    ok = and(ok, incident.finite());
    // The sample as `sample` returns it: wi and incident finite.
    ok = and(ok, wi.finite());
    // spawn_ray_to(p, p_err, ng, q, q_err, n_light).
    let from = offset(p, p_err, ng, q.sub(p));
    let to_pt = offset(q, q_err, n_light, from.sub(q));
    let dir = to_pt.sub(from);
    // The MIS density of light sampling: by solid angle or by area.
    let la = load8(light_area);
    let mis_area = _mm256_div_ps(dsq, _mm256_mul_ps(cos_light, la));
    let sph = load8(&chosen.sph);
    let light_pdf = if chosen.any_sph {
        let mis_sa = narrow(
            mis_half(ar.0, low(la), om.0),
            mis_half(ar.1, high(la), om.1),
        );
        _mm256_blendv_ps(mis_area, mis_sa, sph)
    } else {
        mis_area
    };
    let has_light_pdf = and(
        and(finite(light_pdf), gt(light_pdf, zero)),
        or(sph, and(gt(cos_light, zero), gt(la, zero))),
    );
    // direct_samples_v: the geometric side, the diffuse value, MIS.
    ok = and(ok, gt(wi.dot(ng), zero));
    let cos_n = n.dot(wi);
    let mut f = albedo.scale(_mm256_mul_ps(
        _mm256_set1_ps(FRAC_1_PI),
        _mm256_max_ps(cos_n, zero),
    ));
    let weighted = and(load8(&ch.mis), has_light_pdf);
    let f_nonzero = not(and(and(eq(f.x, zero), eq(f.y, zero)), eq(f.z, zero)));
    let bsdf_pdf = _mm256_mul_ps(_mm256_max_ps(cos_n, zero), _mm256_set1_ps(FRAC_1_PI));
    let w = power_heuristic(light_pdf, bsdf_pdf);
    let one_minus_w = _mm256_sub_ps(_mm256_set1_ps(1.0), w);
    let reduced = f.sub(f.scale(one_minus_w));
    let apply = and(weighted, f_nonzero);
    f = V3 {
        x: _mm256_blendv_ps(f.x, reduced.x, apply),
        y: _mm256_blendv_ps(f.y, reduced.y, apply),
        z: _mm256_blendv_ps(f.z, reduced.z, apply),
    };
    let all_le0 = and(and(le(f.x, zero), le(f.y, zero)), le(f.z, zero));
    let inc_zero = and(
        and(eq(incident.x, zero), eq(incident.y, zero)),
        eq(incident.z, zero),
    );
    ok = and(ok, not(or(all_le0, inc_zero)));
    let cvec = f.max0().mul(incident);
    let c_finite = cvec.finite();
    let guard = _mm256_movemask_ps(and(ok, not(c_finite))) as u32 & chosen.alive;
    let ok = _mm256_movemask_ps(and(ok, c_finite)) as u32 & chosen.alive;

    let t_max = 1.0 - SHADOW_EPSILON;
    // (Not `Option::map`: a closure is compiled without the target
    // features wherever it is not inlined.)
    let sheared = if out.prepared.is_some() {
        Some(shear8(from, dir))
    } else {
        None
    };
    let (from, dir, cvec) = (from.lanes(), dir.lanes(), cvec.lanes());
    let Out {
        rays,
        contrib,
        live,
        mut prepared,
    } = out;
    for (i, &slot) in ch.slot.iter().enumerate().take(lanes) {
        let slot = slot as usize;
        if ok >> i & 1 != 0 {
            let at = |v: &[[f32; W]; 3]| Vec3::new(v[0][i], v[1][i], v[2][i]);
            rays[slot] = (Ray::new(at(&from), at(&dir)), t_max);
            if let (Some(p), Some(s)) = (prepared.as_deref_mut(), &sheared) {
                p[slot] = s.lane(i);
            }
            contrib[slot] = at(&cvec);
            live[slot] = true;
        } else {
            live[slot] = false;
        }
    }
    (guard & ((1u32 << lanes) - 1)).count_ones() as u64
}

/// Where [`finish`] writes a sample's shadow entry: its ray, contribution,
/// whether it holds a sample, and (where asked) its ray prepared for the
/// flat intersector.
struct Out<'a> {
    rays: &'a mut [(Ray, f32)],
    contrib: &'a mut [Vec3],
    live: &'a mut [bool],
    prepared: Option<&'a mut [Option<LaneRay>]>,
}

/// The density of light sampling (scalar `pdf`) in `f64` lanes: `p_tri /
/// omega` where drawn by solid angle (`sph`), `p_tri / area d^2 / cos`
/// where drawn by area.
#[inline(always)]
unsafe fn pdf_half(
    pt: __m256d,
    om: __m256d,
    ar: __m256d,
    d: __m256d,
    cl: __m256d,
    sph: __m256d,
) -> __m256d {
    let by_sa = _mm256_div_pd(pt, om);
    _mm256_blendv_pd(pdf_area_half(pt, ar, d, cl), by_sa, sph)
}

/// [`pdf_half`] where every lane was drawn by area.
#[inline(always)]
unsafe fn pdf_area_half(pt: __m256d, ar: __m256d, d: __m256d, cl: __m256d) -> __m256d {
    _mm256_div_pd(
        _mm256_mul_pd(_mm256_div_pd(pt, ar), _mm256_mul_pd(d, d)),
        cl,
    )
}

/// `area / light_area / omega` in `f64` lanes (`emitter_pdf_spherical`).
#[inline(always)]
unsafe fn mis_half(ar: __m256d, la: __m256d, om: __m256d) -> __m256d {
    _mm256_div_pd(_mm256_div_pd(ar, la), om)
}

/// [`crate::sampling::power_heuristic`] in lanes.
#[inline(always)]
unsafe fn power_heuristic(f: __m256, g: __m256) -> __m256 {
    let (f2, g2) = (_mm256_mul_ps(f, f), _mm256_mul_ps(g, g));
    let zero = _mm256_setzero_ps();
    let sum = _mm256_add_ps(f2, g2);
    let ratio = _mm256_div_ps(f2, sum);
    let w = _mm256_blendv_ps(zero, ratio, gt(sum, zero));
    let inf = eq(abs(f2), _mm256_set1_ps(f32::INFINITY));
    _mm256_blendv_ps(w, _mm256_set1_ps(1.0), inf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, TriangleSetup};

    /// The bits of sample `k` of `p` as `finish` reads them.
    fn queued(p: &Pending, k: usize) -> Vec<u32> {
        let (c, l) = (&p.chunks[k / W], k % W);
        let mut v = vec![c.slot[l], c.emitter[l]];
        for x in [&c.p, &c.p_err, &c.ng, &c.albedo, &c.n] {
            v.extend(x.iter().map(|a| a[l].to_bits()));
        }
        v.extend([c.u[0][l], c.u[1][l], c.p_tri[l], c.mis[l]].map(f32::to_bits));
        v
    }

    /// `Pending::queue_lanes` keeps the samples `Pending::queue` keeps and
    /// stores the same bits in the same order, across chunk boundaries:
    /// for lights of eleven, five and one triangles (gathered, and
    /// permuted in one register) of unequal areas (one degenerate, so of
    /// zero probability), points in front of them and behind, of surfaces
    /// facing them and away, numbers on the CDF's steps, and masks of any
    /// lanes.
    #[test]
    fn samples_queued_in_lanes_equal_those_queued_one_by_one() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        for tris in [11, 5, 1] {
            queue_lanes_against_queue(tris);
        }
    }

    fn queue_lanes_against_queue(tris: usize) {
        use crate::testutil::SceneBuilder;
        use formats::{EmitterTri, NO_LIGHT};
        let mut b = SceneBuilder::new();
        let light = b.lights.len() as u32;
        let mut areas = vec![];
        for i in 0..tris {
            let a0 = i as f32 * 0.5;
            let r = if i == 4 { 0.0 } else { 1.0 + (i % 3) as f32 };
            let v = [
                Vec3::new(0.0, 0.0, 2.0),
                Vec3::new(r * a0.cos(), r * a0.sin(), 2.0),
                Vec3::new(r * (a0 + 0.5).cos(), r * (a0 + 0.5).sin(), 2.0),
            ];
            // Front faces down (-z): the vertices clockwise from above.
            let t = b.triangle([v[0], v[2], v[1]], 0, light);
            let area = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length();
            areas.push((t, area));
        }
        let total: f32 = areas.iter().map(|a| a.1).sum();
        let mut cdf = 0.0;
        for (i, &(t, area)) in areas.iter().enumerate() {
            cdf += area / total;
            let cdf = if i + 1 == areas.len() { 1.0 } else { cdf };
            b.emitters.push(EmitterTri { triangle: t, cdf });
        }
        b.light(Light::Area {
            power: [1.0; 3],
            attenuation: [0.0, 0.0, 1.0],
            radiance: [1.0; 3],
            area: total,
            first: 0,
            count: tris as u32,
        });
        b.triangle([Vec3::X, Vec3::Y, Vec3::Z], 0, NO_LIGHT);
        let bytes = b.finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = formats::Blob::parse(buf.as_bytes()).unwrap();
        let lights = Lights::new(&blob);
        let steps: Vec<f32> = blob.emitter_tris.iter().map(|e| e.cdf).collect();
        let mut rng = Rng::new(8, 13);
        let (mut kept, mut offered) = (0, 0);
        for round in 0..400 {
            let (mut one, mut eight) = (Pending::default(), Pending::default());
            let (mut slot1, mut slot8) = (round as u32 * 3, round as u32 * 3);
            for group in 0..(1 + round % 6) {
                let mut r = || rng.uniform();
                let on = match (round + group) % 5 {
                    0 => 0xff,
                    1 => 0,
                    _ => (r() * 256.0) as u32,
                };
                let mut lanes = [[[0.0f32; W]; 3]; 6];
                let mut u = [[0.0f32; W]; 3];
                let mut want = 0;
                for l in 0..W {
                    let mut v3 = |s: f32, o: f32| [r() * s - o, r() * s - o, r() * s - o];
                    let p = v3(6.0, 3.0);
                    let z = [2.5, -1.0, 1.999_99, 1.0][(l + group) % 4];
                    let p = [p[0], p[1], z];
                    let ng = Vec3::from(v3(2.0, 1.0)).normalize_or(Vec3::Z).to_array();
                    let at = At {
                        p: p.into(),
                        p_err: Vec3::from(v3(1e-6, 0.0)),
                        ng: ng.into(),
                        albedo: Vec3::from(v3(1.0, 0.0)),
                        n: ng.into(),
                        mis: l % 3 == 0,
                    };
                    let u0 = match l % 4 {
                        0 => steps[(r() * steps.len() as f32) as usize % steps.len()],
                        1 => 0.999_999_9,
                        _ => r(),
                    };
                    let ul = [u0, r(), r()];
                    for (k, x) in [at.p, at.p_err, at.ng, at.albedo, at.n].iter().enumerate() {
                        for a in 0..3 {
                            lanes[k][a][l] = x[a];
                        }
                    }
                    lanes[5][0][l] = if at.mis { ONES } else { 0.0 };
                    for a in 0..3 {
                        u[a][l] = ul[a];
                    }
                    if on >> l & 1 != 0 && one.queue(&lights, 0, &at, ul, slot1) {
                        want |= 1 << l;
                        slot1 += 1;
                    }
                }
                // Safety: AVX2 is checked above.
                let got = unsafe {
                    let at = AtLanes {
                        p: V3::load(&lanes[0]),
                        p_err: V3::load(&lanes[1]),
                        ng: V3::load(&lanes[2]),
                        albedo: V3::load(&lanes[3]),
                        n: V3::load(&lanes[4]),
                        mis: load8(&lanes[5][0]),
                    };
                    let u = [load8(&u[0]), load8(&u[1]), load8(&u[2])];
                    eight.queue_lanes(&lights, 0, &at, u, on, slot8)
                };
                assert_eq!(got, want, "{tris} triangles, round {round} group {group}");
                slot8 += got.count_ones();
                kept += got.count_ones();
                offered += on.count_ones();
            }
            assert_eq!(eight.len, one.len);
            for k in 0..one.len {
                let (a, b) = (queued(&eight, k), queued(&one, k));
                assert_eq!(a, b, "{tris} triangles, round {round} sample {k}");
            }
        }
        let share = kept as f32 / offered as f32;
        assert!(
            (0.2..0.8).contains(&share),
            "{tris} triangles: {kept} of {offered} kept"
        );
    }

    /// The lanes' choice between solid angle and area is the scalar
    /// `SphericalTriangle::for_sampling_from`'s on every lane, for points
    /// close to and far from triangles of all shapes (a sliver, one seen
    /// from its own plane, a degenerate one), where most of them go each
    /// way and many fall right at the estimate's threshold.
    #[test]
    fn the_choice_of_solid_angle_equals_the_scalar_one() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = Rng::new(21, 5);
        let mut u = || rng.uniform() as f64;
        let (mut spherical, mut total) = (0, 0);
        for round in 0..4000 {
            let mut ch = Chunk::default();
            let mut em = Emitters::default();
            let mut want = 0u32;
            for l in 0..W {
                let size = [0.01, 1.0, 30.0][round % 3];
                let c = DVec3::new(u(), u(), u()) * 10.0;
                let mut v =
                    [0; 3].map(|_| (c + (DVec3::new(u(), u(), u()) - 0.5) * size).as_vec3());
                match l {
                    0 => v[2] = v[1],
                    1 => v[2] = v[0].lerp(v[1], 0.3),
                    _ => {}
                }
                let dv = v.map(|x| x.as_dvec3());
                let setup = TriangleSetup::new(dv);
                let cross = (dv[1] - dv[0]).cross(dv[2] - dv[0]);
                let dist = [0.001, 0.1, 1.0, 3.0, 10.0, 100.0][(l + round) % 6] * size;
                let dir = (DVec3::new(u(), u(), u()) - 0.5).normalize_or_zero();
                let mut p = (setup.centroid + dir * dist).as_vec3();
                if l == 2 {
                    // In the triangle's plane.
                    p = (dv[0] + (dv[1] - dv[0]) * 2.0 + (dv[2] - dv[0]) * -0.5).as_vec3();
                }
                for a in 0..3 {
                    ch.p[a][l] = p[a];
                    em.centroid[a][l] = setup.centroid[a];
                    em.cross[a][l] = cross[a];
                    for (lane, vj) in em.v.iter_mut().zip(&v) {
                        lane[a][l] = vj[a];
                    }
                }
                em.max_edge2[l] = setup.max_edge2;
                let scalar =
                    SphericalTriangle::for_sampling_from(dv, &setup, cross, p.as_dvec3()).is_some();
                want |= (scalar as u32) << l;
            }
            // Safety: AVX2 is checked above.
            let got = unsafe {
                (solid_angle_half(&ch, &em, 0) | solid_angle_half(&ch, &em, 1) << 4) as u32
            };
            // The lanes stop before the solid angle itself; the scalar code
            // then drops a triangle whose solid angle is not positive.
            let got = (0..W).fold(0u32, |m, l| {
                let dv = [0, 1, 2].map(|j| {
                    DVec3::new(
                        em.v[j][0][l] as f64,
                        em.v[j][1][l] as f64,
                        em.v[j][2][l] as f64,
                    )
                });
                let p = DVec3::new(ch.p[0][l] as f64, ch.p[1][l] as f64, ch.p[2][l] as f64);
                let keep = got >> l & 1 != 0 && SphericalTriangle::new(dv, p).omega > 0.0;
                m | (keep as u32) << l
            });
            assert_eq!(
                got, want,
                "round {round}: lanes {got:08b}, scalar {want:08b}"
            );
            spherical += want.count_ones();
            total += W as u32;
        }
        assert!(
            spherical > total / 10 && spherical < total * 9 / 10,
            "{spherical} of {total} by solid angle"
        );
    }
}
