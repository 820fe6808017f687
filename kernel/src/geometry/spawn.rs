//! Rays that leave a surface: pbrt-v4's `OffsetRayOrigin` and `SpawnRayTo`.
//!
//! A hit point carries a conservative bound on its floating-point error
//! ([`super::hit_point`]). The origin of a ray leaving the surface is pushed
//! along the geometric normal just past that error box, to the side the ray
//! leaves by, then rounded one ulp further away. The spawned ray therefore
//! starts strictly on its side of the surface and cannot re-hit it, at any
//! scale, without an epsilon constant. Shadow rays to another surface point
//! offset both ends.

use super::{next_float_down, next_float_up, Ray};
use glam::Vec3;

/// Shadow rays `origin -> target` are tested for `t` in `(0, 1 - SHADOW_EPSILON)`
/// (pbrt-v4's `ShadowEpsilon`), so that the target itself is never an occluder.
pub const SHADOW_EPSILON: f32 = 1e-4;

/// Moves `p` (with per-axis error bound `err`) off the surface with unit
/// geometric normal `n`, to the side that `w` points to.
pub fn offset_ray_origin(p: Vec3, err: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(err);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_float_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_float_down(po[i]);
        }
    }
    po
}

/// A ray leaving the surface point `(p, err, n)` in direction `d`.
pub fn spawn_ray(p: Vec3, err: Vec3, n: Vec3, d: Vec3) -> Ray {
    Ray::new(offset_ray_origin(p, err, n, d), d)
}

/// A ray from the surface point `(p, err, n)` to an exact point `target`
/// (a point light): `t = 1` at the target.
pub fn spawn_ray_to_point(p: Vec3, err: Vec3, n: Vec3, target: Vec3) -> Ray {
    let o = offset_ray_origin(p, err, n, target - p);
    Ray::new(o, target - o)
}

/// A ray between two surface points, both ends offset off their surfaces
/// (pbrt-v4's `SpawnRayTo(Interaction)`): `t = 1` at the offset target.
pub fn spawn_ray_to(p: Vec3, err: Vec3, n: Vec3, q: Vec3, q_err: Vec3, q_n: Vec3) -> Ray {
    let from = offset_ray_origin(p, err, n, q - p);
    let to = offset_ray_origin(q, q_err, q_n, from - q);
    Ray::new(from, to - from)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{hit_point, intersect_triangle};
    use crate::sampling::{sample_uniform_sphere, Rng};

    /// Rays spawned from a hit point never re-hit the triangle they leave,
    /// at every scale from 1e-4 to 1e6, for points anywhere in a large range.
    #[test]
    fn spawned_rays_do_not_re_hit_their_surface() {
        let mut rng = Rng::new(5, 9);
        for scale in [1e-4f32, 1e-2, 1.0, 1e2, 1e4, 1e6] {
            for _ in 0..2000 {
                let centre =
                    (Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5) * 10.0 * scale;
                let p0 = centre + sample_uniform_sphere(rng.uniform(), rng.uniform()) * scale;
                let p1 = centre + sample_uniform_sphere(rng.uniform(), rng.uniform()) * scale;
                let p2 = centre + sample_uniform_sphere(rng.uniform(), rng.uniform()) * scale;
                let ng = (p1 - p0).cross(p2 - p0);
                if ng.length_squared() == 0.0 || !ng.normalize().is_finite() {
                    continue;
                }
                let ng = ng.normalize();
                // A camera-like ray hits the triangle somewhere.
                let (u, v) = (rng.uniform(), rng.uniform());
                let (u, v) = if u + v > 1.0 {
                    (1.0 - u, 1.0 - v)
                } else {
                    (u, v)
                };
                let target = p0 + u * (p1 - p0) + v * (p2 - p0);
                let o = target + sample_uniform_sphere(rng.uniform(), rng.uniform()) * 3.0 * scale;
                let ray = Ray::new(o, target - o);
                let Some(h) = intersect_triangle(&ray, f32::INFINITY, p0, p1, p2) else {
                    continue;
                };
                let (p, err) = hit_point(h.b, p0, p1, p2);
                // Leave in a random direction, to either side.
                let w = sample_uniform_sphere(rng.uniform(), rng.uniform());
                if w.dot(ng).abs() < 1e-3 {
                    continue;
                }
                let out = spawn_ray(p, err, ng, w);
                assert!(
                    intersect_triangle(&out, f32::INFINITY, p0, p1, p2).is_none(),
                    "re-hit at scale {scale}: p {p:?} w {w:?}"
                );
                // A shadow ray to a point on the same side does not hit either.
                let q = p + w * scale;
                let s = spawn_ray_to_point(p, err, ng, q);
                assert!(intersect_triangle(&s, 1.0 - SHADOW_EPSILON, p0, p1, p2).is_none());
            }
        }
    }

    #[test]
    fn offset_goes_to_the_side_of_w() {
        let n = Vec3::Z;
        let p = Vec3::new(1.0, 2.0, 0.0);
        let err = Vec3::splat(1e-6);
        assert!(offset_ray_origin(p, err, n, Vec3::Z).z > 0.0);
        assert!(offset_ray_origin(p, err, n, -Vec3::Z).z < 0.0);
    }

    #[test]
    fn shadow_ray_between_surfaces_does_not_hit_either_end() {
        // Two facing unit triangles, one at z = 0 and one at z = 1e5.
        let a = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let b = a.map(|v| v + Vec3::Z * 1e5);
        let (p, err) = hit_point([0.2, 0.3, 0.5], a[0], a[1], a[2]);
        let (q, q_err) = hit_point([0.3, 0.3, 0.4], b[0], b[1], b[2]);
        let r = spawn_ray_to(p, err, Vec3::Z, q, q_err, -Vec3::Z);
        let t_max = 1.0 - SHADOW_EPSILON;
        assert!(intersect_triangle(&r, t_max, a[0], a[1], a[2]).is_none());
        assert!(intersect_triangle(&r, t_max, b[0], b[1], b[2]).is_none());
    }
}
