//! Direct illumination (SEMANTICS §7).
//!
//! Every light is sampled once per shading point ([`sample`]); the sample
//! carries the direction to the light, the incident term (irradiance at
//! normal incidence for point, spot and directional lights; `L d^2 /
//! (att(d) pdf)` for an area light, `pdf` in solid angle) and the shadow
//! ray, tested with any-hit. [`direct`] sums `bsdf(wo, wi) cos_surf *
//! incident` over lights that are on the geometric side the ray arrived
//! from and unoccluded.
//!
//! An area light picks one of its triangles by area (a CDF), then a point
//! on it uniformly in the solid angle the triangle subtends (Arvo's
//! spherical triangle sampling) when that solid angle is between 0.1 and
//! 6.22 sr, uniformly by area otherwise (pbrt-v4 switches at 3e-4 sr; see
//! `MIN_SPHERICAL_SAMPLE_AREA` for why 0.1): close, large
//! emitters get far less noise. [`emitter_pdf`] gives the same density for
//! a BSDF-sampled ray that meets the emitter, for MIS.
//!
//! `att(d) = a0 + a1 d + a2 d^2`; the default `0 0 1` is the physical
//! inverse-square law.

use crate::geometry::{
    hit_point, spawn_ray, spawn_ray_to, spawn_ray_to_point, Intersector, Ray, SHADOW_EPSILON,
};
use crate::sampling::{
    power_heuristic, sample_cdf, sample_uniform_triangle, Rng, SphericalTriangle, TriangleSetup,
};
use crate::shading::frame::normalize_or;
use crate::shading::{Bsdf, LobeSet, SurfacePoint};
use crate::variant::{General, Variant};
use formats::{Blob, Light};
use glam::{DVec3, Vec3};
use std::f32::consts::PI;

#[cfg(target_arch = "x86_64")]
pub mod lanes;

/// A blob's lights with what sampling them needs precomputed: per emitter
/// triangle (as `blob.emitter_tris` lists them) its vertices, normal,
/// area and [`TriangleSetup`], computed once per render instead of once per
/// light sample, with the same arithmetic (about 120 bytes per emitter
/// triangle).
#[derive(Clone, Debug)]
pub struct Lights<'a> {
    pub blob: &'a Blob<'a>,
    /// Whether shadow rays are traced: only when a shadow may be cast
    /// ([`formats::FeatureSet::SHADOWS`]); otherwise every light sample is
    /// unoccluded and no ray is traced for it.
    pub shadows: bool,
    emitters: Vec<EmitterGeom>,
    /// What the AVX2 lanes read of each emitter triangle and its light,
    /// column by column, for gathers by emitter index.
    #[cfg(target_arch = "x86_64")]
    columns: lanes::EmitterColumns,
}

/// One emitter triangle, ready to sample.
#[derive(Clone, Copy, Debug)]
struct EmitterGeom {
    v: [Vec3; 3],
    /// `v` in `f64`, as solid-angle sampling takes it.
    dv: [DVec3; 3],
    setup: TriangleSetup,
    /// `(v1 - v0) x (v2 - v0)` in `f64`.
    cross: DVec3,
    area: f64,
    /// The emitting (front) face's unit normal; zero if degenerate.
    n: Vec3,
    /// The largest vertex coordinate magnitude (the scale of the rounding
    /// errors [`EmitterGeom::unlit`] allows for).
    reach: f32,
}

impl EmitterGeom {
    fn new(v: [Vec3; 3]) -> EmitterGeom {
        let dv = v.map(|x| x.as_dvec3());
        let cross = (dv[1] - dv[0]).cross(dv[2] - dv[0]);
        EmitterGeom {
            v,
            dv,
            setup: TriangleSetup::new(dv),
            cross,
            area: 0.5 * cross.length(),
            n: cross.normalize_or_zero().as_vec3(),
            reach: v.iter().map(|v| v.abs().max_element()).fold(0.0, f32::max),
        }
    }

    /// Whether no point of this triangle can light a point at `p` with
    /// geometric normal `ng` (arriving side): `p` is behind the emitting
    /// face's plane, or every vertex is behind the plane of `p`'s surface,
    /// each by a margin (1e-5 of the coordinates' scale) far beyond the
    /// rounding of the point drawn on the triangle, of the direction to it
    /// and of the dot products, so that the full computation would find
    /// `cos <= 0` at the light or `wi . ng <= 0` at `p` for every point.
    /// Light sampling (in lanes and scalar) skips such samples before
    /// drawing the point: they would give no contribution (the same
    /// image), and a ceiling above its lamp gives only those. Where the
    /// coordinates are so large or small that the margin over- or
    /// underflows, the test says no (the full computation decides).
    ///
    /// In `f32`: the test's own rounding (a few ulps of the coordinates) is
    /// far below the margin. Its parts are combined without branches
    /// (which way a sample goes is hard to predict).
    #[inline(always)]
    fn unlit(&self, p: Vec3, ng: Vec3) -> bool {
        let tol = 1e-5 * (p.abs().max_element() + self.reach);
        let behind_light = self.n.dot(p - self.v[0]) < -tol;
        let away = |v: Vec3| ng.dot(v - p) < -tol;
        let facing_away = away(self.v[0]) & away(self.v[1]) & away(self.v[2]);
        // A margin that underflowed to zero would vouch for nothing.
        (behind_light | facing_away) & (tol > 0.0)
    }
}

impl<'a> Lights<'a> {
    pub fn new(blob: &'a Blob<'a>) -> Lights<'a> {
        let emitters = blob
            .emitter_tris
            .iter()
            .map(|e| {
                EmitterGeom::new(
                    blob.triangles
                        .get(e.triangle as usize)
                        .map_or([[0.0; 3]; 3], |t| t.v)
                        .map(Vec3::from_array),
                )
            })
            .collect::<Vec<_>>();
        Lights {
            blob,
            shadows: blob.features.contains(formats::FeatureSet::SHADOWS),
            #[cfg(target_arch = "x86_64")]
            columns: lanes::EmitterColumns::new(blob, &emitters),
            emitters,
        }
    }
}

/// One light sample seen from a surface point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the surface point toward the light.
    pub wi: Vec3,
    /// What the BSDF-cosine product multiplies (see the module docs).
    pub incident: Vec3,
    /// The shadow ray and its parameter range `(0, t_max]`.
    pub shadow: Ray,
    pub t_max: f32,
    /// For an area light, the solid-angle density of the sampled point as
    /// the multiple importance sampling weights see it ([`emitter_pdf`],
    /// the same on both sides); `None` for the lights no other strategy
    /// can hit (point, spot, directional).
    pub mis_pdf: Option<f32>,
}

/// The solid-angle density with which light sampling from `p` reaches a
/// point at distance `d` and cosine `cos_light` on the emitter triangle `v`
/// of an area light of total area `light_area`: the triangle is chosen with
/// probability `area_v / light_area`, then a point on it by solid angle
/// (`1 / omega`) or by area (`d^2 / (cos_light area_v)`), as
/// [`sample`] decides from `p`. The selection probability is the exact
/// area ratio here, the sampler's own CDF differs from it by rounding only.
pub fn emitter_pdf(v: [Vec3; 3], p: Vec3, light_area: f32, d: f32, cos_light: f32) -> Option<f32> {
    let dv = v.map(|x| x.as_dvec3());
    let cross = (dv[1] - dv[0]).cross(dv[2] - dv[0]);
    let area = 0.5 * cross.length();
    if cos_light <= 0.0 || area <= 0.0 || light_area <= 0.0 {
        return None;
    }
    match SphericalTriangle::for_sampling(dv, cross, p.as_dvec3()) {
        Some(sph) => emitter_pdf_spherical(area, light_area, sph.omega),
        None => area_solid_angle_pdf(light_area, d, cos_light),
    }
}

/// [`emitter_pdf`] for a triangle of area `area` sampled by its solid angle
/// `omega`.
fn emitter_pdf_spherical(area: f64, light_area: f32, omega: f64) -> Option<f32> {
    let pdf = (area / light_area as f64 / omega) as f32;
    (pdf.is_finite() && pdf > 0.0).then_some(pdf)
}

/// The solid-angle density, seen from distance `d` at cosine `cos_light`
/// to the emitter's normal, of uniform area sampling of an emitter of total
/// area `area`: `d^2 / (cos_light * area)` (triangles picked by area, so
/// every point of the light has it).
pub fn area_solid_angle_pdf(area: f32, d: f32, cos_light: f32) -> Option<f32> {
    let pdf = d * d / (cos_light * area);
    (cos_light > 0.0 && area > 0.0 && pdf.is_finite() && pdf > 0.0).then_some(pdf)
}

/// `a0 + a1 d + a2 d^2`.
pub fn attenuation(a: [f32; 3], d: f32) -> f32 {
    a[0] + a[1] * d + a[2] * d * d
}

/// Radiant intensity of a point light of total `power`.
pub fn point_intensity(power: Vec3) -> Vec3 {
    power / (4.0 * PI)
}

/// The intensity factor of a spot light in direction `cos_axis` to its axis:
/// `max(0, cos)^sharpness` inside the cone, 0 outside.
pub fn spot_falloff(cos_axis: f32, cutoff_deg: f32, sharpness: f32) -> f32 {
    if cos_axis < cutoff_deg.to_radians().cos() {
        0.0
    } else {
        cos_axis.max(0.0).powf(sharpness)
    }
}

/// The direction and distance from `p` to `q`, if they are apart.
fn toward(p: Vec3, q: Vec3) -> Option<(Vec3, f32)> {
    let d = q - p;
    let len = d.length();
    (len > 0.0 && len.is_finite()).then(|| (d / len, len))
}

/// `value / att(d)` when that is finite.
fn attenuated(value: Vec3, att: [f32; 3], d: f32) -> Option<Vec3> {
    let a = attenuation(att, d);
    (a > 0.0).then(|| value / a).filter(|v| v.is_finite())
}

/// The emitter triangle (its index in `Lights::emitters`) of the area
/// light over emitters `first..first + count` that number `u` picks by the
/// light's CDF, and its probability: the first step of an area-light
/// sample, shared by [`sample`] and the lanes' `Pending::queue`. `None`
/// where that sample gives nothing whatever its point: no triangle, a
/// probability or area of zero, or a triangle that cannot light `sp`
/// ([`EmitterGeom::unlit`]: `cos_light` in [`sample`], or
/// `contribution`'s `wi . ng` test, would refuse every point).
#[inline(always)]
fn pick_emitter(
    lights: &Lights,
    first: u32,
    count: u32,
    u: f32,
    p: Vec3,
    ng: Vec3,
) -> Option<(usize, f32)> {
    let tris = lights
        .blob
        .emitter_tris
        .get(first as usize..(first as usize).checked_add(count as usize)?)?;
    let (k, p_tri) = sample_cdf(tris.len(), |i| tris[i].cdf, u)?;
    let e = first as usize + k;
    let g = lights.emitters.get(e)?;
    if p_tri <= 0.0 || g.area <= 0.0 || g.n == Vec3::ZERO || g.unlit(p, ng) {
        return None;
    }
    Some((e, p_tri))
}

/// Samples light `light` from `sp` with the three uniform numbers `u`
/// (used by area lights only). `None` when the light cannot reach `sp`'s
/// side or contributes nothing.
pub fn sample(
    lights: &Lights,
    light: &Light,
    sp: &SurfacePoint,
    u: [f32; 3],
) -> Option<LightSample> {
    let shadow_to = |target: Vec3| spawn_ray_to_point(sp.p, sp.p_err, sp.ng, target);
    let s = match *light {
        Light::Point {
            position,
            power,
            attenuation: att,
        } => {
            let pos = Vec3::from_array(position);
            let (wi, d) = toward(sp.p, pos)?;
            let incident = attenuated(point_intensity(Vec3::from_array(power)), att, d)?;
            LightSample {
                wi,
                incident,
                shadow: shadow_to(pos),
                t_max: 1.0 - SHADOW_EPSILON,
                mis_pdf: None,
            }
        }
        Light::Spot {
            position,
            direction,
            power,
            cutoff_deg,
            sharpness,
            attenuation: att,
        } => {
            let pos = Vec3::from_array(position);
            let (wi, d) = toward(sp.p, pos)?;
            let falloff = spot_falloff(Vec3::from_array(direction).dot(-wi), cutoff_deg, sharpness);
            if falloff <= 0.0 {
                return None;
            }
            let incident = attenuated(point_intensity(Vec3::from_array(power)) * falloff, att, d)?;
            LightSample {
                wi,
                incident,
                shadow: shadow_to(pos),
                t_max: 1.0 - SHADOW_EPSILON,
                mis_pdf: None,
            }
        }
        Light::Directional {
            direction,
            irradiance,
        } => {
            let wi = normalize_or(-Vec3::from_array(direction), Vec3::ZERO);
            LightSample {
                wi,
                incident: Vec3::from_array(irradiance),
                shadow: spawn_ray(sp.p, sp.p_err, sp.ng, wi),
                t_max: f32::INFINITY,
                mis_pdf: None,
            }
        }
        Light::Area {
            attenuation: att,
            radiance,
            first,
            count,
            area: light_area,
            ..
        } => {
            let (e, p_tri) = pick_emitter(lights, first, count, u[0], sp.p, sp.ng)?;
            let g = &lights.emitters[e];
            let (v, cross, area, n_light) = (g.v, g.cross, g.area, g.n);
            // By solid angle where the triangle subtends enough of it, else
            // by area (pbrt-v4's rule); `pdf` is in solid angle at q.
            let sph = SphericalTriangle::for_sampling_from(g.dv, &g.setup, cross, sp.p.as_dvec3());
            let (bary, omega) = match sph {
                Some(sph) => (sph.sample([u[1], u[2]])?, Some(sph.omega)),
                None => (sample_uniform_triangle([u[1], u[2]]), None),
            };
            let (q, q_err) = hit_point(bary, v[0], v[1], v[2]);
            let (wi, d) = toward(sp.p, q)?;
            // Front faces emit only.
            let cos_light = n_light.dot(-wi);
            if cos_light <= 0.0 {
                return None;
            }
            let pdf = match omega {
                Some(omega) => p_tri as f64 / omega,
                None => p_tri as f64 / area * (d as f64 * d as f64) / cos_light as f64,
            } as f32;
            if !pdf.is_finite() || pdf <= 0.0 {
                return None;
            }
            // L cos_light / (att(d) pdf_area) = L d^2 / (att(d) pdf).
            let incident = attenuated(Vec3::from_array(radiance) * (d * d / pdf), att, d)?;
            LightSample {
                wi,
                incident,
                shadow: spawn_ray_to(sp.p, sp.p_err, sp.ng, q, q_err, n_light),
                t_max: 1.0 - SHADOW_EPSILON,
                mis_pdf: match omega {
                    Some(omega) => emitter_pdf_spherical(area, light_area, omega),
                    None => area_solid_angle_pdf(light_area, d, cos_light),
                },
            }
        }
    };
    (s.wi.is_finite() && s.incident.is_finite()).then_some(s)
}

/// Radiance an area light emits toward the ray that hit `sp` (its front
/// faces only); zero for other surfaces.
pub fn emitted(blob: &Blob, sp: &SurfacePoint) -> Vec3 {
    if !sp.is_emitter() || !sp.front {
        return Vec3::ZERO;
    }
    match blob.manifest.lights.get(sp.light as usize) {
        Some(Light::Area { radiance, .. }) => Vec3::from_array(*radiance),
        _ => Vec3::ZERO,
    }
}

/// An emitter reached by a ray that left a surface at distance `d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmitterHit {
    /// `L d^2 / att(d)`: the radiance, with the light's attenuation in
    /// place of the inverse-square law exactly as light sampling has it
    /// (for `0 0 1` this is `L`).
    pub radiance: Vec3,
    /// The density light sampling would have given this point, in solid
    /// angle ([`emitter_pdf`]), for the MIS weight.
    pub light_pdf: f32,
}

/// The emission a ray from the surface point `from` meets at `sp` (an area
/// light's front face) after travelling `d`; `None` for other surfaces.
pub fn emitted_along(blob: &Blob, sp: &SurfacePoint, from: Vec3, d: f32) -> Option<EmitterHit> {
    if !sp.is_emitter() || !sp.front {
        return None;
    }
    let Some(&Light::Area {
        radiance,
        attenuation: att,
        area,
        ..
    }) = blob.manifest.lights.get(sp.light as usize)
    else {
        return None;
    };
    let v = blob.triangles.get(sp.tri as usize)?.v.map(Vec3::from_array);
    let cos_light = sp.ng.dot(sp.wo);
    let light_pdf = emitter_pdf(v, from, area, d, cos_light)?;
    let radiance = attenuated(Vec3::from_array(radiance) * (d * d), att, d)?;
    Some(EmitterHit {
        radiance,
        light_pdf,
    })
}

/// Counts of one direct-lighting estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DirectStats {
    pub shadow_rays: u64,
    /// Light samples dropped because a value was NaN or infinite.
    pub guarded: u64,
}

/// Direct light at `sp` from every light, one sample and one shadow ray
/// each. Lights geometrically behind the surface (the side the ray did not
/// arrive from) contribute nothing, whatever the shading normal says.
///
/// `mis`: the lobes a BSDF-sampled continuation ray will be drawn from, when
/// one is traced and counts the emission it meets. Then an area light's
/// contribution through those lobes is weighted by the power heuristic
/// against that strategy, and the lobes outside the set keep weight 1;
/// with `None` every contribution has weight 1.
pub fn direct<I: Intersector>(
    lights: &Lights,
    accel: &I,
    sp: &SurfacePoint,
    bsdf: &Bsdf,
    mis: Option<LobeSet>,
    rng: &mut Rng,
    stats: &mut DirectStats,
) -> Vec3 {
    direct_v::<General, I>(lights, accel, sp, bsdf, mis, rng, stats)
}

/// [`direct`] with the BSDF evaluated as variant `V` evaluates it; the
/// MIS weights exist only where `V` has area lights.
#[inline]
pub fn direct_v<V: Variant, I: Intersector>(
    lights: &Lights,
    accel: &I,
    sp: &SurfacePoint,
    bsdf: &Bsdf,
    mis: Option<LobeSet>,
    rng: &mut Rng,
    stats: &mut DirectStats,
) -> Vec3 {
    let mut sum = Vec3::ZERO;
    let shadows = lights.shadows;
    let mut traced = 0;
    direct_samples_v::<V>(lights, sp, bsdf, mis, rng, stats, |c, shadow, t_max| {
        // Without `shadows` nothing can cast one: no ray is traced.
        if shadows {
            traced += 1;
            if accel.any_hit(&shadow, t_max) {
                return;
            }
        }
        sum += c;
    });
    stats.shadow_rays += traced;
    sum
}

/// The light samples of [`direct_v`], each with its shadow ray, before
/// any is traced: `shadow(c, ray, t_max)` is called, light by light, for
/// every contribution `c` that counts if `ray` is unoccluded in
/// `(0, t_max]` (the caller counts the rays it traces in
/// `stats.shadow_rays`). [`direct_v`] is
/// the sum of the unoccluded `c` in this order; a renderer that traces the
/// shadow rays of many paths together gets the same sum.
#[inline]
pub fn direct_samples_v<V: Variant>(
    lights: &Lights,
    sp: &SurfacePoint,
    bsdf: &Bsdf,
    mis: Option<LobeSet>,
    rng: &mut Rng,
    stats: &mut DirectStats,
    mut shadow: impl FnMut(Vec3, Ray, f32),
) {
    if bsdf.is_black() {
        return;
    }
    for light in &lights.blob.manifest.lights {
        let u = [rng.uniform(), rng.uniform(), rng.uniform()];
        let Some(s) = sample(lights, light, sp, u) else {
            continue;
        };
        if let Some(c) = contribution::<V>(sp, bsdf, mis, &s, stats) {
            shadow(c, s.shadow, s.t_max);
        }
    }
}

/// What light sample `s` adds at `sp` if its shadow ray is unoccluded
/// (see [`direct_samples_v`]); `None` when nothing, counting a non-finite
/// value in `stats.guarded`.
#[inline(always)]
fn contribution<V: Variant>(
    sp: &SurfacePoint,
    bsdf: &Bsdf,
    mis: Option<LobeSet>,
    s: &LightSample,
    stats: &mut DirectStats,
) -> Option<Vec3> {
    if s.wi.dot(sp.ng) <= 0.0 {
        return None;
    }
    let mut f = bsdf.eval_cos_v::<V>(LobeSet::All, sp.wo, s.wi);
    if let (true, Some(set), Some(light_pdf)) = (V::AREA_LIGHT, mis, s.mis_pdf) {
        let f_set = if set == LobeSet::All {
            f
        } else {
            bsdf.eval_cos_v::<V>(set, sp.wo, s.wi)
        };
        if f_set != Vec3::ZERO {
            let w = power_heuristic(light_pdf, bsdf.pdf_v::<V>(set, sp.wo, s.wi));
            f -= f_set * (1.0 - w);
        }
    }
    if f.cmple(Vec3::ZERO).all() || s.incident == Vec3::ZERO {
        return None;
    }
    let c = f.max(Vec3::ZERO) * s.incident;
    if !c.is_finite() {
        stats.guarded += 1;
        return None;
    }
    Some(c)
}

/// The shadow entries of one wavefront round: a ray, the contribution it
/// carries when unoccluded, and whether the entry holds a sample at all
/// (an area-light sample queued for [`lanes::finish`] may turn out to
/// give none).
#[derive(Clone, Debug, Default)]
pub struct ShadowQueue {
    pub rays: Vec<(Ray, f32)>,
    pub contrib: Vec<Vec3>,
    pub live: Vec<bool>,
    /// Area-light samples waiting for [`lanes::finish`].
    #[cfg(target_arch = "x86_64")]
    pub pending: lanes::Pending,
    /// Each entry's ray prepared for the flat intersector, where
    /// [`lanes::finish`] is asked to (it sizes this to the queue; `None`
    /// for the entries it did not fill).
    #[cfg(target_arch = "x86_64")]
    pub(crate) prepared: Vec<Option<crate::geometry::flat::LaneRay>>,
}

impl ShadowQueue {
    pub fn clear(&mut self) {
        self.rays.clear();
        self.contrib.clear();
        self.live.clear();
        #[cfg(target_arch = "x86_64")]
        {
            self.pending.clear();
            self.prepared.clear();
        }
    }

    pub fn push(&mut self, ray: Ray, t_max: f32, c: Vec3, live: bool) {
        self.rays.push((ray, t_max));
        self.contrib.push(c);
        self.live.push(live);
    }

    /// Reserves an entry for a sample [`lanes::finish`] fills in (dead
    /// until then).
    #[inline(always)]
    pub fn reserve(&mut self) {
        self.reserve_n(1);
    }

    /// [`ShadowQueue::reserve`] `n` times, `n` at most 8. The placeholders
    /// are constants, copied from memory: a `Ray` built on the stack and
    /// copied was read back across two stores, a store-forwarding stall
    /// that cost 5% of the Cornell box.
    #[inline(always)]
    pub fn reserve_n(&mut self, n: usize) {
        const PLACEHOLDERS: [(Ray, f32); 8] = [(
            Ray {
                o: Vec3::ZERO,
                d: Vec3::Z,
            },
            0.0,
        ); 8];
        self.rays.extend_from_slice(&PLACEHOLDERS[..n]);
        self.contrib.extend_from_slice(&[Vec3::ZERO; 8][..n]);
        self.live.extend_from_slice(&[false; 8][..n]);
    }

    pub fn len(&self) -> usize {
        self.rays.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }
}

/// [`direct_samples_v`] for a variant whose materials are one diffuse
/// lobe, into `queue`: the same entries in the same order, from the same
/// random numbers, but an area-light sample only gets its entry reserved
/// and its point on the light chosen here; [`lanes::finish`] computes the
/// rest for all of them at once, the same values bit for bit.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn queue_samples_v<V: Variant>(
    lights: &Lights,
    sp: &SurfacePoint,
    bsdf: &Bsdf,
    mis: Option<LobeSet>,
    rng: &mut Rng,
    stats: &mut DirectStats,
    queue: &mut ShadowQueue,
) {
    debug_assert!(V::SINGLE_DIFFUSE);
    let Some(lobe) = bsdf.lobes.first() else {
        return;
    };
    // With one diffuse lobe, MIS weighs the whole value (set `All`); any
    // other set has no value to weigh.
    let at = lanes::At {
        p: sp.p,
        p_err: sp.p_err,
        ng: sp.ng,
        albedo: lobe.albedo,
        n: lobe.n,
        mis: V::AREA_LIGHT && mis == Some(LobeSet::All),
    };
    for (li, light) in lights.blob.manifest.lights.iter().enumerate() {
        let u = [rng.uniform(), rng.uniform(), rng.uniform()];
        if let Light::Area { .. } = light {
            let slot = queue.len() as u32;
            if queue.pending.queue(lights, li, &at, u, slot) {
                queue.reserve();
            }
            continue;
        }
        let Some(s) = sample(lights, light, sp, u) else {
            continue;
        };
        if let Some(c) = contribution::<V>(sp, bsdf, mis, &s, stats) {
            queue.push(s.shadow, s.t_max, c, true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Accel, Intersector};
    use crate::testutil::SceneBuilder;

    /// `EmitterGeom::unlit` is safe: where it says a point cannot be lit,
    /// every point drawn on the triangle (uniformly, and at its vertices
    /// and edges), computed in `f32` as light sampling computes it, has
    /// `cos <= 0` at the light or `wi . ng <= 0` at the point, also for
    /// points just beyond its margin, at scales from 1e-3 to 1e4 and far
    /// from the origin. And it does catch the points clearly behind.
    #[test]
    fn unlit_points_get_no_light_from_any_point_of_the_triangle() {
        let mut rng = Rng::new(17, 3);
        let mut u = || rng.uniform();
        let (mut unlit, mut clear) = (0, 0);
        for round in 0..3000 {
            let size = [1e-3f32, 1.0, 1e4][round % 3];
            let far = [0.0, 3.0, 1e3][round / 3 % 3];
            let centre = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * size * far;
            let v = [0; 3].map(|_| centre + (Vec3::new(u(), u(), u()) - 0.5) * size);
            let g = EmitterGeom::new(v);
            if g.n == Vec3::ZERO {
                continue;
            }
            let dir = (Vec3::new(u(), u(), u()) - 0.5).normalize_or(Vec3::Z);
            let along = (Vec3::new(u(), u(), u()) - 0.5) * size * 2.0;
            let scale = centre.abs().max_element() + size;
            // Behind the light's plane by 2x the margin, by 0.1 of the
            // size, within rounding of it, or in front; and a surface
            // facing it or away.
            let depth = [4e-5 * scale, 0.1 * size, 1e-7 * scale, -0.1 * size][round % 7 % 4];
            let p = v[0] + along - g.n * depth;
            let ng = match round % 4 {
                0 => dir,
                1 => -g.n,
                2 => g.n,
                _ => (centre - p).normalize_or(Vec3::Z) * -1.0,
            };
            if !g.unlit(p, ng) {
                continue;
            }
            unlit += 1;
            for k in 0..400 {
                let b = match k {
                    0..=2 => {
                        let mut b = [0.0; 3];
                        b[k] = 1.0;
                        b
                    }
                    3..=20 => {
                        let t = u();
                        [t, 1.0 - t, 0.0]
                    }
                    _ => sample_uniform_triangle([u(), u()]),
                };
                let (q, _) = hit_point(b, v[0], v[1], v[2]);
                let Some((wi, _)) = toward(p, q) else {
                    continue;
                };
                let dead = g.n.dot(-wi) <= 0.0 || wi.dot(ng) <= 0.0;
                assert!(dead, "round {round}: {v:?} p {p:?} ng {ng:?} b {b:?}");
            }
            if depth == 0.1 * size {
                clear += 1;
            }
        }
        assert!(
            unlit > 500 && clear > 200,
            "{unlit} unlit, {clear} clearly behind"
        );
    }

    /// Irradiance from a point light on a facing plane: I cos / att(d).
    #[test]
    fn point_light_irradiance_on_a_plane() {
        let power = [100.0, 50.0, 25.0];
        let att = [0.5, 0.25, 1.0];
        let light_pos = Vec3::new(0.3, -0.2, 2.0);
        let mut b = SceneBuilder::new();
        b.quad_z(0.0, 10.0, 0);
        b.light(Light::Point {
            position: light_pos.to_array(),
            power,
            attenuation: att,
        });
        let bytes = b.finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = formats::Blob::parse(buf.as_bytes()).unwrap();
        let accel = Accel::new(&blob);
        for (x, y) in [(0.0, 0.0), (1.5, -0.7), (-3.0, 2.0)] {
            let o = Vec3::new(x, y, 5.0);
            let ray = Ray::new(o, Vec3::NEG_Z);
            let hit = accel.closest_hit(&ray, f32::INFINITY).unwrap();
            let sp = SurfacePoint::new(&blob, &ray, &hit);
            let s = sample(&Lights::new(&blob), &blob.manifest.lights[0], &sp, [0.5; 3]).unwrap();
            let to = light_pos - Vec3::new(x, y, 0.0);
            let d = to.length();
            let cos = to.z / d;
            let want =
                Vec3::from_array(power) / (4.0 * PI) / (att[0] + att[1] * d + att[2] * d * d);
            // E = incident * cos.
            let e = s.incident * s.wi.dot(sp.ng);
            assert!(
                (e - want * cos).abs().max_element() < 1e-5 * want.x,
                "{e:?} vs {:?}",
                want * cos
            );
            assert!(!accel.any_hit(&s.shadow, s.t_max));
        }
    }

    #[test]
    fn spot_cone_and_falloff() {
        assert_eq!(spot_falloff(1.0, 30.0, 5.0), 1.0);
        assert_eq!(spot_falloff(0.8, 30.0, 5.0), 0.0);
        assert!((spot_falloff(0.9, 30.0, 2.0) - 0.81).abs() < 1e-6);
        // A 180-degree cone lights everything; behind the axis only with sharpness 0.
        assert_eq!(spot_falloff(-0.5, 180.0, 0.0), 1.0);
        assert_eq!(spot_falloff(-0.5, 180.0, 2.0), 0.0);
    }

    /// An area light's estimate averages to the closed form for a small
    /// emitter far away: E ~ L A cos cos / d^2.
    #[test]
    fn area_light_estimate_matches_the_small_source_limit() {
        let mut b = SceneBuilder::new();
        b.quad_z(0.0, 10.0, 0);
        // A 0.2 x 0.2 emitter at height 4 facing down.
        let radiance = 50.0;
        let l = b.area_light_quad_facing_down(4.0, 0.1, radiance);
        let bytes = b.finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = formats::Blob::parse(buf.as_bytes()).unwrap();
        let accel = Accel::new(&blob);
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::NEG_Z);
        let hit = accel.closest_hit(&ray, f32::INFINITY).unwrap();
        let sp = SurfacePoint::new(&blob, &ray, &hit);
        let mut rng = Rng::new(0, 1);
        let n = 4000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = [rng.uniform(), rng.uniform(), rng.uniform()];
            if let Some(s) = sample(&Lights::new(&blob), &blob.manifest.lights[l], &sp, u) {
                assert!(!accel.any_hit(&s.shadow, s.t_max));
                sum += (s.incident.x * s.wi.dot(sp.ng)) as f64;
            }
        }
        let want = radiance as f64 * 0.04 / 16.0;
        assert!(
            (sum / n as f64 - want).abs() < 0.01 * want,
            "{} vs {want}",
            sum / n as f64
        );
        // Seen from above, the emitter's back face emits nothing.
        let up = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
        let h = accel.closest_hit(&up, f32::INFINITY).unwrap();
        assert_eq!(
            emitted(&blob, &SurfacePoint::new(&blob, &up, &h)),
            Vec3::ZERO
        );
        let from_below = Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::Z);
        let h = accel.closest_hit(&from_below, f32::INFINITY).unwrap();
        assert_eq!(
            emitted(&blob, &SurfacePoint::new(&blob, &from_below, &h)),
            Vec3::splat(radiance)
        );
    }

    #[test]
    fn occluded_light_is_blocked_and_lights_behind_are_ignored() {
        let mut b = SceneBuilder::new();
        b.quad_z(0.0, 10.0, 0);
        b.quad_z(1.0, 0.5, 0); // a small occluder between plane and light
        b.light(Light::Point {
            position: [0.0, 0.0, 2.0],
            power: [10.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        });
        b.light(Light::Point {
            position: [3.0, 0.0, -2.0],
            power: [10.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        });
        let bytes = b.finish();
        let buf = formats::AlignedBuf::new(&bytes);
        let blob = formats::Blob::parse(buf.as_bytes()).unwrap();
        let accel = Accel::new(&blob);
        let materials = crate::shading::Materials::new(&blob).unwrap();
        let lights = Lights::new(&blob);
        let mut bsdf = Bsdf::default();
        let mut stats = DirectStats::default();
        let mut rng = Rng::new(0, 0);
        let mut direct_at = |o: Vec3, stats: &mut DirectStats| {
            let ray = Ray::new(o, Vec3::NEG_Z);
            let hit = accel.closest_hit(&ray, f32::INFINITY).unwrap();
            let sp = SurfacePoint::new(&blob, &ray, &hit);
            materials.bsdf(&sp, &mut bsdf);
            direct(&lights, &accel, &sp, &bsdf, None, &mut rng, stats)
        };
        // Under the occluder: shadowed; the other light is below the plane.
        assert_eq!(direct_at(Vec3::new(0.1, 0.1, 0.5), &mut stats), Vec3::ZERO);
        assert_eq!(stats.shadow_rays, 1);
        // Away from the occluder: lit.
        assert!(direct_at(Vec3::new(2.0, 0.0, 0.5), &mut stats).x > 0.0);
    }
}
