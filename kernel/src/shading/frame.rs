//! Shading frames and the two frame transforms: normal maps and bump maps.
//!
//! Frames are built for the triangle's front side (the side its CCW
//! geometric normal points to); [`super::SurfacePoint`] flips the final
//! normals to the side the ray arrives from, so a mapped surface looks the
//! same from both sides.

use super::texture::Texture;
use glam::{Vec2, Vec3};

/// A shading frame: the normal and the surface's partial derivatives with
/// respect to the texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub n: Vec3,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
}

/// `v` minus its component along the unit `w`.
pub fn gram_schmidt(v: Vec3, w: Vec3) -> Vec3 {
    v - v.dot(w) * w
}

/// Two unit vectors completing the unit `v` to an orthonormal basis
/// (Duff et al. 2017, as pbrt-v4's `CoordinateSystem`).
pub fn coordinate_system(v: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(v.z);
    let a = -1.0 / (sign + v.z);
    let b = v.x * v.y * a;
    (
        Vec3::new(1.0 + sign * v.x * v.x * a, sign * b, -sign * v.x),
        Vec3::new(b, sign + v.y * v.y * a, -v.y),
    )
}

/// `v` if it is usable (finite and non-zero), normalised; else `fallback`.
pub fn normalize_or(v: Vec3, fallback: Vec3) -> Vec3 {
    let n = v.normalize_or_zero();
    if n == Vec3::ZERO || !n.is_finite() {
        fallback
    } else {
        n
    }
}

/// `v` flipped, if needed, into the hemisphere of `w`.
pub fn face_forward(v: Vec3, w: Vec3) -> Vec3 {
    if v.dot(w) < 0.0 {
        -v
    } else {
        v
    }
}

/// Re-orthogonalises the derivatives to a new normal, keeping their lengths.
fn refit(n: Vec3, dpdu: Vec3, dpdv: Vec3) -> Frame {
    let (t, b) = coordinate_system(n);
    let u = normalize_or(gram_schmidt(dpdu, n), t);
    let v = normalize_or(gram_schmidt(gram_schmidt(dpdv, n), u), b);
    Frame {
        n,
        dpdu: u * dpdu.length(),
        dpdv: v * dpdv.length(),
    }
}

/// A tangent-space normal map: the texel's rgb encodes `(n + 1) / 2` in the
/// frame (dp/du, dp/dv, n), Gram-Schmidt orthonormalised. `ng` is the
/// front-side geometric normal the result is kept on the side of.
pub fn normal_map(frame: Frame, tex: &Texture, uv: Vec2, ng: Vec3) -> Frame {
    let (t0, b0) = coordinate_system(frame.n);
    let t = normalize_or(gram_schmidt(frame.dpdu, frame.n), t0);
    let b = normalize_or(gram_schmidt(gram_schmidt(frame.dpdv, frame.n), t), b0);
    let c = tex.lookup(uv).truncate() * 2.0 - Vec3::ONE;
    let n = normalize_or(c.x * t + c.y * b + c.z * frame.n, frame.n);
    refit(face_forward(n, ng), frame.dpdu, frame.dpdv)
}

/// pbrt-v4's `BumpMap` with height `h = scale * texel[channel]`: the height
/// is differenced one texel apart in u and in v, the derivatives are
/// displaced along the normal, and the new normal is their cross product.
/// (The `h * dn/du` term is dropped: the kernel has no normal derivatives.)
pub fn bump_map(frame: Frame, tex: &Texture, scale: f32, channel: u8, uv: Vec2, ng: Vec3) -> Frame {
    let ch = (channel as usize).min(3);
    let h = |uv: Vec2| scale * tex.lookup(uv)[ch];
    let du = 1.0 / tex.desc.width.max(1) as f32;
    let dv = 1.0 / tex.desc.height.max(1) as f32;
    let h0 = h(uv);
    let hu = h(uv + Vec2::new(du, 0.0));
    let hv = h(uv + Vec2::new(0.0, dv));
    let dpdu = frame.dpdu + (hu - h0) / du * frame.n;
    let dpdv = frame.dpdv + (hv - h0) / dv * frame.n;
    let n = face_forward(normalize_or(dpdu.cross(dpdv), frame.n), ng);
    if !dpdu.is_finite() || !dpdv.is_finite() {
        return frame;
    }
    Frame { n, dpdu, dpdv }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::{ColorSpace, Filter, Texel, TextureDesc};

    fn desc(w: u32, h: u32) -> TextureDesc {
        TextureDesc {
            name: "t".into(),
            width: w,
            height: h,
            filter: Filter::Nearest,
            repeat: true,
            color_space: ColorSpace::Linear,
            first_texel: 0,
        }
    }

    fn flat() -> Frame {
        Frame {
            n: Vec3::Z,
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
        }
    }

    #[test]
    fn coordinate_system_is_orthonormal() {
        for v in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::X,
            Vec3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let (a, b) = coordinate_system(v);
            assert!((a.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
            assert!(a.dot(b).abs() < 1e-6 && a.dot(v).abs() < 1e-6 && b.dot(v).abs() < 1e-6);
        }
    }

    #[test]
    fn flat_normal_map_keeps_the_normal() {
        let d = desc(1, 1);
        let t = [Texel {
            rgba: [0.5, 0.5, 1.0, 1.0],
        }];
        let f = normal_map(flat(), &Texture::new(&d, &t), Vec2::splat(0.5), Vec3::Z);
        assert!((f.n - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn normal_map_tilts_along_the_tangent_frame() {
        let d = desc(1, 1);
        // Tangent-space normal (1, 0, 1)/sqrt 2 encoded as (n + 1)/2.
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let t = [Texel {
            rgba: [(s + 1.0) / 2.0, 0.5, (s + 1.0) / 2.0, 1.0],
        }];
        // dp/du along +y, dp/dv along -x: the map's +x is world +y.
        let frame = Frame {
            n: Vec3::Z,
            dpdu: Vec3::Y * 2.0,
            dpdv: -Vec3::X,
        };
        let f = normal_map(frame, &Texture::new(&d, &t), Vec2::splat(0.5), Vec3::Z);
        assert!((f.n - Vec3::new(0.0, s, s)).length() < 1e-5, "{:?}", f.n);
        assert!(f.dpdu.dot(f.n).abs() < 1e-5 && (f.dpdu.length() - 2.0).abs() < 1e-5);
    }

    #[test]
    fn bump_map_of_a_ramp_tilts_against_the_slope() {
        // Height rises by 0.1 per texel in u on a 4-texel-wide map: slope
        // dh/du = 0.1 / (1/4) = 0.4 with dp/du = x, so n ~ (-0.4, 0, 1).
        let d = desc(4, 1);
        let t: Vec<Texel> = (0..4)
            .map(|i| Texel {
                rgba: [0.1 * i as f32, 0.0, 0.0, 0.0],
            })
            .collect();
        let f = bump_map(
            flat(),
            &Texture::new(&d, &t),
            1.0,
            0,
            Vec2::new(0.3, 0.5),
            Vec3::Z,
        );
        let want = Vec3::new(-0.4, 0.0, 1.0).normalize();
        assert!((f.n - want).length() < 1e-5, "{:?}", f.n);
        // A constant height changes nothing.
        let t1: Vec<Texel> = (0..4).map(|_| Texel { rgba: [0.7; 4] }).collect();
        let f1 = bump_map(
            flat(),
            &Texture::new(&d, &t1),
            3.0,
            1,
            Vec2::new(0.3, 0.5),
            Vec3::Z,
        );
        assert!((f1.n - Vec3::Z).length() < 1e-6);
    }
}
