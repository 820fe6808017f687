//! Random numbers and the small sampling routines the renderers need.
//!
//! Every (seed, pixel, sample) triple gets its own PCG32 stream
//! ([`Rng::for_sample`]), so an image does not depend on how pixels are
//! spread over threads.

use glam::{DVec3, Vec3};

/// A PCG32 generator (O'Neill 2014; pbrt-v4's `RNG`).
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

const PCG_MULT: u64 = 0x5851_f42d_4c95_7f2d;

/// splitmix64's finaliser: a bijective 64-bit mix.
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The generator of stream `sequence` started at `offset` (pbrt-v4's
    /// `SetSequence`).
    pub fn new(sequence: u64, offset: u64) -> Rng {
        let mut rng = Rng {
            state: 0,
            inc: (sequence << 1) | 1,
        };
        rng.next_u32();
        rng.state = rng.state.wrapping_add(offset);
        rng.next_u32();
        rng
    }

    /// The stream for one sample of one pixel (`pixel = y * width + x`).
    pub fn for_sample(seed: u64, pixel: u64, sample: u32) -> Rng {
        Rng::for_pixel_sample(Rng::pixel_key(seed, pixel), sample)
    }

    /// The part of [`Rng::for_sample`] that depends on the pixel only
    /// (computed once for all its samples).
    pub fn pixel_key(seed: u64, pixel: u64) -> u64 {
        mix64(mix64(seed) ^ pixel)
    }

    /// [`Rng::for_sample`] from the pixel's [`Rng::pixel_key`].
    pub fn for_pixel_sample(key: u64, sample: u32) -> Rng {
        Rng::new(key, mix64(key ^ ((sample as u64) << 32 | 0x5eed)))
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(PCG_MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// A uniform float in `[0, 1)`.
    pub fn uniform(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// Two uniform floats in `[0, 1)`.
    pub fn uniform2(&mut self) -> [f32; 2] {
        [self.uniform(), self.uniform()]
    }
}

/// Uniform barycentrics on a triangle from `u` in `[0,1)^2` (pbrt-v4's
/// `SampleUniformTriangle`, which keeps strata).
pub fn sample_uniform_triangle(u: [f32; 2]) -> [f32; 3] {
    let (b0, b1) = if u[0] < u[1] {
        let b0 = u[0] / 2.0;
        (b0, u[1] - b0)
    } else {
        let b1 = u[1] / 2.0;
        (u[0] - b1, b1)
    };
    [b0, b1, 1.0 - b0 - b1]
}

/// A uniform direction on the unit sphere.
pub fn sample_uniform_sphere(u0: f32, u1: f32) -> Vec3 {
    let z = 1.0 - 2.0 * u0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u1;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Picks an entry of a cumulative distribution (non-decreasing, last entry
/// 1): the first `i` with `u < cdf(i)`, and its probability
/// `cdf(i) - cdf(i - 1)`. `None` for an empty table.
pub fn sample_cdf(len: usize, cdf: impl Fn(usize) -> f32, u: f32) -> Option<(usize, f32)> {
    if len == 0 {
        return None;
    }
    // Binary search for the first entry above u.
    let (mut lo, mut hi) = (0usize, len - 1);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if u < cdf(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let prev = if lo == 0 { 0.0 } else { cdf(lo - 1) };
    Some((lo, cdf(lo) - prev))
}

/// A cosine-weighted direction in the hemisphere around `+z` (Malley's
/// method over Shirley and Chiu's concentric disk, as pbrt-v4's
/// `SampleCosineHemisphere`); its pdf is [`cosine_hemisphere_pdf`].
pub fn sample_cosine_hemisphere(u: [f32; 2]) -> Vec3 {
    let (ox, oy) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    if ox == 0.0 && oy == 0.0 {
        return Vec3::Z;
    }
    // theta = pi/4 (oy / ox) on the disk's left and right quarters, else
    // pi/2 - pi/4 (ox / oy), whose cosine and sine are the sine and
    // cosine of pi/4 (ox / oy): one angle in [-pi/4, pi/4] either way.
    let wide = ox.abs() > oy.abs();
    let (r, q) = if wide { (ox, oy / ox) } else { (oy, ox / oy) };
    let (sin, cos) = sin_cos_quarter(std::f32::consts::FRAC_PI_4 * q);
    let (x, y) = if wide {
        (r * cos, r * sin)
    } else {
        (r * sin, r * cos)
    };
    let w = 1.0 - x * x - y * y;
    Vec3::new(x, y, if w > 0.0 { w.sqrt() } else { 0.0 })
}

/// Cephes' `sinf`/`cosf` polynomials for `|x| <= pi/4` (within 1 ulp of
/// libm's there), written so that lanes can repeat them operation for
/// operation: [`crate::render::continuation`] samples the diffuse
/// directions of a wavefront round eight at a time with the same bits.
#[inline(always)]
pub(crate) fn sin_cos_quarter(x: f32) -> (f32, f32) {
    let z = x * x;
    let sin = ((SIN[0] * z + SIN[1]) * z + SIN[2]) * z * x + x;
    let cos = ((COS[0] * z + COS[1]) * z + COS[2]) * z * z - 0.5 * z + 1.0;
    (sin, cos)
}

/// [`sin_cos_quarter`]'s coefficients, highest degree first.
pub(crate) const SIN: [f32; 3] = [-1.951_529_6e-4, 8.332_161e-3, -1.666_665_5e-1];
pub(crate) const COS: [f32; 3] = [2.443_315_7e-5, -1.388_731_6e-3, 4.166_664_6e-2];

/// The solid-angle pdf of [`sample_cosine_hemisphere`]: `max(0, cos) / pi`.
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * std::f32::consts::FRAC_1_PI
}

/// A direction around `+z` with density `(s + 1) / (2 pi) cos^s(a)` over the
/// whole sphere (`a` the angle to `+z`): `cos a = u0^(1 / (s + 1))`.
///
/// `1 - cos a` is computed as `-expm1(ln(u0) / (s + 1))`, so that very
/// sharp lobes (s = 1e6) keep their spread instead of rounding to `+z`.
pub fn sample_phong_lobe(sharpness: f32, u: [f32; 2]) -> Vec3 {
    let one_minus_cos = if u[0] > 0.0 {
        (-(u[0].ln() / (sharpness + 1.0)).exp_m1()).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let cos_a = 1.0 - one_minus_cos;
    let sin_a = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u[1];
    Vec3::new(sin_a * phi.cos(), sin_a * phi.sin(), cos_a)
}

/// The solid-angle pdf of [`sample_phong_lobe`] at `cos a`.
pub fn phong_lobe_pdf(sharpness: f32, cos_a: f32) -> f32 {
    if cos_a <= 0.0 {
        return 0.0;
    }
    (sharpness + 1.0) * (0.5 * std::f32::consts::FRAC_1_PI) * cos_a.powf(sharpness)
}

/// Below this solid angle (sr) a triangle is sampled by area, above it by
/// solid angle. pbrt-v4 switches at 3e-4 sr (`MinSphericalSampleArea`, where
/// the spherical construction loses precision); we switch at 0.1 sr, where
/// it stops paying for its cost: measured at equal time (relative MSE x
/// seconds, docs/performance.md "Light sampling"), the Cornell box's lamp
/// (0.05-0.3 sr from most points) is 13-16% more efficient with area
/// sampling below 0.05-0.2 sr, and a large light close to a floor (0.3-2 sr)
/// has the same error at 0.1 as at 3e-4 (2.8x less than by area alone).
pub const MIN_SPHERICAL_SAMPLE_AREA: f64 = 0.1;
/// Above this (almost a hemisphere) the spherical construction degenerates
/// (pbrt-v4's `MaxSphericalSampleArea`); area sampling is used.
pub const MAX_SPHERICAL_SAMPLE_AREA: f64 = 6.22;

/// The two tangents of [`SphericalTriangle::for_sampling_from`]'s range
/// test, `tan(MIN / 2)` and `tan(pi - MAX / 2)`: one definition, so that
/// its lane version (`lights::lanes`) compares against the same values.
#[inline(always)]
pub fn spherical_range_tans() -> (f64, f64) {
    let half_min = 0.5 * MIN_SPHERICAL_SAMPLE_AREA;
    let half_max = 0.5 * MAX_SPHERICAL_SAMPLE_AREA;
    (half_min.tan(), (std::f64::consts::PI - half_max).tan())
}

/// Triangle `v` as seen from `p`: the unit directions to its vertices and
/// the solid angle it subtends (Van Oosterom and Strackee 1983:
/// `tan(omega / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a)`, accurate for
/// small triangles, where `alpha + beta + gamma - pi` cancels).
#[derive(Clone, Copy, Debug)]
pub struct SphericalTriangle {
    pub v: [DVec3; 3],
    pub p: DVec3,
    dirs: [DVec3; 3],
    pub omega: f64,
}

/// What [`SphericalTriangle::for_sampling`] needs of a triangle alone,
/// besides its vertices: the centroid and the longest squared edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleSetup {
    pub centroid: DVec3,
    pub max_edge2: f64,
}

impl TriangleSetup {
    pub fn new(v: [DVec3; 3]) -> TriangleSetup {
        TriangleSetup {
            centroid: (v[0] + v[1] + v[2]) / 3.0,
            max_edge2: (v[1] - v[0])
                .length_squared()
                .max((v[2] - v[1]).length_squared())
                .max((v[0] - v[2]).length_squared()),
        }
    }
}

impl SphericalTriangle {
    pub fn new(v: [DVec3; 3], p: DVec3) -> SphericalTriangle {
        let dirs = v.map(|x| (x - p).normalize_or_zero());
        let [a, b, c] = dirs;
        let num = a.dot(b.cross(c)).abs();
        let den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
        let omega = 2.0 * num.atan2(den);
        SphericalTriangle {
            v,
            p,
            dirs,
            omega: if omega.is_finite() { omega.abs() } else { 0.0 },
        }
    }

    /// Whether light sampling draws this triangle by solid angle (rather
    /// than by area): its solid angle is in the range where the spherical
    /// construction is accurate and pays for itself.
    pub fn use_spherical(&self) -> bool {
        (MIN_SPHERICAL_SAMPLE_AREA..=MAX_SPHERICAL_SAMPLE_AREA).contains(&self.omega)
    }

    /// The triangle `v` seen from `p` if light sampling draws it by solid
    /// angle, `None` if by area: the rule both sides of MIS apply (any
    /// deterministic rule keeps MIS unbiased; this one is about cost).
    /// Triangles small against their distance (every edge under half the
    /// distance to the centroid) are first judged by the small-triangle
    /// estimate `area cos / d^2`, within a factor of about 2.5 of the true
    /// solid angle there: below a quarter of the threshold they are sampled
    /// by area without the exact formula's normalisations and `atan2`.
    /// `cross` is `(v1 - v0) x (v2 - v0)`.
    pub fn for_sampling(v: [DVec3; 3], cross: DVec3, p: DVec3) -> Option<SphericalTriangle> {
        Self::for_sampling_from(v, &TriangleSetup::new(v), cross, p)
    }

    /// [`SphericalTriangle::for_sampling`] with the triangle's own part
    /// computed once ([`TriangleSetup`] of `v`); the same decision and
    /// result.
    pub fn for_sampling_from(
        v: [DVec3; 3],
        t: &TriangleSetup,
        cross: DVec3,
        p: DVec3,
    ) -> Option<SphericalTriangle> {
        let to = t.centroid - p;
        let d2 = to.length_squared();
        let max_edge2 = t.max_edge2;
        if 4.0 * max_edge2 < d2 {
            // 0.5 |cross| |cos| / d^2 = 0.5 |cross . to| / d^3.
            let estimate = 0.5 * cross.dot(to).abs() / (d2 * d2.sqrt());
            if estimate < 0.25 * MIN_SPHERICAL_SAMPLE_AREA {
                return None;
            }
        }
        // The solid angle is `2 atan2(num, den)` (Van Oosterom and
        // Strackee) with `num` and `den` as below on the unnormalised
        // directions; its range test needs no `atan2` and no normalisation,
        // which only the triangles sampled by solid angle then pay for.
        let [a, b, c] = v.map(|x| x - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c)).abs();
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        let (tan_min, tan_max) = spherical_range_tans();
        // atan2(num, den) >= half_min (< pi/2): true for den <= 0.
        let above_min = den <= 0.0 || num >= tan_min * den;
        // atan2(num, den) <= half_max (> pi/2): true for den >= 0, else
        // pi - atan(num / -den) <= half_max.
        let below_max = den >= 0.0 || num >= tan_max * -den;
        if !(above_min && below_max && num.is_finite() && den.is_finite()) {
            return None;
        }
        let s = SphericalTriangle::new(v, p);
        (s.omega > 0.0).then_some(s)
    }

    /// A point drawn uniformly in the solid angle (Arvo 1995, as pbrt-v4's
    /// `SampleSphericalTriangle`), as barycentrics; its density is
    /// `1 / omega` per steradian. The sub-triangle's area `u0 omega` is set
    /// directly (pbrt's `A' + pi` with `A = omega`), so the only
    /// transcendental functions are one `sin_cos`. `None` when the
    /// triangle is seen edge-on or from its own plane.
    pub fn sample(&self, u: [f32; 2]) -> Option<[f32; 3]> {
        let [a, b, c] = self.dirs;
        let n_ab = a.cross(b).normalize_or_zero();
        let n_ca = c.cross(a).normalize_or_zero();
        if n_ab == DVec3::ZERO || n_ca == DVec3::ZERO || self.omega <= 0.0 {
            return None;
        }
        // The angle alpha at vertex a, in [0, pi].
        let cos_alpha = n_ab.dot(-n_ca).clamp(-1.0, 1.0);
        let sin_alpha = (1.0 - cos_alpha * cos_alpha).max(0.0).sqrt();
        // A' + pi, with A' = u0 omega: sin and cos of it are minus those of A'.
        let (sin_ap, cos_ap) = (u[0] as f64 * self.omega).sin_cos();
        let (sin_ap_pi, cos_ap_pi) = (-sin_ap, -cos_ap);
        let sin_phi = sin_ap_pi * cos_alpha - cos_ap_pi * sin_alpha;
        let cos_phi = cos_ap_pi * cos_alpha + sin_ap_pi * sin_alpha;
        let k1 = cos_phi + cos_alpha;
        let k2 = sin_phi - sin_alpha * a.dot(b);
        let mut cos_bp = (k2 + (k2 * cos_phi - k1 * sin_phi) * cos_alpha)
            / ((k2 * sin_phi + k1 * cos_phi) * sin_alpha);
        if !cos_bp.is_finite() {
            cos_bp = 1.0;
        }
        let cos_bp = cos_bp.clamp(-1.0, 1.0);
        let sin_bp = (1.0 - cos_bp * cos_bp).max(0.0).sqrt();
        let cp = cos_bp * a + sin_bp * (c - c.dot(a) * a).normalize_or_zero();
        // Uniform along the arc from b to c'.
        let cos_theta = 1.0 - u[1] as f64 * (1.0 - cp.dot(b));
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let w = cos_theta * b + sin_theta * (cp - cp.dot(b) * b).normalize_or_zero();
        // Where w meets the triangle (Moller-Trumbore), as barycentrics.
        let v = self.v;
        let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
        let s1 = w.cross(e2);
        let divisor = s1.dot(e1);
        if divisor == 0.0 || !divisor.is_finite() {
            return None;
        }
        let s = self.p - v[0];
        let mut b1 = (s.dot(s1) / divisor).clamp(0.0, 1.0);
        let mut b2 = (w.dot(s.cross(e1)) / divisor).clamp(0.0, 1.0);
        if b1 + b2 > 1.0 {
            let sum = b1 + b2;
            b1 /= sum;
            b2 /= sum;
        }
        let bary = [(1.0 - b1 - b2).max(0.0) as f32, b1 as f32, b2 as f32];
        bary.iter().all(|x| x.is_finite()).then_some(bary)
    }
}

/// `cos^s(a)` of the angle `a` between the unit vectors `axis` and `w`,
/// zero beyond 90 degrees. `1 - cos a` is taken as `|axis - w|^2 / 2`,
/// which keeps its relative precision for tiny angles (a dot product in
/// f32 loses it: at s = 1e6 one ulp of `cos a` changes `cos^s` by 6%),
/// and the power as `exp(s ln(1 - (1 - cos a)))`.
pub fn cos_pow_between(sharpness: f32, axis: Vec3, w: Vec3) -> f32 {
    let one_minus_cos = 0.5 * (axis - w).length_squared();
    if one_minus_cos >= 1.0 || !one_minus_cos.is_finite() {
        return 0.0;
    }
    if sharpness == 0.0 {
        return 1.0;
    }
    (sharpness * (-one_minus_cos).ln_1p()).exp()
}

/// [`phong_lobe_pdf`] between the lobe's unit `axis` and the unit `w`,
/// with the precision of [`cos_pow_between`].
pub fn phong_lobe_pdf_between(sharpness: f32, axis: Vec3, w: Vec3) -> f32 {
    (sharpness + 1.0) * (0.5 * std::f32::consts::FRAC_1_PI) * cos_pow_between(sharpness, axis, w)
}

/// `v`, given in the frame whose `z` axis is the unit `n`, in world space.
pub fn to_world(n: Vec3, v: Vec3) -> Vec3 {
    let (t, b) = crate::shading::frame::coordinate_system(n);
    t * v.x + b * v.y + n * v.z
}

/// Veach's power heuristic (beta = 2) for one sample of a strategy with pdf
/// `f` against another with pdf `g`.
pub fn power_heuristic(f: f32, g: f32) -> f32 {
    let (f2, g2) = (f * f, g * g);
    if f2.is_infinite() {
        return 1.0;
    }
    if f2 + g2 > 0.0 {
        f2 / (f2 + g2)
    } else {
        0.0
    }
}

/// The steps of [`r2`]'s two coordinates: 1 / g and 1 / g^2, g the
/// plastic number, in 0.64 fixed point.
pub(crate) const R2_STEPS: [u64; 2] = [0xC13F_A9A9_02A6_328F, 0x91E1_0DA5_C79E_7B1D];

/// Point `k` of Roberts' R2 sequence in `[0, 1)^2`, shifted by `offset`
/// (a Cranley-Patterson rotation) and wrapped: low-discrepancy for every
/// prefix, so any sample count is well stratified.
pub fn r2(k: u32, offset: [f32; 2]) -> [f32; 2] {
    let [a1, a2] = R2_STEPS;
    let k = k as u64;
    let wrap = |a: u64, o: f32| {
        let x = (k.wrapping_mul(a) >> 40) as f32 * (1.0 / (1u64 << 24) as f32) + o;
        let x = x - x.floor();
        // Rounding can give exactly 1.0.
        if x >= 1.0 {
            0.0
        } else {
            x
        }
    };
    [wrap(a1, offset[0]), wrap(a2, offset[1])]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_quarter_is_within_two_ulps_of_the_true_values() {
        let ulp = |v: f64| (v.abs() as f32).max(f32::MIN_POSITIVE) as f64 * f32::EPSILON as f64;
        let n = 200_000;
        for k in 0..=n {
            let x = (-std::f32::consts::FRAC_PI_4) * (1.0 - 2.0 * k as f32 / n as f32);
            let (s, c) = sin_cos_quarter(x);
            let (ts, tc) = (x as f64).sin_cos();
            assert!((s as f64 - ts).abs() <= 2.0 * ulp(ts), "sin {x}: {s} {ts}");
            assert!((c as f64 - tc).abs() <= 2.0 * ulp(tc), "cos {x}: {c} {tc}");
        }
        assert_eq!(sin_cos_quarter(0.0), (0.0, 1.0));
    }

    #[test]
    fn streams_are_deterministic_and_distinct() {
        let a: Vec<u32> = (0..4)
            .map(|_| Rng::for_sample(1, 2, 3).next_u32())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut x = Rng::for_sample(1, 2, 3);
        let mut y = Rng::for_sample(1, 3, 3);
        let mut z = Rng::for_sample(2, 2, 3);
        let mut w = Rng::for_sample(1, 2, 4);
        let xs: Vec<u32> = (0..8).map(|_| x.next_u32()).collect();
        for other in [&mut y, &mut z, &mut w] {
            let os: Vec<u32> = (0..8).map(|_| other.next_u32()).collect();
            assert_ne!(xs, os);
        }
    }

    #[test]
    fn uniform_is_in_unit_interval_with_the_right_mean() {
        let mut r = Rng::new(3, 4);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.01);
    }

    #[test]
    fn triangle_samples_are_barycentric() {
        let mut r = Rng::new(0, 0);
        let mut mean = [0.0f64; 3];
        for _ in 0..30_000 {
            let b = sample_uniform_triangle(r.uniform2());
            assert!(b.iter().all(|x| (0.0..=1.0).contains(x)));
            assert!((b.iter().sum::<f32>() - 1.0).abs() < 1e-6);
            for i in 0..3 {
                mean[i] += b[i] as f64 / 30_000.0;
            }
        }
        // Uniform on the triangle: every barycentric has mean 1/3.
        assert!(
            mean.iter().all(|m| (m - 1.0 / 3.0).abs() < 0.01),
            "{mean:?}"
        );
    }

    /// Lambert's formula: the projected solid angle of a polygon seen from
    /// the origin onto the plane with normal `n`, `1/2 sum theta_i n . u_i`
    /// (u_i the unit normal of the plane through the origin and edge i).
    fn projected_solid_angle(v: [DVec3; 3], n: DVec3) -> f64 {
        let mut sum = 0.0;
        for i in 0..3 {
            let (a, b) = (v[i].normalize(), v[(i + 1) % 3].normalize());
            let theta = a.dot(b).clamp(-1.0, 1.0).acos();
            sum += theta * n.dot(a.cross(b).normalize());
        }
        0.5 * sum.abs()
    }

    #[test]
    fn spherical_triangle_samples_are_uniform_in_solid_angle() {
        let p = DVec3::ZERO;
        for v in [
            [
                DVec3::new(-1.0, 1.0, -1.0),
                DVec3::new(1.0, 1.0, -1.0),
                DVec3::new(0.5, 1.0, 1.5),
            ],
            [
                DVec3::new(0.2, 0.3, 0.5),
                DVec3::new(3.0, 0.2, 0.4),
                DVec3::new(0.1, 2.0, 0.3),
            ],
            [
                DVec3::new(1.2, 1.0, -1.0),
                DVec3::new(3.2, 1.0, -1.0),
                DVec3::new(3.2, 1.0, 1.0),
            ],
            [
                DVec3::new(1.2, 1.0, -1.0),
                DVec3::new(3.2, 1.0, 1.0),
                DVec3::new(1.2, 1.0, 1.0),
            ],
        ] {
            let sph = SphericalTriangle::new(v, p);
            let omega = sph.omega;
            assert!(sph.use_spherical(), "{omega}");
            // E[cos / pdf] = projected solid angle (normal +z... any n).
            let n = DVec3::Y;
            let mut rng = Rng::new(7, 0);
            let count = 200_000;
            let mut sum = 0.0f64;
            for _ in 0..count {
                let b = sph.sample(rng.uniform2()).unwrap();
                let q = b[0] as f64 * v[0] + b[1] as f64 * v[1] + b[2] as f64 * v[2];
                sum += n.dot(q.normalize()).max(0.0) * omega;
            }
            let est = sum / count as f64;
            let want = projected_solid_angle(v, n);
            assert!(
                (est - want).abs() < 0.005 * want,
                "{est} vs {want} (omega {omega})"
            );
        }
    }

    #[test]
    fn cdf_sampling_picks_by_probability() {
        let cdf = [0.25f32, 0.25, 1.0];
        let pick = |u| sample_cdf(3, |i| cdf[i], u).unwrap();
        assert_eq!(pick(0.0), (0, 0.25));
        assert_eq!(pick(0.2499), (0, 0.25));
        // The zero-probability entry 1 is never chosen.
        assert_eq!(pick(0.25), (2, 0.75));
        assert_eq!(pick(0.999_999), (2, 0.75));
        assert!(sample_cdf(0, |_| 1.0, 0.5).is_none());
    }
}
