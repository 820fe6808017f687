//! Rays and everything that intersects them.
//!
//! - [`triangle`]: the watertight ray/triangle test (Woop, Benthin and Wald
//!   2013, as pbrt-v4's `IntersectTriangle`) and the hit point with a
//!   conservative error bound.
//! - [`spawn`]: pbrt-v4's `OffsetRayOrigin` and `SpawnRayTo`, so that rays
//!   leaving a surface can never re-hit it at any scene scale, without an
//!   epsilon constant.
//! - [`accel`]: the [`Intersector`] trait with a linear intersector and a
//!   traversal of the compiler's binary BVH, both giving the same closest hit
//!   (ties broken by the lowest triangle index) and an any-hit query for
//!   shadow rays.
//! - [`bvh4`]: traversal of the 4-wide BVH with SIMD child-box tests
//!   (SSE4.1 or AVX2 when the CPU has them, scalar otherwise), the same hits.
//! - [`flat`]: scenes of a few triangles without a tree, every triangle
//!   tested sixteen at a time in SIMD lanes, the same hits.
//!
//! All ray arithmetic is `f32`, as the blob stores it; error bounds follow
//! pbrt-v4's `gamma(n)` analysis.

pub mod accel;
pub mod bvh4;
pub mod flat;
pub mod spawn;
pub mod triangle;

pub use accel::{Accel, BvhIntersector, Coherent, Hit, Intersector, LinearIntersector, OneAtATime};
pub use bvh4::{Bvh4Intersector, Bvh4QIntersector, Bvh8QIntersector, Simd};
pub use flat::{flat_available, FlatIntersector, FLAT_UPTO};
pub use spawn::{offset_ray_origin, spawn_ray, spawn_ray_to, spawn_ray_to_point, SHADOW_EPSILON};
pub use triangle::{hit_point, intersect_sheared, intersect_triangle, ShearedRay, TriHit};

use glam::Vec3;

/// A ray `o + t d`, `t` in `[0, t_max]` as the query gives it. `d` need not be
/// unit length (shadow rays use `d = target - origin` and `t_max < 1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
}

impl Ray {
    pub fn new(o: Vec3, d: Vec3) -> Ray {
        Ray { o, d }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + t * self.d
    }
}

/// Half the distance between 1 and the next `f32` (pbrt's `MachineEpsilon`).
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// pbrt's `gamma(n) = n eps / (1 - n eps)`: bounds the relative error of `n`
/// chained floating-point operations.
pub const fn gamma(n: i32) -> f32 {
    (n as f32 * MACHINE_EPSILON) / (1.0 - n as f32 * MACHINE_EPSILON)
}

/// The smallest `f32` greater than `v` (`v` itself for +inf and NaN).
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    f32::from_bits(if v >= 0.0 { bits + 1 } else { bits - 1 })
}

/// The largest `f32` smaller than `v` (`v` itself for -inf and NaN).
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 || v.is_nan() {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    f32::from_bits(if v > 0.0 { bits - 1 } else { bits + 1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_steps_one_ulp() {
        assert!(next_float_up(1.0) > 1.0);
        assert_eq!(next_float_up(1.0), 1.0 + f32::EPSILON);
        assert!(next_float_down(1.0) < 1.0);
        assert!(next_float_up(0.0) > 0.0);
        assert!(next_float_up(-0.0) > 0.0);
        assert!(next_float_down(0.0) < 0.0);
        assert!(next_float_up(-1.0) > -1.0);
        assert!(next_float_down(-1.0) < -1.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(next_float_down(f32::NEG_INFINITY), f32::NEG_INFINITY);
    }
}
