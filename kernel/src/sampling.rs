//! Random numbers and the small sampling routines the renderers need.
//!
//! Every (seed, pixel, sample) triple gets its own PCG32 stream
//! ([`Rng::for_sample`]), so an image does not depend on how pixels are
//! spread over threads.

use glam::Vec3;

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
        let key = mix64(mix64(seed) ^ pixel);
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
    let (r, theta) = if ox == 0.0 && oy == 0.0 {
        (0.0, 0.0)
    } else if ox.abs() > oy.abs() {
        (ox, std::f32::consts::FRAC_PI_4 * (oy / ox))
    } else {
        (
            oy,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (ox / oy),
        )
    };
    let (x, y) = (r * theta.cos(), r * theta.sin());
    Vec3::new(x, y, (1.0 - x * x - y * y).max(0.0).sqrt())
}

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

/// Point `k` of Roberts' R2 sequence in `[0, 1)^2`, shifted by `offset`
/// (a Cranley-Patterson rotation) and wrapped: low-discrepancy for every
/// prefix, so any sample count is well stratified.
pub fn r2(k: u32, offset: [f32; 2]) -> [f32; 2] {
    // 1 / g and 1 / g^2, g the plastic number, in 0.64 fixed point.
    const A1: u64 = 0xC13F_A9A9_02A6_328F;
    const A2: u64 = 0x91E1_0DA5_C79E_7B1D;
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
    [wrap(A1, offset[0]), wrap(A2, offset[1])]
}

#[cfg(test)]
mod tests {
    use super::*;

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
