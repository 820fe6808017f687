//! The camera basis (SEMANTICS §8) and `auto` placement, solved at compile
//! time from the world bounding box.

use crate::ir::CameraIr;
use glam::DVec3;

/// Orthonormal camera frame: w = normalize(view), right = normalize(w x up),
/// true up = right x w.
pub fn basis(c: &CameraIr) -> (DVec3, DVec3, DVec3) {
    let w = c.view.normalize_or(DVec3::Z);
    let right = w.cross(c.up).normalize_or(DVec3::X);
    let up = right.cross(w);
    (w, right, up)
}

/// The eye moved along w by the largest t (possibly negative) that puts all
/// eight corners of `bounds` in front of the eye and inside both the
/// vertical and the horizontal field of view.
pub fn auto_eye(c: &CameraIr, bounds: (DVec3, DVec3)) -> DVec3 {
    let (w, right, up) = basis(c);
    let tan_v = (c.fov.to_radians() * 0.5).tan();
    let tan_h = tan_v * c.width as f64 / c.height as f64;
    let (lo, hi) = bounds;
    let mut t = f64::INFINITY;
    for i in 0..8 {
        let corner = DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let d = corner - c.eye;
        let need = (d.dot(right).abs() / tan_h).max(d.dot(up).abs() / tan_v);
        t = t.min(d.dot(w) - need);
    }
    c.eye + t * w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_fits_a_unit_cube_tightly() {
        let c = CameraIr {
            fov: 90.0,
            ..CameraIr::default()
        };
        let eye = auto_eye(&c, (DVec3::splat(-1.0), DVec3::splat(1.0)));
        // The near face corners (z = -1, |x| = |y| = 1) sit exactly on the
        // 45-degree frustum planes: z - eye.z = 1.
        assert!((eye - DVec3::new(0.0, 0.0, -2.0)).length() < 1e-12, "{eye}");
    }

    #[test]
    fn auto_can_move_forward() {
        let c = CameraIr {
            fov: 90.0,
            eye: DVec3::new(0.0, 0.0, -100.0),
            ..CameraIr::default()
        };
        let eye = auto_eye(&c, (DVec3::splat(-1.0), DVec3::splat(1.0)));
        assert!((eye.z + 2.0).abs() < 1e-12);
    }

    #[test]
    fn basis_is_orthonormal() {
        let c = CameraIr {
            view: DVec3::new(1.0, -1.0, 0.5),
            up: DVec3::new(0.1, 1.0, 0.0),
            ..CameraIr::default()
        };
        let (w, r, u) = basis(&c);
        assert!(
            (w.length() - 1.0).abs() < 1e-12
                && (r.length() - 1.0).abs() < 1e-12
                && (u.length() - 1.0).abs() < 1e-12
        );
        assert!(w.dot(r).abs() < 1e-12 && w.dot(u).abs() < 1e-12 && r.dot(u).abs() < 1e-12);
        assert!(u.dot(c.up) > 0.0);
    }
}
