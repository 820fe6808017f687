//! `raycasting` (SEMANTICS §9): one ray through each pixel centre; the
//! radiance is the emission seen (an area light's front face) plus the
//! direct light from every light, one light sample and one shadow ray each.
//! No reflection rays, no antialiasing.

use super::{PixelRenderer, RenderStats};
use crate::geometry::Intersector;
use crate::lights::{direct_v, emitted, DirectStats};
use crate::sampling::Rng;
use crate::scene::Scene;
use crate::shading::{Bsdf, SurfacePoint};
use crate::variant::Variant;
use glam::Vec3;
use std::marker::PhantomData;

/// The raycasting renderer over one scene, specialised to variant `V`.
pub struct Raycaster<'s, 'a, V: Variant> {
    variant: PhantomData<V>,
    scene: &'s Scene<'a>,
    seed: u64,
}

impl<'s, 'a, V: Variant> Raycaster<'s, 'a, V> {
    pub fn new(scene: &'s Scene<'a>, seed: u64) -> Self {
        Raycaster {
            variant: PhantomData,
            scene,
            seed,
        }
    }
}

impl<V: Variant> PixelRenderer for Raycaster<'_, '_, V> {
    type Scratch = Bsdf;

    fn pixel(&self, x: u32, y: u32, bsdf: &mut Bsdf, stats: &mut RenderStats) -> Vec3 {
        let s = self.scene;
        let ray = s.camera.pixel_centre_ray(x, y);
        stats.camera_rays += 1;
        let Some(hit) = s.accel.closest_hit(&ray, f32::INFINITY) else {
            return Vec3::ZERO;
        };
        let sp = SurfacePoint::new_in::<V>(s.blob, &ray, &hit);
        let mut radiance = emitted(s.blob, &sp);
        s.materials.bsdf_in::<V>(&sp, bsdf);
        let pixel = y as u64 * s.camera.width() as u64 + x as u64;
        let mut rng = Rng::for_sample(self.seed, pixel, 0);
        let mut ds = DirectStats::default();
        radiance += direct_v::<V, _>(s.blob, &s.accel, &sp, bsdf, None, &mut rng, &mut ds);
        stats.shadow_rays += ds.shadow_rays;
        radiance
    }
}
