//! A blob assembled for rendering: the intersector it asks for, its
//! materials unfolded, its camera. Built once per render; everything else
//! points into the blob.

use crate::camera::PinholeCamera;
use crate::geometry::Accel;
use crate::lights::Lights;
use crate::shading::{MaterialError, Materials};
use formats::Blob;
use glam::Vec3;

/// Scenes of at most this many triangles keep every triangle's geometric
/// normal ([`Scene::normals`]): 12 bytes each stay in the caches, and a
/// hit then reads its normal instead of computing it. Larger scenes
/// compute it per hit (a table that misses the cache would cost more).
pub const NORMALS_UPTO: usize = 16 * 1024;

/// What every renderer reads.
#[derive(Clone, Debug)]
pub struct Scene<'a> {
    pub blob: &'a Blob<'a>,
    pub accel: Accel<'a>,
    pub materials: Materials<'a>,
    pub lights: Lights<'a>,
    pub camera: PinholeCamera,
    /// The front-face normal of every triangle ([`crate::shading::front_normal`])
    /// on scenes of at most [`NORMALS_UPTO`] triangles; empty otherwise.
    pub normals: Vec<Vec3>,
}

impl<'a> Scene<'a> {
    /// The scene with the intersector renderers use ([`Accel::for_render`]).
    pub fn new(blob: &'a Blob<'a>) -> Result<Scene<'a>, MaterialError> {
        Self::with_accel(blob, Accel::for_render(blob))
    }

    /// The scene traced with `accel`, an intersector over `blob`'s triangles.
    pub fn with_accel(blob: &'a Blob<'a>, accel: Accel<'a>) -> Result<Scene<'a>, MaterialError> {
        Ok(Scene {
            blob,
            accel,
            materials: Materials::new(blob)?,
            lights: Lights::new(blob),
            camera: PinholeCamera::new(&blob.manifest.camera),
            normals: if blob.triangles.len() <= NORMALS_UPTO {
                blob.triangles
                    .iter()
                    .map(|t| crate::shading::front_normal(t.v.map(Vec3::from_array)))
                    .collect()
            } else {
                Vec::new()
            },
        })
    }
}
