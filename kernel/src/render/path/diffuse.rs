//! A wavefront round's shading step for diffuse scenes, eight paths at a
//! time in AVX2 lanes.
//!
//! Where every material is one constant diffuse lobe (or none), the
//! surface is flat shaded and every light is an area light, each hit is
//! shaded the same way: the surface point and its error bound from the
//! barycentrics, the geometric normal turned to the arriving side (the
//! lobe's normal too), one area-light sample per light, the
//! cosine-weighted continuation. [`PathTracer::shade_round`] does this for
//! a whole round: per path, in the order of the round, the scalar part
//! (the emission met, which needs the full surface point only on emitters;
//! the end of the path; its random numbers, drawn in the scalar code's
//! order); then per eight paths, in lanes, the surface points and the
//! continuation rays ([`diffuse_rays`]); then per path the light samples'
//! triangles ([`crate::lights::lanes::Pending::queue`]), its direct light
//! and its continuation, as `PathTracer::shade` queues them. Every lane
//! does the scalar code's operations in the same order, so the paths are
//! the same bit for bit as shaded one at a time.

use super::{Path, PathTracer};
use crate::geometry::{gamma, Hit, Ray};
use crate::lights::lanes::At;
use crate::lights::ShadowQueue;
use crate::render::continuation::diffuse_rays;
use crate::scene::Scene;
use crate::shading::{front_normal, LobeSet, SurfacePoint};
use crate::simd8::*;
use crate::variant::Variant;
use formats::{Light, NO_LIGHT};
use glam::Vec3;
use std::arch::x86_64::*;

/// What [`PathTracer::shade_round`] reads of a scene it can shade: the
/// albedo of each material's diffuse lobe (zero where it has none).
#[derive(Clone, Debug)]
pub(super) struct DiffuseLanes {
    albedo: Vec<Vec3>,
}

impl DiffuseLanes {
    /// `None` unless variant `V` and the scene are shaded the way this
    /// module does it (and the CPU has AVX2).
    pub(super) fn new<V: Variant>(scene: &Scene) -> Option<DiffuseLanes> {
        let flat_diffuse = V::SINGLE_DIFFUSE && !V::SHADING_NORMALS && !V::MAPS;
        let area_lights =
            (scene.blob.manifest.lights.iter()).all(|l| matches!(l, Light::Area { .. }));
        if !(flat_diffuse && area_lights && std::arch::is_x86_feature_detected!("avx2")) {
            return None;
        }
        Some(DiffuseLanes {
            albedo: scene.materials.diffuse_albedos()?,
        })
    }
}

/// Eight paths being shaded, lane by lane (lanes past `len` hold an
/// earlier group's values: computed, never read).
#[derive(Clone, Copy, Default)]
struct Group {
    len: usize,
    /// The path of each lane, its lobe's albedo, and whether it continues.
    path: [u32; W],
    albedo: [Vec3; W],
    continues: [bool; W],
    /// The hit triangle, the barycentrics, the ray's direction, the
    /// triangle's front normal, and the continuation's two numbers.
    v: [[[f32; W]; 3]; 3],
    b: [[f32; W]; 3],
    d: [[f32; W]; 3],
    ng_front: [[f32; W]; 3],
    u: [[f32; W]; 2],
}

impl<V: Variant> PathTracer<'_, '_, V> {
    /// Shades the round's paths `live` at their `hits` (`None`: the ray
    /// left the scene) as `shade` does with lanes: the light samples into
    /// `shadows`, the continuations into `cont_rays` (in the order of the
    /// paths that have one, `Path::pending` set). `light_u` is scratch.
    ///
    /// # Safety
    /// The CPU must support AVX2 (`DiffuseLanes::new` checks it).
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn shade_round(
        &self,
        dl: &DiffuseLanes,
        paths: &mut [Path],
        live: &[u32],
        hits: &[Option<Hit>],
        shadows: &mut ShadowQueue,
        cont_rays: &mut Vec<Option<(Ray, f32)>>,
        light_u: &mut Vec<[f32; 3]>,
    ) {
        let s = self.scene;
        let cfg = &self.config;
        let blob = s.blob;
        let lights = blob.manifest.lights.len();
        cont_rays.clear();
        let mut g = Group::default();
        for (live, hits) in live.chunks(W).zip(hits.chunks(W)) {
            // Per path: emission, the end of the path, the numbers.
            g.len = 0;
            light_u.clear();
            for (&i, hit) in live.iter().zip(hits) {
                let p = &mut paths[i as usize];
                let Some(hit) = hit else {
                    continue;
                };
                let t = hit.tri as usize;
                let info = blob.tri_info[t];
                if info.light != NO_LIGHT {
                    let sp = SurfacePoint::new_with::<V>(blob, &p.ray, hit, &s.normals);
                    self.add_emission(p, hit, &sp);
                }
                // The trailing ray of the last shaded hit only looks for
                // emission; a material without a lobe ends the path.
                if p.depth > cfg.max_depth {
                    continue;
                }
                let albedo = dl.albedo.get(info.material as usize).copied();
                let Some(albedo) = albedo.filter(|&a| a != Vec3::ZERO) else {
                    continue;
                };
                let last = p.depth == cfg.max_depth;
                let continues =
                    (!last || cfg.trailing_emission) && cfg.continuation == LobeSet::All;
                for _ in 0..lights {
                    light_u.push([p.rng.uniform(), p.rng.uniform(), p.rng.uniform()]);
                }
                let j = g.len;
                if continues {
                    // The lobe choice's number, unused with one lobe.
                    p.rng.uniform();
                    g.u[0][j] = p.rng.uniform();
                    g.u[1][j] = p.rng.uniform();
                }
                let v = blob.triangles[t].v;
                let ng_front = match s.normals.get(t) {
                    Some(&n) => n,
                    None => front_normal(v.map(Vec3::from_array)),
                };
                for a in 0..3 {
                    for (gv, vk) in g.v.iter_mut().zip(&v) {
                        gv[a][j] = vk[a];
                    }
                    g.b[a][j] = hit.b[a];
                    g.d[a][j] = p.ray.d[a];
                    g.ng_front[a][j] = ng_front[a];
                }
                g.path[j] = i;
                g.albedo[j] = albedo;
                g.continues[j] = continues;
                g.len += 1;
            }
            if g.len == 0 {
                continue;
            }
            // In lanes: hit_point, the arriving side, the continuation.
            let (v0, v1, v2) = (V3::load(&g.v[0]), V3::load(&g.v[1]), V3::load(&g.v[2]));
            let (a, c, e) = (
                v0.scale(load8(&g.b[0])),
                v1.scale(load8(&g.b[1])),
                v2.scale(load8(&g.b[2])),
            );
            let pt = a.add(c).add(e);
            let p_err = (a.abs().add(c.abs()).add(e.abs())).scale(_mm256_set1_ps(gamma(7)));
            let ng_front = V3::load(&g.ng_front);
            let front = le(ng_front.dot(V3::load(&g.d)), _mm256_setzero_ps());
            let side = _mm256_blendv_ps(_mm256_set1_ps(-1.0), _mm256_set1_ps(1.0), front);
            let ng = ng_front.scale(side);
            let (o, wi, pdf, ok) = diffuse_rays(pt, p_err, ng, ng, load8(&g.u[0]), load8(&g.u[1]));
            let (pt, p_err, ng, o, wi) =
                (pt.lanes(), p_err.lanes(), ng.lanes(), o.lanes(), wi.lanes());
            let mut pdfs = [0.0f32; W];
            _mm256_storeu_ps(pdfs.as_mut_ptr(), pdf);
            // Per path: the light samples, the direct light, the
            // continuation.
            for j in 0..g.len {
                let at3 = |x: &[[f32; W]; 3]| Vec3::new(x[0][j], x[1][j], x[2][j]);
                let p = &mut paths[g.path[j] as usize];
                let continues = g.continues[j];
                let at = At {
                    p: at3(&pt),
                    p_err: at3(&p_err),
                    ng: at3(&ng),
                    albedo: g.albedo[j],
                    n: at3(&ng),
                    mis: V::AREA_LIGHT && continues,
                };
                let first = shadows.len() as u32;
                for (li, &u) in light_u[j * lights..(j + 1) * lights].iter().enumerate() {
                    let slot = shadows.len() as u32;
                    if shadows.pending.queue(&s.lights, li, &at, u, slot) {
                        shadows.reserve();
                    }
                }
                p.direct = Some((p.beta, first, shadows.len() as u32));
                if continues {
                    cont_rays
                        .push((ok >> j & 1 != 0).then(|| (Ray::new(at3(&o), at3(&wi)), pdfs[j])));
                    p.pending = true;
                    p.pending_albedo = g.albedo[j];
                    p.pending_at = at.p;
                }
            }
        }
    }
}
