//! A wavefront round's shading step for diffuse scenes, eight paths at a
//! time in AVX2 lanes.
//!
//! Where every material is one constant diffuse lobe (or none), the
//! surface is flat shaded and every light is an area light, each hit is
//! shaded the same way: the surface point and its error bound from the
//! barycentrics, the geometric normal turned to the arriving side (the
//! lobe's normal too), one area-light sample per light, the
//! cosine-weighted continuation, Russian roulette.
//! [`PathTracer::trace_diffuse`] runs the wavefront for such scenes, and
//! its shading step `shade_round` does a whole round: per path, in the
//! order of the round, the scalar part (the emission met, which needs the
//! full surface point only on emitters; the end of the path; its random
//! numbers, drawn in the scalar code's order); then per eight paths, in
//! lanes, the surface points, the continuation rays ([`diffuse_rays`]),
//! the throughput and roulette (`PathTracer::advance`'s steps), and with
//! one light the light samples' triangles
//! (`lights::lanes::Pending::queue_lanes`; with more,
//! [`crate::lights::lanes::Pending::queue`] per path); then per path its
//! direct light's entries and its next ray. Every lane does the scalar
//! code's operations in the same order, so the paths are the same bit for
//! bit as shaded one at a time (`tests/render.rs` compares the images).

use super::{Path, PathScratch, PathTracer, PREFETCH_FROM, RR_AFTER, SAFETY_CAP};
use crate::geometry::bvh4::prefetch_record;
use crate::geometry::flat::{shear8, LaneRay};
use crate::geometry::{gamma, Accel, Hit, Ray};
use crate::lights::lanes::{At, AtLanes};
use crate::lights::ShadowQueue;
use crate::render::continuation::diffuse_rays;
use crate::render::RenderStats;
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
    /// The path of each lane, its throughput, its lobe's albedo, whether
    /// it continues, whether Russian roulette plays (all ones) and its
    /// number.
    path: [u32; W],
    beta: [[f32; W]; 3],
    albedo: [[f32; W]; 3],
    continues: [bool; W],
    rr: [f32; W],
    u_rr: [f32; W],
    /// All ones where light samples are weighted against the
    /// continuation (MIS), and the numbers of the one light's sample.
    mis: [f32; W],
    lu: [[f32; W]; 3],
    /// The hit triangle, the barycentrics, the ray's direction, the
    /// triangle's front normal, and the continuation's two numbers.
    v: [[[f32; W]; 3]; 3],
    b: [[f32; W]; 3],
    d: [[f32; W]; 3],
    ng_front: [[f32; W]; 3],
    u: [[f32; W]; 2],
}

impl<V: Variant> PathTracer<'_, '_, V> {
    /// `trace_paths` for a scene [`DiffuseLanes`] describes: each round's
    /// closest hits, its shading step ([`PathTracer::shade_round`], which
    /// also takes the continuations and so gives the next round's rays),
    /// its shadow rays, then each path's direct light.
    ///
    /// # Safety
    /// The CPU must support AVX2 (`DiffuseLanes::new` checks it).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn trace_diffuse(
        &self,
        dl: &DiffuseLanes,
        scratch: &mut PathScratch,
        stats: &mut RenderStats,
    ) {
        let accel = self.intersector();
        let PathScratch {
            paths,
            live,
            next,
            queries,
            next_queries,
            prepared,
            next_prepared,
            hits,
            shadows,
            occluded,
            traced,
            traced_hits,
            light_u,
            prev_shadows,
            prev_occluded,
            ended,
            ..
        } = scratch;
        // The flat intersector takes the shading step's prepared rays.
        let flat = match &self.scene.accel {
            Accel::Flat(f) if !self.one_at_a_time => Some(f),
            _ => None,
        };
        live.clear();
        live.extend(0..paths.len() as u32);
        queries.clear();
        queries.extend(paths.iter().map(|p| (p.ray, f32::INFINITY)));
        // The first round's rays are camera rays of neighbouring pixels
        // (and their shadow rays): coherent.
        let mut coherent = true;
        // The first round's paths have no direct light waiting.
        prev_shadows.clear();
        prev_occluded.clear();
        while !live.is_empty() {
            hits.clear();
            hits.resize(queries.len(), None);
            if coherent {
                accel.closest_hits_coherent(queries, hits);
            } else if let Some(f) = flat {
                // The rays as the shading step prepared them.
                f.closest_prepared(prepared, hits);
            } else {
                accel.closest_hits(queries, hits);
            }
            let blob = self.scene.blob;
            if blob.triangles.len() > PREFETCH_FROM {
                for h in hits.iter().flatten() {
                    let t = h.tri as usize;
                    prefetch_record(blob.triangles, t);
                    prefetch_record(blob.tri_info, t);
                }
            }
            shadows.clear();
            next.clear();
            next_queries.clear();
            next_prepared.clear();
            ended.clear();
            self.shade_round(
                dl,
                paths,
                live,
                queries,
                hits,
                (prev_shadows, prev_occluded),
                shadows,
                next,
                ended,
                next_queries,
                flat.is_some().then_some(&mut *next_prepared),
                light_u,
                stats,
            );
            // Every entry is reserved for the lanes (area lights only).
            self.trace_shadows(
                coherent,
                true,
                shadows,
                occluded,
                traced,
                traced_hits,
                stats,
            );
            // The paths that went on add this direct light when they are
            // next shaded (their cache lines are loaded then anyway); the
            // others now.
            for &i in ended.iter() {
                paths[i as usize].add_direct(shadows, occluded);
            }
            std::mem::swap(shadows, prev_shadows);
            std::mem::swap(occluded, prev_occluded);
            std::mem::swap(live, next);
            std::mem::swap(queries, next_queries);
            std::mem::swap(prepared, next_prepared);
            coherent = false;
        }
    }

    /// Shades the round's paths `live`, whose rays `queries` met `hits`
    /// (`None`: the ray left the scene), as `shade` and `advance` do with
    /// lanes: the light samples into `shadows`, and the paths that go on
    /// into `next` with their new rays in `next_queries`, the others that
    /// were shaded into `ended`. Each path first adds the direct light of
    /// the round before (`prev`: its shadow entries and their answers), as
    /// it would have at that round's end. `light_u` is scratch.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn shade_round(
        &self,
        dl: &DiffuseLanes,
        paths: &mut [Path],
        live: &[u32],
        queries: &[(Ray, f32)],
        hits: &[Option<Hit>],
        prev: (&ShadowQueue, &[bool]),
        shadows: &mut ShadowQueue,
        next: &mut Vec<u32>,
        ended: &mut Vec<u32>,
        next_queries: &mut Vec<(Ray, f32)>,
        mut next_prepared: Option<&mut Vec<(Option<LaneRay>, f32)>>,
        light_u: &mut Vec<[f32; 3]>,
        stats: &mut RenderStats,
    ) {
        let s = self.scene;
        let cfg = &self.config;
        let blob = s.blob;
        let lights = blob.manifest.lights.len();
        let mut g = Group::default();
        for ((live, queries), hits) in live.chunks(W).zip(queries.chunks(W)).zip(hits.chunks(W)) {
            // Per path: emission, the end of the path, the numbers.
            g.len = 0;
            light_u.clear();
            for ((&i, (ray, _)), hit) in live.iter().zip(queries).zip(hits) {
                let p = &mut paths[i as usize];
                p.add_direct(prev.0, prev.1);
                let Some(hit) = hit else {
                    continue;
                };
                let t = hit.tri as usize;
                let info = blob.tri_info[t];
                if info.light != NO_LIGHT {
                    let sp = SurfacePoint::new_with::<V>(blob, ray, hit, &s.normals);
                    self.add_emission(p, ray, hit, &sp);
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
                let j = g.len;
                if lights == 1 {
                    for u in &mut g.lu {
                        u[j] = p.rng.uniform();
                    }
                } else {
                    for _ in 0..lights {
                        light_u.push([p.rng.uniform(), p.rng.uniform(), p.rng.uniform()]);
                    }
                }
                // Russian roulette's number too, drawn here: nothing is
                // drawn between it and the direction's (and a path that
                // stops before roulette draws nothing more).
                let rr = continues && cfg.russian_roulette && p.depth + 1 > RR_AFTER;
                if continues {
                    // The lobe choice's number, unused with one lobe.
                    p.rng.uniform();
                    g.u[0][j] = p.rng.uniform();
                    g.u[1][j] = p.rng.uniform();
                    g.u_rr[j] = if rr { p.rng.uniform() } else { 0.0 };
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
                    g.d[a][j] = ray.d[a];
                    g.ng_front[a][j] = ng_front[a];
                    g.albedo[a][j] = albedo[a];
                    g.beta[a][j] = p.beta[a];
                }
                g.rr[j] = if rr { ONES } else { 0.0 };
                g.mis[j] = if V::AREA_LIGHT && continues {
                    ONES
                } else {
                    0.0
                };
                g.path[j] = i;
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
            // The new rays prepared for the flat intersector, if it traces
            // them.
            // (Not `Option::map`: a closure is compiled without the target
            // features wherever it is not inlined.)
            let sheared = if next_prepared.is_some() {
                Some(shear8(o, wi))
            } else {
                None
            };
            // advance: the throughput, Russian roulette.
            let beta = V3::load(&g.beta).mul(V3::load(&g.albedo));
            let finite = beta.finite();
            let q = _mm256_min_ps(
                _mm256_max_ps(_mm256_max_ps(beta.x, beta.y), beta.z),
                _mm256_set1_ps(1.0),
            );
            let rr = load8(&g.rr);
            let dies = and(rr, not(lt(load8(&g.u_rr), q)));
            let kept = beta.div(q);
            let beta = V3 {
                x: _mm256_blendv_ps(beta.x, kept.x, rr),
                y: _mm256_blendv_ps(beta.y, kept.y, rr),
                z: _mm256_blendv_ps(beta.z, kept.z, rr),
            };
            let finite = _mm256_movemask_ps(finite) as u32;
            let dies = _mm256_movemask_ps(dies) as u32;
            // One light: its samples' triangles in lanes too.
            let kept = if lights == 1 {
                let at = AtLanes {
                    p: pt,
                    p_err,
                    ng,
                    albedo: V3::load(&g.albedo),
                    n: ng,
                    mis: load8(&g.mis),
                };
                let u = [load8(&g.lu[0]), load8(&g.lu[1]), load8(&g.lu[2])];
                let on = (1u32 << g.len) - 1;
                let slot = shadows.len() as u32;
                let kept = shadows.pending.queue_lanes(&s.lights, 0, &at, u, on, slot);
                shadows.reserve_n(kept.count_ones() as usize);
                Some((slot, kept))
            } else {
                None
            };
            let (pt, p_err, ng, o, wi) =
                (pt.lanes(), p_err.lanes(), ng.lanes(), o.lanes(), wi.lanes());
            let beta = beta.lanes();
            let mut pdfs = [0.0f32; W];
            _mm256_storeu_ps(pdfs.as_mut_ptr(), pdf);
            // Per path: the light samples, the direct light, the path's
            // next ray.
            for j in 0..g.len {
                let at3 = |x: &[[f32; W]; 3]| Vec3::new(x[0][j], x[1][j], x[2][j]);
                let i = g.path[j];
                let p = &mut paths[i as usize];
                let continues = g.continues[j];
                let at = At {
                    p: at3(&pt),
                    p_err: at3(&p_err),
                    ng: at3(&ng),
                    albedo: at3(&g.albedo),
                    n: at3(&ng),
                    mis: V::AREA_LIGHT && continues,
                };
                let (first, end) = match kept {
                    Some((slot, kept)) => {
                        let first = slot + (kept & ((1 << j) - 1)).count_ones();
                        (first, first + (kept >> j & 1))
                    }
                    None => {
                        let first = shadows.len() as u32;
                        for (li, &u) in light_u[j * lights..(j + 1) * lights].iter().enumerate() {
                            let slot = shadows.len() as u32;
                            if shadows.pending.queue(&s.lights, li, &at, u, slot) {
                                shadows.reserve();
                            }
                        }
                        (first, shadows.len() as u32)
                    }
                };
                p.direct = Some((p.beta, first, end));
                // advance's steps, in its order: whether the path goes on.
                let goes_on = if !continues || ok >> j & 1 == 0 {
                    false
                } else if finite >> j & 1 == 0 {
                    stats.guarded += 1;
                    false
                } else if dies >> j & 1 != 0 {
                    false
                } else if self.capped && p.depth + 1 == SAFETY_CAP {
                    stats.depth_capped += 1;
                    false
                } else {
                    true
                };
                if !goes_on {
                    ended.push(i);
                    continue;
                }
                p.beta = at3(&beta);
                p.prev_pdf = Some(pdfs[j]);
                p.prev_p = at.p;
                p.depth += 1;
                stats.bounce_rays += 1;
                next.push(i);
                next_queries.push((Ray::new(at3(&o), at3(&wi)), f32::INFINITY));
                if let (Some(np), Some(s)) = (next_prepared.as_deref_mut(), &sheared) {
                    np.push((s.lane(j), f32::INFINITY));
                }
            }
        }
    }
}
