//! The watertight ray/triangle test and the hit point's error bound.

use super::{gamma, Ray};
use glam::Vec3;

/// Where a ray meets a triangle: the ray parameter and barycentrics
/// (`p = b[0] p0 + b[1] p1 + b[2] p2`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriHit {
    pub t: f32,
    pub b: [f32; 3],
}

/// The per-ray part of the watertight test: the axis permutation that makes
/// the largest `|d|` component z, and the shear that maps `d` to +z. Computed
/// once per ray query instead of once per triangle (as Embree does; pbrt-v4
/// recomputes it per triangle, with the same result).
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    o: [f32; 3],
    k: [usize; 3],
    sx: f32,
    sy: f32,
    sz: f32,
}

impl ShearedRay {
    /// `None` for a zero or non-finite direction, which hits nothing.
    #[inline]
    pub fn new(ray: &Ray) -> Option<ShearedRay> {
        let ad = ray.d.abs();
        // The axis of the largest |d| (x over y over z at ties): 0 if x
        // beats y and z, else 1 if y beats z, else 2. In integer
        // arithmetic, not branches: on bounce rays those were
        // mispredicted about as often as not.
        let (xy, xz, yz) = (ad.x > ad.y, ad.x > ad.z, ad.y > ad.z);
        let kz = 2 - 2 * (xy & xz) as usize - (!xy & yz) as usize;
        let kx = (kz + 1) % 3;
        let ky = (kx + 1) % 3;
        let d = ray.d.to_array();
        let (dx, dy, dz) = (d[kx], d[ky], d[kz]);
        if dz == 0.0 || !ray.d.is_finite() {
            return None;
        }
        Some(ShearedRay {
            o: ray.o.to_array(),
            k: [kx, ky, kz],
            sx: -dx / dz,
            sy: -dy / dz,
            sz: 1.0 / dz,
        })
    }

    /// A value to overwrite: the ray from the origin along +z.
    pub(crate) fn placeholder() -> ShearedRay {
        ShearedRay {
            o: [0.0; 3],
            k: [0, 1, 2],
            sx: 0.0,
            sy: 0.0,
            sz: 1.0,
        }
    }

    /// The axis permutation `[kx, ky, kz]` and the shear `sx, sy, sz`
    /// (for the AVX2 packets).
    #[inline(always)]
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn parts(&self) -> ([usize; 3], f32, f32, f32) {
        (self.k, self.sx, self.sy, self.sz)
    }

    /// The ray's origin (unpermuted), for the flat intersector's lanes.
    #[inline(always)]
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub(crate) fn origin(&self) -> [f32; 3] {
        self.o
    }

    /// `p - o`, permuted.
    #[inline(always)]
    fn local(&self, p: Vec3) -> Vec3 {
        let p = p.to_array();
        let [kx, ky, kz] = self.k;
        // Safety: `k` is a permutation of 0, 1, 2 (`new` and `placeholder`
        // build it so and nothing else writes it), so every index is in
        // bounds of the three-element arrays. Unchecked because the
        // checks were a fifth of the cost of a triangle test.
        unsafe {
            Vec3::new(
                p.get_unchecked(kx) - self.o.get_unchecked(kx),
                p.get_unchecked(ky) - self.o.get_unchecked(ky),
                p.get_unchecked(kz) - self.o.get_unchecked(kz),
            )
        }
    }
}

/// `1 + 4 eps`: how much the watertight test's range test on the scaled
/// `t` is loosened (see [`intersect_sheared`]).
pub(crate) const LOOSEN: f32 = 1.0 + 4.0 * f32::EPSILON;

/// The relative part of [`edge_function`]'s certainty bound: `2u`, twice
/// the unit roundoff of `f32`.
pub(crate) const EDGE_REL: f32 = f32::EPSILON;
/// The absolute part of [`edge_function`]'s certainty bound, `2^-125`:
/// below it rounding errors of subnormal values are not relative.
pub(crate) const EDGE_ABS: f32 = 2.0 * f32::MIN_POSITIVE;

/// The 2D edge function `x1 y2 - y1 x2` of the watertight test, its sign
/// exact (so a ray through an edge shared by two triangles is on the same
/// side of it, or on it, for both: no cracks), its value within 2 ulps.
///
/// Kahan's difference of products (as pbrt-v4's `DifferenceOfProducts`)
/// behind a floating-point filter (as Shewchuk's adaptive predicates).
/// With `p = y1 x2` rounded, `e = fma(x1, y2, -p)` is rounded once from
/// `E - err`, where `E` is the exact value and `err = y1 x2 - p`, so
/// `|err| <= u |p|` (u = 2^-24), or at most 2^-150 where `p` is
/// subnormal. When `|e| > 2u |p| + 2^-125`, then `|E - err| > |err|`, `e`
/// has `E`'s sign, and so does `e + fma(-y1, x2, p)`, which adds back
/// `-err` (exactly, outside the subnormals) for a value within 2 ulps of
/// `E` (Jeannerod, Louvet, Muller 2013). Otherwise (a ray within a few
/// ulps of the edge's line, a zero, a NaN, an overflow) the value is
/// computed from exact `f64` products and rounded once, pbrt-v4's
/// fallback. Six operations where that fallback alone (applied to every
/// edge before) cost about twelve in SIMD lanes; every implementation
/// (this one, the AVX2 packets, the AVX-512 blocks) takes the same steps,
/// so all give the same bits. `mul_add` is one instruction where FMA is
/// enabled (the SIMD entry points and the FMA copies of `accel`'s
/// intersectors) and a correctly rounded `fmaf` call elsewhere: the same
/// result either way.
#[inline(always)]
pub(crate) fn edge_function(x1: f32, y1: f32, x2: f32, y2: f32) -> f32 {
    let p = y1 * x2;
    let e = x1.mul_add(y2, -p);
    if e.abs() > p.abs().mul_add(EDGE_REL, EDGE_ABS) {
        e + (-y1).mul_add(x2, p)
    } else {
        (x1 as f64 * y2 as f64 - y1 as f64 * x2 as f64) as f32
    }
}

/// Intersects `ray` with the triangle `(p0, p1, p2)` for `t` in `(0, t_max]`.
///
/// This is pbrt-v4's `IntersectTriangle` (Woop, Benthin, Wald 2013): the
/// ray is translated to the origin, the axes are permuted so that the largest
/// component of `|d|` is z, the triangle is sheared so that the ray points
/// along +z, and the 2D edge functions decide. Their signs are exact
/// (`edge_function`), so a ray through an edge shared by two triangles
/// hits at least one of them (no cracks). Both faces are hit; `t` is conservatively
/// positive.
#[inline]
pub fn intersect_triangle(ray: &Ray, t_max: f32, p0: Vec3, p1: Vec3, p2: Vec3) -> Option<TriHit> {
    intersect_sheared(&ShearedRay::new(ray)?, t_max, p0, p1, p2)
}

/// [`intersect_triangle`] for a ray prepared with [`ShearedRay::new`].
#[inline(always)]
pub fn intersect_sheared(
    r: &ShearedRay,
    t_max: f32,
    p0: Vec3,
    p1: Vec3,
    p2: Vec3,
) -> Option<TriHit> {
    // Translate to the ray origin and permute.
    let mut p0t = r.local(p0);
    let mut p1t = r.local(p1);
    let mut p2t = r.local(p2);
    // Shear so that the ray direction becomes +z.
    // (Fused: one rounding each, and one instruction in the SIMD lanes.)
    p0t.x = r.sx.mul_add(p0t.z, p0t.x);
    p0t.y = r.sy.mul_add(p0t.z, p0t.y);
    p1t.x = r.sx.mul_add(p1t.z, p1t.x);
    p1t.y = r.sy.mul_add(p1t.z, p1t.y);
    p2t.x = r.sx.mul_add(p2t.z, p2t.x);
    p2t.y = r.sy.mul_add(p2t.z, p2t.y);
    // Edge functions, with exact signs (see `edge_function`).
    let e0 = edge_function(p1t.x, p1t.y, p2t.x, p2t.y);
    let e1 = edge_function(p2t.x, p2t.y, p0t.x, p0t.y);
    let e2 = edge_function(p0t.x, p0t.y, p1t.x, p1t.y);
    // The ray misses if the edge functions have mixed signs.
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    // Degenerate triangles are never hit. Tested only here, once the edge
    // functions have accepted the ray (most tests end above, and this is
    // the costliest rejection), with the same outcome as testing first.
    if is_degenerate(p0, p1, p2) {
        return None;
    }
    // |z| before it is scaled to units of t, for the shear error below.
    let max_z_world = Vec3::new(p0t.z, p1t.z, p2t.z).abs().max_element();
    // Scaled hit distance, compared against t_max without dividing. The
    // comparison is loosened by a few ulps here and made exact on `t`
    // below: `t_scaled > t_max * det` can reject a triangle whose `t` is
    // exactly `t_max` (`t_max * det` rounds), so a closest-hit query that
    // has found `t` at one triangle would miss an exact duplicate of it
    // and break the lowest-index tie rule in the BVH.
    p0t.z *= r.sz;
    p1t.z *= r.sz;
    p2t.z *= r.sz;
    let t_scaled = e2.mul_add(p2t.z, e1.mul_add(p1t.z, e0 * p0t.z));
    let loose = t_max * det * LOOSEN;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < loose) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > loose) {
        return None;
    }
    // When every vertex lies strictly ahead of the origin along the ray's
    // dominant axis, so does every point of the triangle, and t > 0 holds
    // exactly: the signs of `p - o` (a rounded difference) and of its
    // product with `sz` are exact, and t is a convex combination of the
    // three. pbrt-v4's bound (`straddle_bound`) is then not needed; it
    // bounds the error by |z| instead of the spread of z, so for rays that
    // meet a small triangle far away at a grazing angle it exceeds t and
    // would reject a clear hit (rays at 1e-5 rad missed a floor they were
    // aimed at).
    let ahead = p0t.z > 0.0 && p1t.z > 0.0 && p2t.z > 0.0;
    let bound = || {
        let x = Vec3::new(p0t.x, p1t.x, p2t.x).abs().max_element();
        let y = Vec3::new(p0t.y, p1t.y, p2t.y).abs().max_element();
        let zs = Vec3::new(p0t.z, p1t.z, p2t.z).abs().max_element();
        let e = Vec3::new(e0, e1, e2).abs().max_element();
        straddle_bound(x, y, max_z_world, zs, e)
    };
    finish_hit(t_scaled, det, [e0, e1, e2], t_max, ahead, bound)
}

/// The watertight test's last steps, once the ray has passed the edge
/// functions' signs and the range of the scaled `t` (`ts`) against the
/// determinant `det`: `t` from `1 / det`, finite and at most `limit`, and
/// for a triangle not wholly `ahead` of the origin, `t` above the
/// conservative bound `bound() |1 / det|` ([`straddle_bound`]); then the
/// barycentrics from the edge functions `e`. The SIMD intersectors compute
/// the first steps in lanes and finish each lane that passes with this, so
/// every intersector takes the same steps (and gives the same bits).
#[inline(always)]
pub(crate) fn finish_hit(
    ts: f32,
    det: f32,
    e: [f32; 3],
    limit: f32,
    ahead: bool,
    bound: impl FnOnce() -> f32,
) -> Option<TriHit> {
    let inv_det = 1.0 / det;
    let t = ts * inv_det;
    if !t.is_finite() || t > limit {
        return None;
    }
    // Otherwise (the triangle straddles the origin: a spawned ray near its
    // own surface) make sure t is conservatively greater than zero (pbrt-v4
    // §6.8.7).
    if !ahead && t <= bound() * inv_det.abs() {
        return None;
    }
    Some(TriHit {
        t,
        b: e.map(|e| e * inv_det),
    })
}

/// What the SIMD intersectors' lanes computed of the watertight test for
/// `N` lanes (triangles of a flat block, or rays of a packet) up to the
/// range of the scaled `t`, for the lanes still candidates to finish one
/// at a time ([`Candidates::finish`]): the edge functions, the scaled `t`,
/// the determinant, the straddle bound but for its factor `|1 / det|`
/// (written only where some candidate is not `ahead`), and the lanes whose
/// triangle is wholly ahead of the origin. Each array starts a 64-byte
/// line where `N` is 16, so the AVX-512 blocks store them aligned.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Candidates<const N: usize> {
    pub(crate) e: [[f32; N]; 3],
    pub(crate) ts: [f32; N],
    pub(crate) det: [f32; N],
    pub(crate) bound: [f32; N],
    pub(crate) ahead: u32,
}

impl<const N: usize> Candidates<N> {
    /// The scalar test's last steps ([`finish_hit`]) for candidate lane
    /// `l` of `*c` at `limit`: the hit if it passes.
    ///
    /// # Safety
    /// `c` must hold lane `l` of `e`, `ts`, `det` and `ahead` as the lanes
    /// wrote it for a candidate, and of `bound` where it is not ahead
    /// (read through the pointer: the other lanes may be uninitialised).
    #[inline(always)]
    pub(crate) unsafe fn finish(c: *const Self, l: usize, limit: f32) -> Option<TriHit> {
        let e = &(*c).e;
        finish_hit(
            (*c).ts[l],
            (*c).det[l],
            [e[0][l], e[1][l], e[2][l]],
            limit,
            (*c).ahead >> l & 1 != 0,
            || (*c).bound[l],
        )
    }
}

/// pbrt-v4's bound on the error of `t` (§6.8.7) but for the factor
/// `|1 / det|`, from the largest magnitudes of the sheared `x`, `y`, of
/// `z` before (`z_world`) and after (`zs`) its scaling by `1 / d_z`, and
/// of the edge functions `e`.
///
/// The shear `x + sx z` errs by about |sx z| <= |z| (|sx| <= 1), with z
/// in world units like x. pbrt-v4 adds |z| after the scaling by 1/d_z,
/// in units of t: the same for |d_z| = 1, but for unnormalised rays
/// (shadow rays, rays to a target) it makes the bound 1/|d_z| times too
/// large or too small. Too large rejected real hits of short rays
/// (shadow rays at scale 1e-4 passed through walls: light leaks); too
/// small under-counts the error of long ones.
#[inline(always)]
pub(crate) fn straddle_bound(x: f32, y: f32, z_world: f32, zs: f32, e: f32) -> f32 {
    let delta_z = gamma(3) * zs;
    let delta_x = gamma(5) * (x + z_world);
    let delta_y = gamma(5) * (y + z_world);
    let delta_e = 2.0 * (gamma(2) * x * y + delta_y * x + delta_x * y);
    3.0 * (gamma(3) * e * zs + delta_e * zs + delta_z * e)
}

/// Whether the watertight test never hits the triangle `(p0, p1, p2)`
/// because it has no area (in `f32`).
#[inline(always)]
pub fn is_degenerate(p0: Vec3, p1: Vec3, p2: Vec3) -> bool {
    (p2 - p0).cross(p1 - p0).length_squared() == 0.0
}

/// The hit point from barycentrics, with a conservative per-axis bound on
/// its floating-point error (pbrt-v4: `gamma(7) * sum |b_i p_i|`).
#[inline]
pub fn hit_point(b: [f32; 3], p0: Vec3, p1: Vec3, p2: Vec3) -> (Vec3, Vec3) {
    let (a, c, e) = (b[0] * p0, b[1] * p1, b[2] * p2);
    let p = a + c + e;
    let err = gamma(7) * (a.abs() + c.abs() + e.abs());
    (p, err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// The sign of `x1 y2 - y1 x2`, exactly: the products of two `f32` are
    /// exact in `f64`, and a difference rounded once keeps its sign.
    fn exact_sign(x1: f32, y1: f32, x2: f32, y2: f32) -> f64 {
        (x1 as f64 * y2 as f64 - y1 as f64 * x2 as f64).signum()
    }

    #[test]
    fn edge_functions_have_exact_signs_and_small_errors() {
        let mut rng = Rng::new(41, 42);
        let mut flipped = 0;
        let mut fell_back = 0;
        let scales = [1e-30, 1e-20, 1e-6, 1.0, 1e6, 1e18];
        for k in 0..400_000 {
            let s = scales[k % scales.len()];
            let r = |rng: &mut Rng| (rng.uniform() * 2.0 - 1.0) * s;
            let (x1, y2) = (r(&mut rng), r(&mut rng));
            // Mostly near-cancelling pairs: y1 x2 within a few ulps of
            // x1 y2, where the rounding of y1 x2 can flip the sign of a
            // plain fma.
            let (y1, x2) = match k % 4 {
                0 => (r(&mut rng), r(&mut rng)),
                _ => {
                    let y1 = r(&mut rng);
                    let x2 = (x1 as f64 * y2 as f64 / y1 as f64) as f32;
                    let nudge = (rng.next_u32() % 5) as i32 - 2;
                    (y1, f32::from_bits((x2.to_bits() as i32 + nudge) as u32))
                }
            };
            if !x2.is_finite() {
                continue;
            }
            let e = edge_function(x1, y1, x2, y2);
            let want = exact_sign(x1, y1, x2, y2);
            let exact = x1 as f64 * y2 as f64 - y1 as f64 * x2 as f64;
            if exact.abs() >= f32::MIN_POSITIVE as f64 && exact.abs() <= f32::MAX as f64 {
                // Outside f32's normal range the rounded value may be 0 or
                // inf; inside it, the sign is exact and the value close.
                assert_eq!((e as f64).signum(), want, "{x1} {y1} {x2} {y2}: {e}");
                let err = (e as f64 - exact).abs() / exact.abs();
                assert!(
                    err <= 4.0 * f32::EPSILON as f64,
                    "{x1} {y1} {x2} {y2}: {e} {exact}"
                );
            } else {
                assert!(
                    e == 0.0 || (e as f64).signum() == want,
                    "{x1} {y1} {x2} {y2}: {e}"
                );
            }
            let plain = x1.mul_add(y2, -(y1 * x2));
            flipped += (plain != 0.0 && (plain as f64).signum() != want) as u32;
            fell_back += (e.abs() <= (y1 * x2).abs().mul_add(EDGE_REL, EDGE_ABS)) as u32;
        }
        // The filter is needed (a plain fma gets signs wrong on these
        // inputs) and rarely takes the fallback elsewhere.
        assert!(flipped > 1000, "{flipped}");
        assert!(fell_back < 300_000, "{fell_back}");
        // Zeros, infinities and NaN.
        assert_eq!(edge_function(1.0, 2.0, 3.0, 6.0), 0.0);
        assert_eq!(edge_function(0.0, 0.0, 5.0, 7.0), 0.0);
        assert_eq!(
            edge_function(f32::MAX, 1.0, -f32::MAX, f32::MAX),
            f32::INFINITY
        );
        assert!(edge_function(f32::NAN, 1.0, 1.0, 1.0).is_nan());
        // Subnormal products: exact signs from the fallback.
        assert_eq!(edge_function(1e-30, 3e-30, 1e-30, 1e-30), 1e-60f64 as f32);
        assert!(edge_function(3e-20, 1e-20, 1e-20, 1e-20) > 0.0);
    }

    fn tri() -> (Vec3, Vec3, Vec3) {
        (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        )
    }

    #[test]
    fn hits_inside_with_barycentrics() {
        let (a, b, c) = tri();
        let ray = Ray::new(Vec3::new(0.25, 0.5, 2.0), Vec3::new(0.0, 0.0, -1.0));
        let h = intersect_triangle(&ray, f32::INFINITY, a, b, c).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!((h.b[0] - 0.25).abs() < 1e-6, "{:?}", h.b);
        assert!((h.b[1] - 0.25).abs() < 1e-6);
        assert!((h.b[2] - 0.5).abs() < 1e-6);
        let (p, err) = hit_point(h.b, a, b, c);
        assert!((p - Vec3::new(0.25, 0.5, 0.0)).length() < 1e-6);
        assert!(err.max_element() < 1e-5 && err.min_element() >= 0.0);
    }

    #[test]
    fn hits_back_faces_too() {
        let (a, b, c) = tri();
        let ray = Ray::new(Vec3::new(0.25, 0.25, -3.0), Vec3::new(0.0, 0.0, 1.0));
        let h = intersect_triangle(&ray, f32::INFINITY, a, b, c).unwrap();
        assert!((h.t - 3.0).abs() < 1e-6);
    }

    #[test]
    fn misses_outside_behind_and_beyond_t_max() {
        let (a, b, c) = tri();
        let down = Vec3::new(0.0, 0.0, -1.0);
        // Outside the triangle.
        assert!(intersect_triangle(
            &Ray::new(Vec3::new(0.8, 0.8, 1.0), down),
            f32::INFINITY,
            a,
            b,
            c
        )
        .is_none());
        assert!(intersect_triangle(
            &Ray::new(Vec3::new(-0.1, 0.5, 1.0), down),
            f32::INFINITY,
            a,
            b,
            c
        )
        .is_none());
        // Behind the origin.
        assert!(intersect_triangle(
            &Ray::new(Vec3::new(0.2, 0.2, -1.0), down),
            f32::INFINITY,
            a,
            b,
            c
        )
        .is_none());
        // Beyond t_max.
        assert!(
            intersect_triangle(&Ray::new(Vec3::new(0.2, 0.2, 1.0), down), 0.5, a, b, c).is_none()
        );
        // Parallel to the plane.
        let along = Vec3::new(1.0, 0.0, 0.0);
        assert!(intersect_triangle(
            &Ray::new(Vec3::new(-1.0, 0.2, 0.0), along),
            f32::INFINITY,
            a,
            b,
            c
        )
        .is_none());
        // Degenerate triangle.
        assert!(intersect_triangle(
            &Ray::new(Vec3::new(0.2, 0.0, 1.0), down),
            f32::INFINITY,
            a,
            b,
            a + b
        )
        .is_none());
    }

    /// Rays aimed exactly at points of an edge shared by two triangles never
    /// pass between them, whatever the origin.
    #[test]
    fn shared_edge_is_watertight() {
        let mut rng = Rng::new(7, 0);
        for scale in [1e-4f32, 1.0, 1e3, 1e6] {
            // Quad split along its diagonal a-c, irregular so that the edge is
            // not axis-aligned.
            let a = Vec3::new(-1.0, -0.9, 0.1) * scale;
            let b = Vec3::new(1.1, -1.0, -0.2) * scale;
            let c = Vec3::new(0.9, 1.2, 0.05) * scale;
            let d = Vec3::new(-1.05, 0.8, 0.3) * scale;
            for _ in 0..20_000 {
                let s = rng.uniform();
                let target = a + s * (c - a);
                let o = (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0)
                    * 3.0
                    * scale
                    + Vec3::new(
                        0.0,
                        0.0,
                        4.0 * scale * if rng.uniform() < 0.5 { 1.0 } else { -1.0 },
                    );
                let ray = Ray::new(o, target - o);
                let h1 = intersect_triangle(&ray, f32::INFINITY, a, b, c);
                let h2 = intersect_triangle(&ray, f32::INFINITY, a, c, d);
                assert!(
                    h1.is_some() || h2.is_some(),
                    "ray {ray:?} slipped through the edge at scale {scale}"
                );
            }
        }
    }

    /// A short unnormalised ray (a shadow ray at a small scale) hits a
    /// triangle that straddles its origin: the conservative t bound adds
    /// the shear error in world units, not in units of t (which made it
    /// 1/|d| times too large, here 22 > t = 5).
    #[test]
    fn short_rays_hit_triangles_that_straddle_their_origin() {
        // The plane x + z = 1e-5, tilted so that it spans both sides of the
        // origin along the ray's axis.
        let a = Vec3::new(-1e-4, -1e-4, 1.1e-4);
        let b = Vec3::new(-1e-4, 1e-4, 1.1e-4);
        let c = Vec3::new(1e-4, 0.0, -0.9e-4);
        let ray = Ray::new(Vec3::ZERO, Vec3::new(2e-6, 0.0, 0.0));
        let h = intersect_triangle(&ray, f32::INFINITY, a, b, c).expect("a clear hit");
        assert!((h.t - 5.0).abs() < 1e-4, "{h:?}");
    }

    /// A ray that meets a small triangle far away at a grazing angle hits
    /// it: every vertex is ahead of the origin, so t > 0 needs no bound.
    #[test]
    fn far_grazing_rays_hit_small_triangles() {
        let (a, b, c) = (
            Vec3::ZERO,
            Vec3::new(1e-2, 0.0, 0.0),
            Vec3::new(0.0, 1e-2, 0.0),
        );
        for angle in [1e-3f32, 1e-4, 1e-5, 1e-6] {
            let target = Vec3::new(3e-3, 3e-3, 0.0);
            let d = Vec3::new(angle.cos(), 0.0, -angle.sin());
            let ray = Ray::new(target - 10.0 * d, d);
            let h = intersect_triangle(&ray, f32::INFINITY, a, b, c)
                .unwrap_or_else(|| panic!("a ray at {angle} rad misses"));
            assert!((ray.at(h.t) - target).length() < 1e-2, "{angle}: {h:?}");
        }
    }

    /// `t_max` is inclusive: a triangle hit at t is hit again with
    /// `t_max = t` (what a closest-hit query does with an exact duplicate
    /// of the triangle it has found, so that the lower index wins).
    #[test]
    fn t_max_equal_to_t_is_a_hit() {
        let mut rng = Rng::new(3, 1);
        let mut hits = 0;
        for _ in 0..20_000 {
            let p =
                |rng: &mut Rng| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
            let (a, b, c) = (p(&mut rng), p(&mut rng), p(&mut rng));
            let (u, v) = (rng.uniform(), rng.uniform());
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            let o = p(&mut rng) * 5.0;
            let ray = Ray::new(o, a + u * (b - a) + v * (c - a) - o);
            if let Some(h) = intersect_triangle(&ray, f32::INFINITY, a, b, c) {
                hits += 1;
                assert_eq!(intersect_triangle(&ray, h.t, a, b, c), Some(h), "{ray:?}");
                assert_eq!(intersect_triangle(&ray, h.t * 0.999, a, b, c), None);
            }
        }
        assert!(hits > 15_000, "{hits}");
    }

    /// Rays from inside a closed mesh always hit it.
    #[test]
    fn rays_from_inside_a_closed_mesh_all_hit() {
        let mut rng = Rng::new(11, 3);
        let (v, faces) = crate::testutil::octahedron();
        for _ in 0..20_000 {
            let o = (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5) * 0.5;
            // Aim at vertices and edge points as often as at random directions.
            let k = (rng.uniform() * 6.0) as usize % 6;
            let m = (k + 2) % 6;
            let target = match (rng.uniform() * 3.0) as u32 {
                0 => v[k],
                1 => v[k].lerp(v[m], rng.uniform()),
                _ => Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5,
            };
            let ray = Ray::new(o, target - o);
            if ray.d == Vec3::ZERO {
                continue;
            }
            let hits = faces
                .iter()
                .filter(|f| {
                    intersect_triangle(&ray, f32::INFINITY, v[f[0]], v[f[1]], v[f[2]]).is_some()
                })
                .count();
            assert!(hits >= 1, "ray {ray:?} escaped the closed mesh");
        }
    }
}
