//! `recursiveRaytracing` and `pathtracing` (SEMANTICS §9): one path
//! integrator, configured by [`PathConfig`].
//!
//! Each pixel takes `spp` samples; sample `k` of pixel `p` jitters its
//! camera ray with point `k` of the R2 sequence rotated by a per-pixel
//! offset (low discrepancy at every sample count) and draws every other
//! number from its own stream `Rng::for_sample(seed, p, k)`. The pixel is
//! the mean of its samples (a box filter).
//!
//! At each surface hit a path adds the emission it meets, then the direct
//! light of every light (one sample and shadow ray each, `lights::direct`),
//! then samples a continuation direction from the BSDF:
//!
//! - `pathtracing`: from every lobe; Russian roulette after 3 bounces
//!   (survival probability the largest component of the throughput, at
//!   most 1); a safety cap of 1024 surface hits, counted when reached.
//! - `pathtracing directOnly`: the continuation ray is traced only to find
//!   the emission it meets (Mitsuba's `direct` integrator).
//! - `recursiveRaytracing`: from the phong lobes only (diffuse
//!   interreflection is not traced), up to `maxDepth` surface hits after
//!   the first; at the last hit no continuation.
//!
//! Area lights are found both ways, by light sampling and by the
//! continuation ray, and the two are combined with the power heuristic:
//! light sampling weighs its area-light contributions through the sampled
//! lobe set by `w_light`, a continuation ray that meets an emitter weighs
//! it by `w_bsdf`, the two weights summing to 1 for every path. Where no
//! continuation ray follows (the last hit of `recursiveRaytracing`), light
//! sampling keeps weight 1. The emission the camera ray sees directly is
//! counted in full, and is `L` whatever the attenuation; emission reached
//! from a surface is `L d^2 / att(d)`, as light sampling has it.

use super::{PixelRenderer, RenderStats};
use crate::geometry::{spawn_ray, Intersector};
use crate::lights::{direct_v, emitted, emitted_along, DirectStats};
use crate::sampling::{mix64, power_heuristic, r2, Rng};
use crate::scene::Scene;
use crate::shading::{Bsdf, LobeSet, SurfacePoint};
use crate::variant::Variant;
use glam::Vec3;
use std::marker::PhantomData;

/// The surface hits a path may have before the safety cap stops it.
pub const SAFETY_CAP: u32 = 1024;
/// Russian roulette starts after this many bounces.
pub const RR_AFTER: u32 = 3;

/// What a [`PathTracer`] traces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathConfig {
    pub spp: u32,
    /// The lobes continuation rays are sampled from.
    pub continuation: LobeSet,
    /// Surface hits after the first that are shaded (direct light and a
    /// continuation): 0 shades only the camera ray's hit.
    pub max_depth: u32,
    /// Whether the continuation ray of the last shaded hit is traced for
    /// the emission it meets (and light sampling is MIS-weighted there).
    pub trailing_emission: bool,
    pub russian_roulette: bool,
}

impl PathConfig {
    /// `pathtracing samplesPerPixel directOnly`.
    pub fn pathtracing(spp: u32, direct_only: bool) -> PathConfig {
        PathConfig {
            spp,
            continuation: LobeSet::All,
            max_depth: if direct_only { 0 } else { SAFETY_CAP - 1 },
            trailing_emission: true,
            russian_roulette: !direct_only,
        }
    }

    /// `recursiveRaytracing maxDepth samplesPerPixel`.
    pub fn recursive(max_depth: u32, spp: u32) -> PathConfig {
        PathConfig {
            spp,
            continuation: LobeSet::Glossy,
            max_depth,
            trailing_emission: false,
            russian_roulette: false,
        }
    }
}

/// The path integrator over one scene, specialised to variant `V`.
pub struct PathTracer<'s, 'a, V: Variant> {
    variant: PhantomData<V>,
    scene: &'s Scene<'a>,
    seed: u64,
    config: PathConfig,
    /// Whether hitting the safety cap is what stopped a path (pathtracing),
    /// rather than the renderer's own depth.
    capped: bool,
}

impl<'s, 'a, V: Variant> PathTracer<'s, 'a, V> {
    pub fn new(scene: &'s Scene<'a>, seed: u64, config: PathConfig) -> Self {
        let capped = config.max_depth == SAFETY_CAP - 1;
        PathTracer {
            variant: PhantomData,
            scene,
            seed,
            config,
            capped,
        }
    }

    /// One sample's radiance along `ray`.
    fn radiance(
        &self,
        mut ray: crate::geometry::Ray,
        rng: &mut Rng,
        bsdf: &mut Bsdf,
        stats: &mut RenderStats,
    ) -> Vec3 {
        let s = self.scene;
        let cfg = &self.config;
        let mut l = Vec3::ZERO;
        let mut beta = Vec3::ONE;
        // The density of the continuation that produced `ray` (None for
        // the camera ray, whose emission counts in full).
        let mut prev_pdf: Option<f32> = None;
        let mut prev_p = ray.o;
        let mut depth = 0u32;
        while let Some(hit) = s.accel.closest_hit(&ray, f32::INFINITY) {
            let sp = SurfacePoint::new_in::<V>(s.blob, &ray, &hit);
            match prev_pdf {
                None => l += beta * emitted(s.blob, &sp),
                Some(pdf) => {
                    let d = hit.t * ray.d.length();
                    if let Some(e) = emitted_along(s.blob, &sp, prev_p, d) {
                        l += beta * e.radiance * power_heuristic(pdf, e.light_pdf);
                    }
                }
            }
            // The trailing ray of the last shaded hit only looks for emission.
            if depth > cfg.max_depth {
                break;
            }
            s.materials.bsdf_in::<V>(&sp, bsdf);
            if bsdf.is_black() {
                break;
            }
            let last = depth == cfg.max_depth;
            let continues = !last || cfg.trailing_emission;
            let can_continue = continues && bsdf.can_sample_v::<V>(cfg.continuation);
            let mut ds = DirectStats::default();
            let mis = can_continue.then_some(cfg.continuation);
            l += beta * direct_v::<V, _>(s.blob, &s.accel, &sp, bsdf, mis, rng, &mut ds);
            stats.shadow_rays += ds.shadow_rays;
            stats.guarded += ds.guarded;
            if !can_continue {
                break;
            }
            let u_lobe = rng.uniform();
            let u = rng.uniform2();
            let Some(bs) = bsdf.sample_v::<V>(cfg.continuation, sp.wo, sp.ng, u_lobe, u) else {
                break;
            };
            beta *= bs.weight;
            if !beta.is_finite() {
                stats.guarded += 1;
                break;
            }
            if cfg.russian_roulette && depth + 1 > RR_AFTER {
                let q = beta.max_element().min(1.0);
                if rng.uniform() >= q {
                    break;
                }
                beta /= q;
            }
            if self.capped && depth + 1 == SAFETY_CAP {
                stats.depth_capped += 1;
                break;
            }
            ray = spawn_ray(sp.p, sp.p_err, sp.ng, bs.wi);
            prev_pdf = Some(bs.pdf);
            prev_p = sp.p;
            stats.bounce_rays += 1;
            depth += 1;
        }
        l
    }
}

impl<V: Variant> PixelRenderer for PathTracer<'_, '_, V> {
    type Scratch = Bsdf;

    fn pixel(&self, x: u32, y: u32, bsdf: &mut Bsdf, stats: &mut RenderStats) -> Vec3 {
        let s = self.scene;
        let pixel = y as u64 * s.camera.width() as u64 + x as u64;
        let key = mix64(mix64(self.seed ^ 0xc0ffee) ^ pixel);
        let offset = [
            (key >> 40) as f32 * (1.0 / (1u64 << 24) as f32),
            ((key >> 16) & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32),
        ];
        let mut sum = Vec3::ZERO;
        for k in 0..self.config.spp {
            let j = r2(k, offset);
            let ray = s.camera.ray(x as f64 + j[0] as f64, y as f64 + j[1] as f64);
            stats.camera_rays += 1;
            let mut rng = Rng::for_sample(self.seed, pixel, k);
            let v = self.radiance(ray, &mut rng, bsdf, stats);
            if v.is_finite() {
                sum += v;
            } else {
                stats.nonfinite_samples += 1;
            }
        }
        sum / self.config.spp as f32
    }
}
