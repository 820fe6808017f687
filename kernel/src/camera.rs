//! The pinhole camera (SEMANTICS §8).
//!
//! The manifest's camera is already solved (auto placement done by the
//! compiler): an eye, the unit basis forward/right/up and the full vertical
//! field of view. Pixel (0, 0) is the top-left; pixel (i, j) covers
//! `[i, i+1] x [j, j+1]` of the image plane, so its centre is
//! `(i + 0.5, j + 0.5)`.

use crate::geometry::Ray;
use crate::sampling::r2;
use glam::{DVec3, Vec3};

/// One camera sample: its pixel, the pixel's R2 rotation, and its index
/// among the pixel's samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSample {
    pub x: u32,
    pub y: u32,
    pub offset: [f32; 2],
    pub k: u32,
}

/// Generates primary rays.
#[derive(Clone, Copy, Debug)]
pub struct PinholeCamera {
    eye: Vec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// tan(fov_y / 2).
    tan_half: f64,
    /// width / height.
    aspect: f64,
    width: u32,
    height: u32,
}

impl PinholeCamera {
    pub fn new(c: &formats::Camera) -> PinholeCamera {
        let v = |a: [f32; 3]| Vec3::from_array(a).as_dvec3();
        PinholeCamera {
            eye: Vec3::from_array(c.eye),
            forward: v(c.forward),
            right: v(c.right),
            up: v(c.up),
            tan_half: (c.fov_y_deg as f64 * 0.5).to_radians().tan(),
            aspect: c.width as f64 / c.height as f64,
            width: c.width,
            height: c.height,
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The ray through the image-plane point `(x, y)` in pixel units
    /// (`(0, 0)` the top-left corner, `(width, height)` the bottom-right),
    /// with a unit direction.
    pub fn ray(&self, x: f64, y: f64) -> Ray {
        let (w, h) = (self.width as f64, self.height as f64);
        let sx = (2.0 * x / w - 1.0) * self.aspect * self.tan_half;
        let sy = (1.0 - 2.0 * y / h) * self.tan_half;
        let d = (self.forward + sx * self.right + sy * self.up).normalize();
        Ray::new(self.eye, d.as_vec3())
    }

    /// The ray through the centre of pixel `(i, j)`.
    pub fn pixel_centre_ray(&self, i: u32, j: u32) -> Ray {
        self.ray(i as f64 + 0.5, j as f64 + 0.5)
    }

    /// The ray of sample `s`: through point `s.k` of the R2 sequence
    /// rotated by `s.offset` within the pixel where `jitter`, else through
    /// its centre.
    pub fn sample_ray(&self, s: &CameraSample, jitter: bool) -> Ray {
        if jitter {
            let j = r2(s.k, s.offset);
            self.ray(s.x as f64 + j[0] as f64, s.y as f64 + j[1] as f64)
        } else {
            self.pixel_centre_ray(s.x, s.y)
        }
    }

    /// [`PinholeCamera::sample_ray`] of every sample, into `out`
    /// (replaced): eight at a time in AVX2 lanes where the CPU has them,
    /// with the same operations, so the same rays bit for bit.
    pub fn rays(&self, samples: &[CameraSample], jitter: bool, out: &mut Vec<Ray>) {
        out.clear();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // Safety: AVX2 is checked just above.
            return unsafe { x86::rays(self, samples, jitter, out) };
        }
        out.extend(samples.iter().map(|s| self.sample_ray(s, jitter)));
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{CameraSample, PinholeCamera};
    use crate::geometry::Ray;
    use crate::sampling::R2_STEPS;
    use crate::simd8::W;
    use glam::Vec3;
    use std::arch::x86_64::*;

    /// See [`PinholeCamera::rays`].
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn rays(
        cam: &PinholeCamera,
        samples: &[CameraSample],
        jitter: bool,
        out: &mut Vec<Ray>,
    ) {
        for chunk in samples.chunks(W) {
            // A short last chunk repeats its first sample.
            let at = |i: usize| chunk.get(i).unwrap_or(&chunk[0]);
            let (mut x, mut y, mut k) = ([0i32; W], [0i32; W], [0u32; W]);
            let mut o = [[0.0f32; W]; 2];
            for i in 0..W {
                let s = at(i);
                (x[i], y[i], k[i]) = (s.x as i32, s.y as i32, s.k);
                (o[0][i], o[1][i]) = (s.offset[0], s.offset[1]);
            }
            let (jx, jy) = if jitter {
                let k = _mm256_loadu_si256(k.as_ptr().cast());
                (
                    r2_lane(k, R2_STEPS[0], _mm256_loadu_ps(o[0].as_ptr())),
                    r2_lane(k, R2_STEPS[1], _mm256_loadu_ps(o[1].as_ptr())),
                )
            } else {
                (_mm256_set1_ps(0.5), _mm256_set1_ps(0.5))
            };
            let mut d = [[0.0f32; W]; 3];
            for h in 0..2 {
                let px = _mm256_add_pd(
                    _mm256_cvtepi32_pd(_mm_loadu_si128(x.as_ptr().add(4 * h).cast())),
                    _mm256_cvtps_pd(half(jx, h)),
                );
                let py = _mm256_add_pd(
                    _mm256_cvtepi32_pd(_mm_loadu_si128(y.as_ptr().add(4 * h).cast())),
                    _mm256_cvtps_pd(half(jy, h)),
                );
                let dir = direction(cam, px, py);
                for (a, v) in dir.iter().enumerate() {
                    _mm_storeu_ps(d[a].as_mut_ptr().add(4 * h), _mm256_cvtpd_ps(*v));
                }
            }
            out.extend(
                (0..chunk.len()).map(|i| Ray::new(cam.eye, Vec3::new(d[0][i], d[1][i], d[2][i]))),
            );
        }
    }

    /// `PinholeCamera::ray`'s direction for four points of the image
    /// plane, operation for operation (in `f64`).
    #[inline(always)]
    unsafe fn direction(cam: &PinholeCamera, x: __m256d, y: __m256d) -> [__m256d; 3] {
        let c = _mm256_set1_pd;
        let (w, h) = (cam.width as f64, cam.height as f64);
        let two = c(2.0);
        let sx = _mm256_mul_pd(
            _mm256_mul_pd(
                _mm256_sub_pd(_mm256_div_pd(_mm256_mul_pd(two, x), c(w)), c(1.0)),
                c(cam.aspect),
            ),
            c(cam.tan_half),
        );
        let sy = _mm256_mul_pd(
            _mm256_sub_pd(c(1.0), _mm256_div_pd(_mm256_mul_pd(two, y), c(h))),
            c(cam.tan_half),
        );
        let (f, r, u) = (cam.forward, cam.right, cam.up);
        let d = [
            axis(f.x, r.x, u.x, sx, sy),
            axis(f.y, r.y, u.y, sx, sy),
            axis(f.z, r.z, u.z, sx, sy),
        ];
        // normalize: d * (1 / sqrt((x x + y y) + z z)).
        let dot = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(d[0], d[0]), _mm256_mul_pd(d[1], d[1])),
            _mm256_mul_pd(d[2], d[2]),
        );
        let recip = _mm256_div_pd(c(1.0), _mm256_sqrt_pd(dot));
        [
            _mm256_mul_pd(d[0], recip),
            _mm256_mul_pd(d[1], recip),
            _mm256_mul_pd(d[2], recip),
        ]
    }

    /// One component of `forward + sx right + sy up`, in glam's order.
    #[inline(always)]
    unsafe fn axis(f: f64, r: f64, u: f64, sx: __m256d, sy: __m256d) -> __m256d {
        let c = _mm256_set1_pd;
        _mm256_add_pd(
            _mm256_add_pd(c(f), _mm256_mul_pd(sx, c(r))),
            _mm256_mul_pd(sy, c(u)),
        )
    }

    /// Lanes `4 h .. 4 h + 4` of `v`.
    #[inline(always)]
    unsafe fn half(v: __m256, h: usize) -> __m128 {
        if h == 0 {
            _mm256_castps256_ps128(v)
        } else {
            _mm256_extractf128_ps::<1>(v)
        }
    }

    /// The top 24 bits of `k a mod 2^64` for four `k` (`a` as its low and
    /// high 32 bits in each 64-bit lane).
    #[inline(always)]
    unsafe fn top24(k: __m128i, lo: __m256i, hi: __m256i) -> __m256i {
        let k = _mm256_cvtepu32_epi64(k);
        let p = _mm256_add_epi64(
            _mm256_mul_epu32(k, lo),
            _mm256_slli_epi64::<32>(_mm256_mul_epu32(k, hi)),
        );
        _mm256_srli_epi64::<40>(p)
    }

    /// One coordinate of `r2(k, offset)` for eight `k`: the top 24 bits of
    /// `k a mod 2^64` as a fraction, plus the offset, wrapped into
    /// `[0, 1)` as `r2` does it.
    #[inline(always)]
    unsafe fn r2_lane(k: __m256i, a: u64, o: __m256) -> __m256 {
        let (lo, hi) = (
            _mm256_set1_epi64x((a & 0xffff_ffff) as i64),
            _mm256_set1_epi64x((a >> 32) as i64),
        );
        let (t0, t1) = (
            top24(_mm256_castsi256_si128(k), lo, hi),
            top24(_mm256_extracti128_si256::<1>(k), lo, hi),
        );
        // The low halves of the eight 64-bit lanes, in order.
        let even = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
        let t = _mm256_permute2x128_si256::<0x20>(
            _mm256_permutevar8x32_epi32(t0, even),
            _mm256_permutevar8x32_epi32(t1, even),
        );
        let scale = _mm256_set1_ps(1.0 / (1u64 << 24) as f32);
        let x = _mm256_add_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(t), scale), o);
        let x = _mm256_sub_ps(x, _mm256_floor_ps(x));
        // Rounding can give exactly 1.0.
        let one = _mm256_cmp_ps::<_CMP_GE_OQ>(x, _mm256_set1_ps(1.0));
        _mm256_andnot_ps(one, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(w: u32, h: u32, fov: f32) -> PinholeCamera {
        PinholeCamera::new(&formats::Camera {
            eye: [1.0, 2.0, 3.0],
            forward: [0.0, 0.0, -1.0],
            right: [1.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_deg: fov,
            width: w,
            height: h,
        })
    }

    /// The rays made eight at a time (where the CPU has the lanes) are
    /// `sample_ray`'s bit for bit, jittered or not, for cameras of odd
    /// shapes, pixels anywhere on them, sample indices from 0 to 2^32 - 1
    /// and rotations near 0 and 1, in batches of any length.
    #[test]
    fn rays_in_lanes_equal_rays_one_by_one() {
        let mut rng = crate::sampling::Rng::new(4, 4);
        for (w, h, fov) in [(256, 256, 39.3), (7, 3, 120.0), (1920, 1080, 1.0)] {
            let mut c = cam(w, h, fov as f32);
            c.forward = DVec3::new(0.3, -0.2, 0.9).normalize();
            c.right = c.forward.cross(DVec3::Y).normalize();
            c.up = c.right.cross(c.forward);
            for n in [1, 7, 8, 9, 100] {
                let samples: Vec<CameraSample> = (0..n)
                    .map(|i| {
                        let u = rng.uniform();
                        CameraSample {
                            x: rng.next_u32() % w,
                            y: rng.next_u32() % h,
                            offset: [[u, 1.0 - f32::EPSILON / 2.0, 0.0][i % 3], rng.uniform()],
                            k: [i as u32, u32::MAX - i as u32, rng.next_u32()][i % 3],
                        }
                    })
                    .collect();
                for jitter in [true, false] {
                    let mut got = vec![];
                    c.rays(&samples, jitter, &mut got);
                    let want: Vec<Ray> = samples.iter().map(|s| c.sample_ray(s, jitter)).collect();
                    let bits = |r: &[Ray]| {
                        r.iter()
                            .flat_map(|r| [r.o, r.d])
                            .flat_map(|v| v.to_array().map(f32::to_bits))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(
                        bits(&got),
                        bits(&want),
                        "{w}x{h}, {n} samples, jitter {jitter}"
                    );
                }
            }
        }
    }

    #[test]
    fn centre_pixel_looks_forward_and_corners_follow_the_fov() {
        let c = cam(3, 3, 90.0);
        let r = c.pixel_centre_ray(1, 1);
        assert_eq!(r.o, Vec3::new(1.0, 2.0, 3.0));
        assert!((r.d - Vec3::NEG_Z).length() < 1e-7);
        // The top edge of the image is fov/2 = 45 degrees above the axis.
        let top = c.ray(1.5, 0.0);
        assert!((top.d - Vec3::new(0.0, 1.0, -1.0).normalize()).length() < 1e-6);
        // Pixel (0, 0) is top-left: up and to the left.
        let tl = c.pixel_centre_ray(0, 0);
        assert!(tl.d.x < 0.0 && tl.d.y > 0.0);
    }

    #[test]
    fn horizontal_fov_follows_the_aspect_ratio() {
        // 2:1 image with a 90 degree vertical fov: the right edge is at
        // tan = 2 from the axis.
        let c = cam(200, 100, 90.0);
        let right = c.ray(200.0, 50.0);
        assert!((right.d - Vec3::new(2.0, 0.0, -1.0).normalize()).length() < 1e-6);
    }
}
