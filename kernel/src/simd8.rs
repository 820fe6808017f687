//! Eight lanes of `f32` arithmetic (AVX2) for the code that works across
//! rays or samples ([`crate::lights::lanes`], the diffuse continuation in
//! [`crate::render::path`]): vectors of eight 3-vectors and the few
//! operations it needs, each the same IEEE operation in the same order as
//! the scalar (glam) code it replaces, so that results agree bit for bit.
//!
//! Every function here must be inlined into a function compiled with AVX2
//! (`#[target_feature(enable = "avx2")]`), on a CPU that has it.

use std::arch::x86_64::*;

/// Lanes per vector.
pub(crate) const W: usize = 8;

/// All bits set: a lane mask's `true`, as an `f32`.
pub(crate) const ONES: f32 = f32::from_bits(u32::MAX);

/// Eight `f32` lanes of a vector quantity.
#[derive(Clone, Copy)]
pub(crate) struct V3 {
    pub x: __m256,
    pub y: __m256,
    pub z: __m256,
}

impl V3 {
    #[inline(always)]
    pub(crate) unsafe fn load(v: &[[f32; W]; 3]) -> V3 {
        V3 {
            x: _mm256_loadu_ps(v[0].as_ptr()),
            y: _mm256_loadu_ps(v[1].as_ptr()),
            z: _mm256_loadu_ps(v[2].as_ptr()),
        }
    }
    #[inline(always)]
    pub(crate) unsafe fn add(self, o: V3) -> V3 {
        V3 {
            x: _mm256_add_ps(self.x, o.x),
            y: _mm256_add_ps(self.y, o.y),
            z: _mm256_add_ps(self.z, o.z),
        }
    }
    #[inline(always)]
    pub(crate) unsafe fn sub(self, o: V3) -> V3 {
        V3 {
            x: _mm256_sub_ps(self.x, o.x),
            y: _mm256_sub_ps(self.y, o.y),
            z: _mm256_sub_ps(self.z, o.z),
        }
    }
    #[inline(always)]
    pub(crate) unsafe fn mul(self, o: V3) -> V3 {
        V3 {
            x: _mm256_mul_ps(self.x, o.x),
            y: _mm256_mul_ps(self.y, o.y),
            z: _mm256_mul_ps(self.z, o.z),
        }
    }
    /// Every component times `s` (`s * v` or `v * s`, the same in IEEE).
    #[inline(always)]
    pub(crate) unsafe fn scale(self, s: __m256) -> V3 {
        V3 {
            x: _mm256_mul_ps(self.x, s),
            y: _mm256_mul_ps(self.y, s),
            z: _mm256_mul_ps(self.z, s),
        }
    }
    #[inline(always)]
    pub(crate) unsafe fn div(self, s: __m256) -> V3 {
        V3 {
            x: _mm256_div_ps(self.x, s),
            y: _mm256_div_ps(self.y, s),
            z: _mm256_div_ps(self.z, s),
        }
    }
    /// `(x x' + y y') + z z'`, as glam's `dot`.
    #[inline(always)]
    pub(crate) unsafe fn dot(self, o: V3) -> __m256 {
        _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(self.x, o.x), _mm256_mul_ps(self.y, o.y)),
            _mm256_mul_ps(self.z, o.z),
        )
    }
    #[inline(always)]
    pub(crate) unsafe fn neg(self) -> V3 {
        let m = _mm256_set1_ps(-0.0);
        V3 {
            x: _mm256_xor_ps(self.x, m),
            y: _mm256_xor_ps(self.y, m),
            z: _mm256_xor_ps(self.z, m),
        }
    }
    #[inline(always)]
    pub(crate) unsafe fn abs(self) -> V3 {
        V3 {
            x: abs(self.x),
            y: abs(self.y),
            z: abs(self.z),
        }
    }
    /// Lanes where every component is finite.
    #[inline(always)]
    pub(crate) unsafe fn finite(self) -> __m256 {
        _mm256_and_ps(
            _mm256_and_ps(finite(self.x), finite(self.y)),
            finite(self.z),
        )
    }
    /// `max(v, 0)` per component, as glam's `max(Vec3::ZERO)` (zero for NaN).
    #[inline(always)]
    pub(crate) unsafe fn max0(self) -> V3 {
        let z = _mm256_setzero_ps();
        V3 {
            x: _mm256_max_ps(self.x, z),
            y: _mm256_max_ps(self.y, z),
            z: _mm256_max_ps(self.z, z),
        }
    }
    /// The lanes, component by component.
    #[inline(always)]
    pub(crate) unsafe fn lanes(self) -> [[f32; W]; 3] {
        let mut a = [[0.0f32; W]; 3];
        _mm256_storeu_ps(a[0].as_mut_ptr(), self.x);
        _mm256_storeu_ps(a[1].as_mut_ptr(), self.y);
        _mm256_storeu_ps(a[2].as_mut_ptr(), self.z);
        a
    }
}

/// `|v|` lane by lane (the sign bit cleared, as `f32::abs`).
#[inline(always)]
pub(crate) unsafe fn abs(v: __m256) -> __m256 {
    _mm256_andnot_ps(_mm256_set1_ps(-0.0), v)
}

/// Lanes where `v` is finite (not infinite, not NaN).
#[inline(always)]
pub(crate) unsafe fn finite(v: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_LT_OQ>(abs(v), _mm256_set1_ps(f32::INFINITY))
}

#[inline(always)]
pub(crate) unsafe fn gt(a: __m256, b: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_GT_OQ>(a, b)
}

#[inline(always)]
pub(crate) unsafe fn lt(a: __m256, b: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_LT_OQ>(a, b)
}

#[inline(always)]
pub(crate) unsafe fn le(a: __m256, b: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_LE_OQ>(a, b)
}

#[inline(always)]
pub(crate) unsafe fn eq(a: __m256, b: __m256) -> __m256 {
    _mm256_cmp_ps::<_CMP_EQ_OQ>(a, b)
}

#[inline(always)]
pub(crate) unsafe fn and(a: __m256, b: __m256) -> __m256 {
    _mm256_and_ps(a, b)
}

#[inline(always)]
pub(crate) unsafe fn or(a: __m256, b: __m256) -> __m256 {
    _mm256_or_ps(a, b)
}

#[inline(always)]
pub(crate) unsafe fn not(a: __m256) -> __m256 {
    _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1)))
}

/// `f(lo, hi)` on the two `f64` halves of eight `f32` lanes, rounded back.
#[inline(always)]
pub(crate) unsafe fn low(v: __m256) -> __m256d {
    _mm256_cvtps_pd(_mm256_castps256_ps128(v))
}

#[inline(always)]
pub(crate) unsafe fn high(v: __m256) -> __m256d {
    _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v))
}

#[inline(always)]
pub(crate) unsafe fn narrow(lo: __m256d, hi: __m256d) -> __m256 {
    _mm256_set_m128(_mm256_cvtpd_ps(hi), _mm256_cvtpd_ps(lo))
}

/// `v` moved one ulp the way `o` points, per lane: `next_float_up` for
/// `o > 0`, `next_float_down` for `o < 0`, `v` otherwise (as
/// `offset_ray_origin`'s loop).
#[inline(always)]
pub(crate) unsafe fn nudge(v: __m256, o: __m256) -> __m256 {
    let zero = _mm256_setzero_ps();
    let up = gt(o, zero);
    let down = gt(zero, o);
    let pos = gt(v, zero);
    let neg = gt(zero, v);
    // Away from zero (bits + 1), except from an infinity already there;
    // toward zero (bits - 1). NaN compares false everywhere and stays.
    let away = and(or(and(pos, up), and(neg, down)), finite(v));
    let toward = or(and(neg, up), and(pos, down));
    let stepped = _mm256_add_epi32(
        _mm256_sub_epi32(_mm256_castps_si256(v), _mm256_castps_si256(away)),
        _mm256_castps_si256(toward),
    );
    // From either zero: the smallest number of the offset's sign.
    let from_zero = _mm256_or_si256(
        _mm256_and_si256(_mm256_castps_si256(down), _mm256_set1_epi32(i32::MIN)),
        _mm256_set1_epi32(1),
    );
    let at_zero = _mm256_castps_si256(and(eq(v, zero), or(up, down)));
    _mm256_castsi256_ps(_mm256_or_si256(
        _mm256_and_si256(at_zero, from_zero),
        _mm256_andnot_si256(at_zero, stepped),
    ))
}

/// `offset_ray_origin(p, err, n, w)` in lanes.
#[inline(always)]
pub(crate) unsafe fn offset(p: V3, err: V3, n: V3, w: V3) -> V3 {
    let d = n.abs().dot(err);
    let o = n.scale(d);
    let flip = gt(_mm256_setzero_ps(), w.dot(n));
    let o = V3 {
        x: _mm256_blendv_ps(o.x, o.neg().x, flip),
        y: _mm256_blendv_ps(o.y, o.neg().y, flip),
        z: _mm256_blendv_ps(o.z, o.neg().z, flip),
    };
    let po = p.add(o);
    V3 {
        x: nudge(po.x, o.x),
        y: nudge(po.y, o.y),
        z: nudge(po.z, o.z),
    }
}

#[inline(always)]
pub(crate) unsafe fn load8(a: &[f32; W]) -> __m256 {
    _mm256_loadu_ps(a.as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::offset_ray_origin;
    use crate::sampling::Rng;
    use glam::Vec3;

    /// [`offset`] in lanes is `offset_ray_origin` bit for bit (any NaN
    /// the same NaN), for offsets of every sign and size and points at
    /// zero, subnormal, huge and infinite values, with axis-aligned normals
    /// (offsets exactly zero on two axes) among them.
    #[test]
    fn lane_offset_is_the_scalar_offset() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let specials = [
            0.0f32,
            -0.0,
            1.0,
            -1.0,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            -f32::from_bits(1),
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let mut rng = Rng::new(11, 12);
        let pick = |rng: &mut Rng| {
            let r = rng.next_u32();
            match r % 4 {
                0 => specials[(r >> 8) as usize % specials.len()],
                1 => f32::from_bits(rng.next_u32()),
                _ => (rng.uniform() - 0.5) * 10f32.powi((r >> 8) as i32 % 20 - 10),
            }
        };
        for _ in 0..25_000 {
            let mut lanes = [[[0.0f32; W]; 3]; 4];
            let mut want = [Vec3::ZERO; W];
            for (i, w) in want.iter_mut().enumerate() {
                let v: [Vec3; 4] = std::array::from_fn(|_| {
                    Vec3::new(pick(&mut rng), pick(&mut rng), pick(&mut rng))
                });
                let n = if rng.uniform() < 0.3 {
                    [Vec3::X, Vec3::NEG_Y, Vec3::Z][rng.next_u32() as usize % 3]
                } else {
                    v[2]
                };
                let (p, err, dir) = (v[0], v[1].abs(), v[3]);
                *w = offset_ray_origin(p, err, n, dir);
                for (k, x) in [p, err, n, dir].iter().enumerate() {
                    for a in 0..3 {
                        lanes[k][a][i] = x[a];
                    }
                }
            }
            // Safety: AVX2 was detected above.
            let got = unsafe { offset_lanes(&lanes) };
            for (i, w) in want.iter().enumerate() {
                for a in 0..3 {
                    let (x, y) = (w[a], got[a][i]);
                    let same = x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
                    assert!(same, "lane {i} axis {a}: {x:e} vs {y:e} ({w:?})");
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    unsafe fn offset_lanes(l: &[[[f32; W]; 3]; 4]) -> [[f32; W]; 3] {
        offset(
            V3::load(&l[0]),
            V3::load(&l[1]),
            V3::load(&l[2]),
            V3::load(&l[3]),
        )
        .lanes()
    }
}
