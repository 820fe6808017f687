//! The pinhole camera (SEMANTICS §8).
//!
//! The manifest's camera is already solved (auto placement done by the
//! compiler): an eye, the unit basis forward/right/up and the full vertical
//! field of view. Pixel (0, 0) is the top-left; pixel (i, j) covers
//! `[i, i+1] x [j, j+1]` of the image plane, so its centre is
//! `(i + 0.5, j + 0.5)`.

use crate::geometry::Ray;
use glam::{DVec3, Vec3};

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
