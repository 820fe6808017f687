//! A blob assembled for rendering: the intersector it asks for, its
//! materials unfolded, its camera. Built once per render; everything else
//! points into the blob.

use crate::camera::PinholeCamera;
use crate::geometry::Accel;
use crate::lights::Lights;
use crate::shading::{MaterialError, Materials};
use formats::Blob;

/// What every renderer reads.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    pub blob: &'a Blob<'a>,
    pub accel: Accel<'a>,
    pub materials: Materials<'a>,
    pub lights: Lights<'a>,
    pub camera: PinholeCamera,
}

impl<'a> Scene<'a> {
    pub fn new(blob: &'a Blob<'a>) -> Result<Scene<'a>, MaterialError> {
        Ok(Scene {
            blob,
            accel: Accel::new(blob),
            materials: Materials::new(blob)?,
            lights: Lights::new(blob),
            camera: PinholeCamera::new(&blob.manifest.camera),
        })
    }
}
