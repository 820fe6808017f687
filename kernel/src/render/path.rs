//! The three renderers of SEMANTICS §9 as one path integrator, configured
//! by [`PathConfig`]: `raycasting` is a path of one hit through each pixel
//! centre (its emission and direct light), `recursiveRaytracing` and
//! `pathtracing` follow.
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
//!
//! **Wavefront.** The samples of a tile (up to 1024 at a time: larger
//! batches than a tile row's 256 took 3% off the Cornell box) are traced
//! together, round by round: the next ray of every live path in
//! one batch query ([`Intersector::closest_hits`], which interleaves rays
//! on scenes large enough to wait on memory), the records of every hit
//! prefetched, every path shaded (its light samples queued with their
//! contributions), then every shadow ray in one batch. Each path draws the
//! same numbers in the same order as alone and its sums are formed in the
//! same order, so the image does not depend on the batching, the thread
//! count, or `--one-at-a-time` (which traces each ray alone).

use super::{PixelRenderer, RenderStats};
use crate::camera::CameraSample;
use crate::geometry::bvh4::prefetch_record;
use crate::geometry::{spawn_ray, Accel, Hit, Intersector, OneAtATime, Ray};
use crate::lights::{direct_samples_v, emitted, emitted_along, DirectStats, ShadowQueue};
use crate::sampling::{mix64, power_heuristic, Rng};
use crate::scene::Scene;
use crate::shading::{Bsdf, LobeSet, SurfacePoint};
use crate::variant::Variant;
use glam::Vec3;
use std::marker::PhantomData;

#[cfg(target_arch = "x86_64")]
mod diffuse;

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
    /// Camera rays jittered within the pixel (R2); otherwise through its
    /// centre.
    pub jitter: bool,
}

impl PathConfig {
    /// `raycasting`: one ray through each pixel centre; the emission it
    /// meets and the direct light at its hit, nothing further.
    pub fn raycasting() -> PathConfig {
        PathConfig {
            spp: 1,
            continuation: LobeSet::All,
            max_depth: 0,
            trailing_emission: false,
            russian_roulette: false,
            jitter: false,
        }
    }

    /// `pathtracing samplesPerPixel directOnly`.
    pub fn pathtracing(spp: u32, direct_only: bool) -> PathConfig {
        PathConfig {
            spp,
            continuation: LobeSet::All,
            max_depth: if direct_only { 0 } else { SAFETY_CAP - 1 },
            trailing_emission: true,
            russian_roulette: !direct_only,
            jitter: true,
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
            jitter: true,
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
    one_at_a_time: bool,
    /// The scene's intersector with one ray at a time batch queries.
    one: OneAtATime<'s, Accel<'a>>,
    /// Area-light samples and continuation rays finished in AVX2 lanes
    /// ([`crate::lights::lanes`], `continuation`): variants with one
    /// diffuse lobe, on CPUs with AVX2.
    lanes: bool,
    /// Whole rounds shaded in lanes ([`diffuse`]): flat diffuse scenes lit
    /// by area lights only.
    #[cfg(target_arch = "x86_64")]
    diffuse: Option<diffuse::DiffuseLanes>,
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
            one_at_a_time: false,
            one: OneAtATime(&scene.accel),
            lanes: V::SINGLE_DIFFUSE && lanes_available(),
            #[cfg(target_arch = "x86_64")]
            diffuse: diffuse::DiffuseLanes::new::<V>(scene),
        }
    }

    /// The scene's intersector as the wavefront queries it: through its
    /// batch queries, or each ray alone (`one_at_a_time`).
    fn intersector(&self) -> &dyn Intersector {
        if self.one_at_a_time {
            &self.one
        } else {
            &self.scene.accel
        }
    }

    /// Shades diffuse paths one at a time even where lanes could (their
    /// area-light samples and continuation rays; same image, for tests and
    /// timing).
    pub fn scalar_diffuse(self, yes: bool) -> Self {
        PathTracer {
            lanes: self.lanes && !yes,
            #[cfg(target_arch = "x86_64")]
            diffuse: self.diffuse.filter(|_| !yes),
            ..self
        }
    }

    /// Traces a wavefront's rays one at a time instead of through the
    /// intersector's batch queries (same image; for timing).
    pub fn one_at_a_time(self, yes: bool) -> Self {
        PathTracer {
            one_at_a_time: yes,
            ..self
        }
    }

    /// Shades the hit of path `p`'s ray (`None`: it left the scene): adds
    /// the emission met, appends the hit's light samples to `shadows` (their
    /// sum is added to `p.l` once they are traced, see [`Path::direct`]),
    /// and samples the continuation. `false` when the path ends here.
    fn shade(
        &self,
        p: &mut Path,
        hit: Option<Hit>,
        bsdf: &mut Bsdf,
        stats: &mut RenderStats,
        shadows: &mut ShadowQueue,
        #[cfg(target_arch = "x86_64")] conts: &mut super::continuation::Continuations,
    ) -> bool {
        let s = self.scene;
        let cfg = &self.config;
        let Some(hit) = hit else {
            return false;
        };
        let ray = p.ray;
        let sp = SurfacePoint::new_with::<V>(s.blob, &ray, &hit, &s.normals);
        self.add_emission(p, &ray, &hit, &sp);
        // The trailing ray of the last shaded hit only looks for emission.
        if p.depth > cfg.max_depth {
            return false;
        }
        s.materials.bsdf_in::<V>(&sp, bsdf);
        if bsdf.is_black() {
            return false;
        }
        let last = p.depth == cfg.max_depth;
        let continues = !last || cfg.trailing_emission;
        let can_continue = continues && bsdf.can_sample_v::<V>(cfg.continuation);
        let mut ds = DirectStats::default();
        let mis = can_continue.then_some(cfg.continuation);
        let first = shadows.len() as u32;
        #[cfg(target_arch = "x86_64")]
        let queued = self.lanes && {
            crate::lights::queue_samples_v::<V>(
                &s.lights, &sp, bsdf, mis, &mut p.rng, &mut ds, shadows,
            );
            true
        };
        #[cfg(not(target_arch = "x86_64"))]
        let queued = false;
        if !queued {
            direct_samples_v::<V>(&s.lights, &sp, bsdf, mis, &mut p.rng, &mut ds, |c, r, t| {
                shadows.push(r, t, c, true);
            });
        }
        p.direct = Some((p.beta, first, shadows.len() as u32));
        stats.guarded += ds.guarded;
        if !can_continue {
            return false;
        }
        let u_lobe = p.rng.uniform();
        let u = p.rng.uniform2();
        #[cfg(target_arch = "x86_64")]
        if self.lanes {
            // One diffuse lobe: `sample_v` draws its cosine-weighted
            // direction; the rest of it is done in lanes, then `advance`.
            let Some(l) = bsdf
                .lobes
                .first()
                .filter(|_| cfg.continuation == LobeSet::All)
            else {
                return false;
            };
            conts.push(&sp, l.n, u);
            // Field by field: a tuple built on the stack and copied was
            // read back across two stores (a store-forwarding stall).
            p.pending = true;
            p.pending_albedo = l.albedo;
            p.pending_at = sp.p;
            return false;
        }
        let Some(bs) = bsdf.sample_v::<V>(cfg.continuation, sp.wo, sp.ng, u_lobe, u) else {
            return false;
        };
        self.advance(p, bs.weight, bs.pdf, sp.p, stats, || {
            spawn_ray(sp.p, sp.p_err, sp.ng, bs.wi)
        })
    }

    /// Adds to path `p` the emission its `ray` meets at `sp` (its `hit`):
    /// in full from the camera, else weighted against light sampling.
    #[inline(always)]
    fn add_emission(&self, p: &mut Path, ray: &Ray, hit: &Hit, sp: &SurfacePoint) {
        let blob = self.scene.blob;
        match p.prev_pdf {
            None => p.l += p.beta * emitted(blob, sp),
            Some(pdf) => {
                let d = hit.t * ray.d.length();
                if let Some(e) = emitted_along(blob, sp, p.prev_p, d) {
                    p.l += p.beta * e.radiance * power_heuristic(pdf, e.light_pdf);
                }
            }
        }
    }

    /// Continues path `p` from the surface point at `at` with a sampled
    /// direction of weight `weight` and density `pdf` (the ray `ray()`):
    /// Russian roulette, the safety cap, the new ray. `false` when the
    /// path ends here.
    #[inline(always)]
    fn advance(
        &self,
        p: &mut Path,
        weight: Vec3,
        pdf: f32,
        at: Vec3,
        stats: &mut RenderStats,
        ray: impl FnOnce() -> Ray,
    ) -> bool {
        let cfg = &self.config;
        p.beta *= weight;
        if !p.beta.is_finite() {
            stats.guarded += 1;
            return false;
        }
        if cfg.russian_roulette && p.depth + 1 > RR_AFTER {
            let q = p.beta.max_element().min(1.0);
            if p.rng.uniform() >= q {
                return false;
            }
            p.beta /= q;
        }
        if self.capped && p.depth + 1 == SAFETY_CAP {
            stats.depth_capped += 1;
            return false;
        }
        p.ray = ray();
        p.prev_pdf = Some(pdf);
        p.prev_p = at;
        stats.bounce_rays += 1;
        p.depth += 1;
        true
    }

    /// Traces `scratch.paths` to the end as a wavefront: every live path's
    /// next ray in one batch query, then every shading step (which queues
    /// the shadow rays), then every shadow ray in one batch, then one pass
    /// adding each path's direct light and taking its continuation (if
    /// lanes finished one), until no path is left. Each path draws the
    /// same numbers in the same order as it would alone, and its sums are
    /// formed in the same order, so the result is the same bit for bit as
    /// tracing the paths one by one; the batches let the intersector
    /// overlap the rays' memory waits.
    fn trace_paths(&self, scratch: &mut PathScratch, stats: &mut RenderStats) {
        #[cfg(target_arch = "x86_64")]
        if let Some(dl) = &self.diffuse {
            // Safety: `diffuse` is set only where the CPU has AVX2.
            return unsafe { self.trace_diffuse(dl, scratch, stats) };
        }
        let accel = self.intersector();
        let PathScratch {
            bsdf,
            paths,
            live,
            next,
            queries,
            hits,
            shadows,
            occluded,
            traced,
            traced_hits,
            #[cfg(target_arch = "x86_64")]
            conts,
            #[cfg(target_arch = "x86_64")]
            cont_rays,
            ..
        } = scratch;
        live.clear();
        live.extend(0..paths.len() as u32);
        // The first round's rays are camera rays of neighbouring pixels
        // (and their shadow rays): coherent.
        let mut coherent = true;
        while !live.is_empty() {
            queries.clear();
            queries.extend(live.iter().map(|&i| (paths[i as usize].ray, f32::INFINITY)));
            hits.clear();
            hits.resize(queries.len(), None);
            if coherent {
                accel.closest_hits_coherent(queries, hits);
            } else {
                accel.closest_hits(queries, hits);
            }
            // The records shading reads, for every hit at once, so that
            // their cache misses overlap (on scenes large enough to miss).
            let blob = self.scene.blob;
            let prefetch = blob.triangles.len() > PREFETCH_FROM;
            for h in hits.iter().flatten().filter(|_| prefetch) {
                let t = h.tri as usize;
                prefetch_record(blob.triangles, t);
                prefetch_record(blob.shading, t);
                prefetch_record(blob.tri_info, t);
            }
            shadows.clear();
            next.clear();
            #[cfg(target_arch = "x86_64")]
            conts.clear();
            for (&i, &hit) in live.iter().zip(hits.iter()) {
                let p = &mut paths[i as usize];
                #[cfg(target_arch = "x86_64")]
                let go = self.shade(p, hit, bsdf, stats, shadows, conts);
                #[cfg(not(target_arch = "x86_64"))]
                let go = self.shade(p, hit, bsdf, stats, shadows);
                if go {
                    next.push(i);
                }
            }
            // The continuations queued for lanes, in the order queued.
            #[cfg(target_arch = "x86_64")]
            if !conts.is_empty() {
                // Safety: continuations are queued only where `lanes` is
                // set, which needs AVX2.
                // (The paths go on in the pass that adds their direct
                // light, below: one pass over the paths instead of two.)
                unsafe { super::continuation::finish(conts, cont_rays) };
            }
            self.trace_shadows(
                coherent,
                false,
                shadows,
                occluded,
                traced,
                traced_hits,
                stats,
            );
            // Every path shaded in this round, continuing or not: its
            // direct light, then its continuation if one was queued for
            // lanes (in the order queued).
            #[cfg(target_arch = "x86_64")]
            let mut k = 0;
            for &i in live.iter() {
                let p = &mut paths[i as usize];
                p.add_direct(shadows, occluded);
                #[cfg(target_arch = "x86_64")]
                if std::mem::take(&mut p.pending) {
                    let (albedo, at) = (p.pending_albedo, p.pending_at);
                    let cont = cont_rays[k];
                    k += 1;
                    if let Some((ray, pdf)) = cont {
                        if self.advance(p, albedo, pdf, at, stats, || ray) {
                            next.push(i);
                        }
                    }
                }
            }
            std::mem::swap(live, next);
            coherent = false;
        }
    }

    /// The round's shadow rays: the area-light samples queued for lanes
    /// finished first, then every entry that holds a sample traced
    /// (`occluded` answers for each entry, and is set for those without).
    /// `reserved_only`: every entry was reserved for the lanes, which then
    /// prepare the rays for the flat intersector where it traces them.
    #[allow(clippy::too_many_arguments)]
    fn trace_shadows(
        &self,
        coherent: bool,
        reserved_only: bool,
        shadows: &mut ShadowQueue,
        occluded: &mut Vec<bool>,
        traced: &mut Vec<(Ray, f32)>,
        traced_hits: &mut Vec<bool>,
        stats: &mut RenderStats,
    ) {
        let accel = self.intersector();
        let flat = match &self.scene.accel {
            Accel::Flat(f) if !self.one_at_a_time && !coherent => Some(f),
            _ => None,
        };
        #[cfg(target_arch = "x86_64")]
        let reserved = !shadows.pending.is_empty();
        // The flat intersector traces the reserved entries (below), from
        // rays the lanes prepare if every entry is one.
        let prepare = reserved_only && flat.is_some() && self.scene.lights.shadows;
        #[cfg(target_arch = "x86_64")]
        if reserved {
            // Safety: `lanes` is set only where the CPU has AVX2.
            stats.guarded += unsafe {
                crate::lights::lanes::finish(
                    &mut shadows.pending,
                    &self.scene.lights,
                    &mut shadows.rays,
                    &mut shadows.contrib,
                    &mut shadows.live,
                    prepare.then_some(&mut shadows.prepared),
                )
            };
        }
        #[cfg(not(target_arch = "x86_64"))]
        let reserved = false;
        occluded.clear();
        occluded.resize(shadows.len(), false);
        if let Some(f) = flat.filter(|_| reserved && self.scene.lights.shadows) {
            // The flat intersector skips the entries without a sample
            // itself (no copy of the others).
            #[cfg(target_arch = "x86_64")]
            let traced = if prepare {
                f.blocked_prepared(&shadows.prepared, &shadows.rays, &shadows.live, occluded)
            } else {
                f.blocked(&shadows.rays, &shadows.live, occluded)
            };
            #[cfg(not(target_arch = "x86_64"))]
            let traced = {
                let _ = prepare;
                f.blocked(&shadows.rays, &shadows.live, occluded)
            };
            stats.shadow_rays += traced as u64;
        } else if !reserved {
            // Without `shadows` nothing can cast one: every sample counts.
            if self.scene.lights.shadows {
                any_hits(accel, coherent, &shadows.rays, occluded);
                stats.shadow_rays += shadows.len() as u64;
            }
        } else {
            // Entries reserved for samples that gave none are skipped
            // (marked occluded) and not traced.
            traced.clear();
            traced.extend(
                shadows
                    .rays
                    .iter()
                    .zip(&shadows.live)
                    .filter(|(_, &l)| l)
                    .map(|(r, _)| *r),
            );
            let mut answers = std::mem::take(traced_hits);
            answers.clear();
            answers.resize(traced.len(), false);
            if self.scene.lights.shadows {
                any_hits(accel, coherent, traced, &mut answers);
                stats.shadow_rays += traced.len() as u64;
            }
            let mut k = 0;
            for (occ, &l) in occluded.iter_mut().zip(&shadows.live) {
                if l {
                    *occ = answers[k];
                    k += 1;
                } else {
                    *occ = true;
                }
            }
            *traced_hits = answers;
        }
    }
}

/// One sample's path in flight.
#[derive(Clone, Debug)]
pub struct Path {
    /// The ray to trace next.
    ray: Ray,
    rng: Rng,
    /// Throughput.
    beta: Vec3,
    /// Radiance gathered so far.
    l: Vec3,
    /// The density of the continuation that produced `ray` (None for the
    /// camera ray, whose emission counts in full).
    prev_pdf: Option<f32>,
    prev_p: Vec3,
    depth: u32,
    /// The direct light of the last shaded hit, waiting for its shadow
    /// rays: the throughput there and the range of [`ShadowQueue`] entries.
    direct: Option<(Vec3, u32, u32)>,
    /// A continuation queued for lanes: the lobe's weight and the surface
    /// point it leaves from.
    pending: bool,
    pending_albedo: Vec3,
    pending_at: Vec3,
}

impl Path {
    /// A slot for a path, to be [`Path::start`]ed before use (its values
    /// are never read).
    fn unstarted() -> Path {
        Path {
            ray: Ray::new(Vec3::ZERO, Vec3::Z),
            rng: Rng::new(0, 0),
            beta: Vec3::ZERO,
            l: Vec3::ZERO,
            prev_pdf: None,
            prev_p: Vec3::ZERO,
            depth: 0,
            direct: None,
            pending: false,
            pending_albedo: Vec3::ZERO,
            pending_at: Vec3::ZERO,
        }
    }

    /// Starts the path of a camera ray in place (the one place a path's
    /// starting state is written), one field at a time: an assignment of
    /// a whole `Path` may be built on the stack and copied (it was,
    /// inlined into `tile`), its loads waiting on the stores they
    /// straddle. (The pattern names every field, so a new one cannot be
    /// left out here.)
    #[inline(always)]
    fn start(&mut self, ray: Ray, rng: Rng) {
        let Path {
            ray: r,
            rng: g,
            beta,
            l,
            prev_pdf,
            prev_p,
            depth,
            direct,
            pending,
            pending_albedo,
            pending_at,
        } = self;
        *r = ray;
        *g = rng;
        *beta = Vec3::ONE;
        *l = Vec3::ZERO;
        *prev_pdf = None;
        *prev_p = ray.o;
        *depth = 0;
        *direct = None;
        *pending = false;
        *pending_albedo = Vec3::ZERO;
        *pending_at = Vec3::ZERO;
    }

    /// Adds the direct light of the path's last shaded hit: the
    /// contributions of its shadow entries that are not `occluded`.
    #[inline(always)]
    fn add_direct(&mut self, shadows: &ShadowQueue, occluded: &[bool]) {
        if let Some((beta, first, end)) = self.direct.take() {
            let (first, end) = (first as usize, end as usize);
            let mut sum = Vec3::ZERO;
            for (&c, &occ) in shadows.contrib[first..end]
                .iter()
                .zip(&occluded[first..end])
            {
                if !occ {
                    sum += c;
                }
            }
            self.l += beta * sum;
        }
    }
}

/// A thread's buffers for [`PathTracer`], reused from tile to tile.
#[derive(Clone, Debug, Default)]
pub struct PathScratch {
    bsdf: Bsdf,
    paths: Vec<Path>,
    /// The paths with a ray to trace, and those that go on after this round.
    live: Vec<u32>,
    next: Vec<u32>,
    queries: Vec<(Ray, f32)>,
    hits: Vec<Option<Hit>>,
    shadows: ShadowQueue,
    occluded: Vec<bool>,
    /// The entries of `shadows` that hold a sample, when some do not, and
    /// their answers.
    traced: Vec<(Ray, f32)>,
    traced_hits: Vec<bool>,
    /// Diffuse continuations queued for lanes, and their rays.
    #[cfg(target_arch = "x86_64")]
    conts: super::continuation::Continuations,
    #[cfg(target_arch = "x86_64")]
    cont_rays: Vec<Option<(Ray, f32)>>,
    /// The light samples' numbers of a group of paths shaded in lanes,
    /// and the next round's rays.
    #[cfg(target_arch = "x86_64")]
    light_u: Vec<[f32; 3]>,
    #[cfg(target_arch = "x86_64")]
    next_queries: Vec<(Ray, f32)>,
    /// The diffuse rounds' previous shadow entries and their answers,
    /// whose direct light the paths that went on add when they are next
    /// shaded, and the paths that ended in a round.
    #[cfg(target_arch = "x86_64")]
    prev_shadows: ShadowQueue,
    #[cfg(target_arch = "x86_64")]
    prev_occluded: Vec<bool>,
    #[cfg(target_arch = "x86_64")]
    ended: Vec<u32>,
    /// The round's rays and the next round's as the flat intersector
    /// takes them (made in the diffuse rounds' lanes).
    #[cfg(target_arch = "x86_64")]
    prepared: Vec<(Option<crate::geometry::flat::LaneRay>, f32)>,
    #[cfg(target_arch = "x86_64")]
    next_prepared: Vec<(Option<crate::geometry::flat::LaneRay>, f32)>,
}

/// The shadow rays of a round, through the coherent query when they are.
fn any_hits(accel: &dyn Intersector, coherent: bool, rays: &[(Ray, f32)], out: &mut [bool]) {
    if coherent {
        accel.any_hits_coherent(rays, out);
    } else {
        accel.any_hits(rays, out);
    }
}

/// Whether this CPU can finish light samples in AVX2 lanes.
fn lanes_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Scenes with more triangles than this may not have a hit's records in
/// the caches: the wavefront prefetches them (as the BVH traversal
/// prefetches nodes above the same size).
const PREFETCH_FROM: usize = 16 * 1024;

/// Paths traced together at most (a tile's samples are cut into batches
/// of this many).
const WAVEFRONT: usize = 1024;

impl<V: Variant> PixelRenderer for PathTracer<'_, '_, V> {
    type Scratch = PathScratch;

    fn tile(
        &self,
        ys: std::ops::Range<u32>,
        xs: std::ops::Range<u32>,
        scratch: &mut PathScratch,
        stats: &mut RenderStats,
        out: &mut Vec<Vec3>,
    ) {
        let s = self.scene;
        let spp = self.config.spp;
        let width = s.camera.width() as u64;
        let seed = self.seed;
        // Samples in pixel order (row by row), then sample order: the
        // camera sample (with the pixel's R2 rotation), the pixel's index
        // in the tile and its stream key.
        let w = xs.len();
        let mut jobs = ys
            .clone()
            .flat_map(|y| xs.clone().map(move |x| (x, y)))
            .enumerate()
            .flat_map(|(i, (x, y))| {
                let pixel = y as u64 * width + x as u64;
                let key = mix64(mix64(seed ^ 0xc0ffee) ^ pixel);
                let offset = [
                    (key >> 40) as f32 * (1.0 / (1u64 << 24) as f32),
                    ((key >> 16) & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32),
                ];
                let stream = Rng::pixel_key(seed, pixel);
                (0..spp).map(move |k| (CameraSample { x, y, offset, k }, i, stream))
            })
            .peekable();
        let mut sums: Vec<Vec3> = vec![Vec3::ZERO; w * ys.len()];
        let mut samples = Vec::with_capacity(WAVEFRONT);
        // Each sample's pixel (index in the tile) and stream key.
        let mut owners: Vec<(usize, u64)> = Vec::with_capacity(WAVEFRONT);
        let mut rays = Vec::with_capacity(WAVEFRONT);
        while jobs.peek().is_some() {
            samples.clear();
            owners.clear();
            for (sample, i, stream) in jobs.by_ref().take(WAVEFRONT) {
                samples.push(sample);
                owners.push((i, stream));
            }
            s.camera.rays(&samples, self.config.jitter, &mut rays);
            // Each path started where it lives (`Path::start`).
            let paths = &mut scratch.paths;
            paths.truncate(samples.len());
            paths.resize_with(samples.len(), Path::unstarted);
            for (((sample, &(_, stream)), &ray), p) in
                samples.iter().zip(&owners).zip(&rays).zip(paths.iter_mut())
            {
                stats.camera_rays += 1;
                p.start(ray, Rng::for_pixel_sample(stream, sample.k));
            }
            self.trace_paths(scratch, stats);
            for (p, &(o, _)) in scratch.paths.iter().zip(&owners) {
                if p.l.is_finite() {
                    sums[o] += p.l;
                } else {
                    stats.nonfinite_samples += 1;
                }
            }
        }
        out.extend(sums.into_iter().map(|sum| sum / spp as f32));
    }
}
