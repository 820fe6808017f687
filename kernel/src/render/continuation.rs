//! The continuation rays of diffuse paths, eight at a time in AVX2 lanes.
//!
//! In a variant whose materials are one diffuse lobe, a path's next
//! direction is the lobe's cosine-weighted sample. Each path draws its two
//! numbers; the direction in the lobe's frame (the concentric disk mapping
//! and its sine and cosine, as
//! [`crate::sampling::sample_cosine_hemisphere`]), its turn into world
//! space, its density, the validity test and the offset origin of the new
//! ray are done here for all the continuations of a round, with the scalar
//! code's operations in the same order ([`crate::simd8`]): the rays are
//! the same bit for bit.

use crate::geometry::Ray;
#[cfg(doc)]
use crate::sampling::sample_cosine_hemisphere;
use crate::sampling::{COS, SIN};
use crate::shading::SurfacePoint;
use crate::simd8::*;
use glam::Vec3;
use std::arch::x86_64::*;
use std::f32::consts::{FRAC_1_PI, FRAC_PI_4};

/// Continuations waiting for [`finish`], eight to a chunk, lane by lane.
#[derive(Clone, Debug, Default)]
pub struct Continuations {
    chunks: Vec<Chunk>,
    len: usize,
}

#[derive(Clone, Copy, Debug, Default)]
struct Chunk {
    /// The surface point, its error bound and geometric normal (arriving
    /// side), the lobe's normal, and the two numbers of the direction.
    p: [[f32; W]; 3],
    p_err: [[f32; W]; 3],
    ng: [[f32; W]; 3],
    n: [[f32; W]; 3],
    u: [[f32; W]; 2],
}

impl Continuations {
    /// Empties the queue, keeping its chunks for reuse (lanes past `len`
    /// are never read).
    pub fn clear(&mut self) {
        self.len = 0;
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Queues the continuation from `sp` of a diffuse lobe with normal `n`
    /// in the direction `sample_cosine_hemisphere(u)` of the lobe's frame.
    #[inline]
    pub fn push(&mut self, sp: &SurfacePoint, n: Vec3, u: [f32; 2]) {
        let (chunk, lane) = (self.len / W, self.len % W);
        if chunk == self.chunks.len() {
            self.chunks.push(Chunk::default());
        }
        self.len += 1;
        let c = &mut self.chunks[chunk];
        for a in 0..3 {
            c.p[a][lane] = sp.p[a];
            c.p_err[a][lane] = sp.p_err[a];
            c.ng[a][lane] = sp.ng[a];
            c.n[a][lane] = n[a];
        }
        c.u[0][lane] = u[0];
        c.u[1][lane] = u[1];
    }
}

/// For every queued continuation in order, the ray and its density as
/// `Bsdf::sample_v` and `spawn_ray` give them, or `None` where the sample
/// is refused (it leaves the arriving side, has no density, or is not
/// finite). Replaces `out`.
///
/// # Safety
/// The CPU must support AVX2.
#[target_feature(enable = "avx2")]
pub unsafe fn finish(c: &Continuations, out: &mut Vec<Option<(Ray, f32)>>) {
    out.clear();
    out.resize(c.len, None);
    for (k, ch) in c.chunks.iter().enumerate().take(c.len.div_ceil(W)) {
        let lanes = (c.len - k * W).min(W);
        let (o, wi, pdf, ok) = diffuse_rays(
            V3::load(&ch.p),
            V3::load(&ch.p_err),
            V3::load(&ch.ng),
            V3::load(&ch.n),
            load8(&ch.u[0]),
            load8(&ch.u[1]),
        );
        let (o, wi) = (o.lanes(), wi.lanes());
        let mut pdfs = [0.0f32; W];
        _mm256_storeu_ps(pdfs.as_mut_ptr(), pdf);
        for (i, r) in out[k * W..k * W + lanes].iter_mut().enumerate() {
            let at = |x: &[[f32; W]; 3]| Vec3::new(x[0][i], x[1][i], x[2][i]);
            *r = (ok >> i & 1 != 0).then(|| (Ray::new(at(&o), at(&wi)), pdfs[i]));
        }
    }
}

/// The continuation of diffuse lobes with normals `n` from points `p`
/// (error bounds `p_err`, geometric normals `ng` on the arriving side)
/// with numbers `u0`, `u1`: the new rays' origins and directions, their
/// densities, and the lanes whose sample is not refused (bit `i`), as
/// `Bsdf::sample_v` and `spawn_ray` give them.
#[inline(always)]
pub(crate) unsafe fn diffuse_rays(
    p: V3,
    p_err: V3,
    ng: V3,
    n: V3,
    u0: __m256,
    u1: __m256,
) -> (V3, V3, __m256, u32) {
    let v = cosine_hemisphere(u0, u1);
    let zero = _mm256_setzero_ps();
    let one = _mm256_set1_ps(1.0);
    // to_world(n, v) with coordinate_system(n) (Duff et al.).
    let sign = _mm256_or_ps(_mm256_and_ps(n.z, _mm256_set1_ps(-0.0)), one);
    let a = _mm256_div_ps(_mm256_set1_ps(-1.0), _mm256_add_ps(sign, n.z));
    let b = _mm256_mul_ps(_mm256_mul_ps(n.x, n.y), a);
    let neg_sign = _mm256_xor_ps(sign, _mm256_set1_ps(-0.0));
    let t = V3 {
        x: _mm256_add_ps(
            one,
            _mm256_mul_ps(_mm256_mul_ps(_mm256_mul_ps(sign, n.x), n.x), a),
        ),
        y: _mm256_mul_ps(sign, b),
        z: _mm256_mul_ps(neg_sign, n.x),
    };
    let bt = V3 {
        x: b,
        y: _mm256_add_ps(sign, _mm256_mul_ps(_mm256_mul_ps(n.y, n.y), a)),
        z: _mm256_xor_ps(n.y, _mm256_set1_ps(-0.0)),
    };
    let wi = t.scale(v.x).add(bt.scale(v.y)).add(n.scale(v.z));
    // cosine_hemisphere_pdf(n . wi), and the refusals of sample_v.
    let pdf = _mm256_mul_ps(_mm256_max_ps(n.dot(wi), zero), _mm256_set1_ps(FRAC_1_PI));
    let refused = or(or(le(wi.dot(ng), zero), le(pdf, zero)), not(wi.finite()));
    let ok = !(_mm256_movemask_ps(refused) as u32);
    let o = offset(p, p_err, ng, wi);
    (o, wi, pdf, ok)
}

/// `(k0 z + k1) z + k2`, the first steps of `sin_cos_quarter`'s
/// polynomials, in lanes (a function, not a closure: see
/// docs/decisions.md, "Closures in SIMD code").
#[inline(always)]
unsafe fn poly(k: [f32; 3], z: __m256) -> __m256 {
    let c = _mm256_set1_ps;
    _mm256_add_ps(
        _mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(c(k[0]), z), c(k[1])), z),
        c(k[2]),
    )
}

/// [`sample_cosine_hemisphere`] in lanes, operation for operation.
#[inline(always)]
unsafe fn cosine_hemisphere(u0: __m256, u1: __m256) -> V3 {
    let c = _mm256_set1_ps;
    let (one, zero) = (c(1.0), _mm256_setzero_ps());
    let ox = _mm256_sub_ps(_mm256_mul_ps(c(2.0), u0), one);
    let oy = _mm256_sub_ps(_mm256_mul_ps(c(2.0), u1), one);
    let centre = and(eq(ox, zero), eq(oy, zero));
    let wide = gt(abs(ox), abs(oy));
    let r = _mm256_blendv_ps(oy, ox, wide);
    let q = _mm256_div_ps(_mm256_blendv_ps(ox, oy, wide), r);
    let x = _mm256_mul_ps(c(FRAC_PI_4), q);
    // sin_cos_quarter(x)
    let z = _mm256_mul_ps(x, x);
    let sin = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(poly(SIN, z), z), x), x);
    let cos = _mm256_add_ps(
        _mm256_sub_ps(
            _mm256_mul_ps(_mm256_mul_ps(poly(COS, z), z), z),
            _mm256_mul_ps(c(0.5), z),
        ),
        one,
    );
    let x = _mm256_mul_ps(r, _mm256_blendv_ps(sin, cos, wide));
    let y = _mm256_mul_ps(r, _mm256_blendv_ps(cos, sin, wide));
    let w = _mm256_sub_ps(_mm256_sub_ps(one, _mm256_mul_ps(x, x)), _mm256_mul_ps(y, y));
    let zz = _mm256_and_ps(_mm256_sqrt_ps(w), gt(w, zero));
    // The disk's centre: +z.
    V3 {
        x: _mm256_blendv_ps(x, zero, centre),
        y: _mm256_blendv_ps(y, zero, centre),
        z: _mm256_blendv_ps(zz, one, centre),
    }
}
