//! Surfaces and their BSDFs (SEMANTICS §4-6).
//!
//! - [`SurfacePoint`]: what a hit means: position with error bound, the
//!   geometric normal (which decides the side), the interpolated shading
//!   normal, texture coordinates and their derivatives, all flipped to the
//!   side the ray arrives from.
//! - [`Materials`]: each manifest material's flattened BSDF tree turned once
//!   into a list of leaf lobes, each with the chain of normal/bump maps above
//!   it (an inner frame transform applies first, then the outer ones).
//! - [`Bsdf`]: the lobes resolved at one surface point (textures looked up,
//!   frames perturbed), evaluated as `sum f(wo, wi) max(0, n . wi)`.
//!
//! `diffuse`: f = albedo / pi. `phong`: f = albedo (s + 2) / (2 pi)
//! max(0, cos a)^s with `a` the angle between `wi` and the mirror of `wo`.

pub mod frame;
pub mod texture;

use crate::geometry::{hit_point, Hit, Ray};
use crate::sampling::{
    cos_pow_between, cosine_hemisphere_pdf, phong_lobe_pdf_between, sample_cosine_hemisphere,
    sample_phong_lobe, to_world,
};
use crate::variant::{General, Variant};
use formats::{
    Blob, BsdfNode, ColorSource, ScalarSource, NO_LIGHT, SHADING_HAS_NORMALS, SHADING_HAS_UVS,
};
use frame::{coordinate_system, face_forward, normalize_or, Frame};
use glam::{DVec3, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};
use texture::Texture;

/// A ray's hit, ready for shading.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: Vec3,
    /// Conservative per-axis bound on the error of `p`.
    pub p_err: Vec3,
    /// Unit geometric normal on the side the ray arrived from.
    pub ng: Vec3,
    /// Unit shading normal (interpolated, or `ng`), on the same side.
    pub ns: Vec3,
    /// Whether the ray hit the front (CCW) face.
    pub front: bool,
    /// Unit direction back toward the ray origin.
    pub wo: Vec3,
    pub uv: Vec2,
    /// The front-side frame (before the flip), which maps are applied to.
    pub frame: Frame,
    /// The front-side geometric normal.
    pub ng_front: Vec3,
    pub tri: u32,
    pub material: u32,
    /// The light this triangle emits for, or [`formats::NO_LIGHT`].
    pub light: u32,
}

impl SurfacePoint {
    /// The shading data of `hit` on the blob's triangle, everything computed.
    pub fn new(blob: &Blob, ray: &Ray, hit: &Hit) -> SurfacePoint {
        Self::new_in::<General>(blob, ray, hit)
    }

    /// [`SurfacePoint::new`] computing only what variant `V` uses: texture
    /// coordinates and the uv frame only with textures or maps, shading
    /// normals only where `V` has them (`uv` is zero and the frame's
    /// derivatives are zero otherwise).
    #[inline]
    pub fn new_in<V: Variant>(blob: &Blob, ray: &Ray, hit: &Hit) -> SurfacePoint {
        Self::new_with::<V>(blob, ray, hit, &[])
    }

    /// [`SurfacePoint::new_in`] with the front faces' geometric normals
    /// `normals[i]` ([`front_normal`] of each triangle) where given (empty:
    /// computed here): the same surface point.
    #[inline]
    pub fn new_with<V: Variant>(
        blob: &Blob,
        ray: &Ray,
        hit: &Hit,
        normals: &[Vec3],
    ) -> SurfacePoint {
        let i = hit.tri as usize;
        let v = blob.triangles[i].v.map(Vec3::from_array);
        let (p, p_err) = hit_point(hit.b, v[0], v[1], v[2]);
        let dv = v.map(|x| x.as_dvec3());
        let ng_front = match normals.get(i) {
            Some(&n) => n,
            None => front_normal(v),
        };
        let front = ng_front.dot(ray.d) <= 0.0;
        let side = if front { 1.0 } else { -1.0 };

        let sh = &blob.shading[i];
        let b = hit.b;
        let lerp3 = |a: [[f32; 3]; 3]| {
            b[0] * Vec3::from(a[0]) + b[1] * Vec3::from(a[1]) + b[2] * Vec3::from(a[2])
        };
        let ns_front = if V::SHADING_NORMALS && sh.flags & SHADING_HAS_NORMALS != 0 {
            face_forward(normalize_or(lerp3(sh.n), ng_front), ng_front)
        } else {
            ng_front
        };
        let (uv, dpdu, dpdv) = if V::UVS {
            // pbrt's default uvs (0,0), (1,0), (1,1) when the face has none.
            let uvs = if sh.flags & SHADING_HAS_UVS != 0 {
                sh.uv.map(Vec2::from_array)
            } else {
                [Vec2::ZERO, Vec2::X, Vec2::ONE]
            };
            let uv = b[0] * uvs[0] + b[1] * uvs[1] + b[2] * uvs[2];
            if V::MAPS {
                let (dpdu, dpdv) = uv_derivatives(dv, uvs, ng_front);
                (uv, dpdu, dpdv)
            } else {
                (uv, Vec3::ZERO, Vec3::ZERO)
            }
        } else {
            (Vec2::ZERO, Vec3::ZERO, Vec3::ZERO)
        };
        let info = blob.tri_info[i];
        SurfacePoint {
            p,
            p_err,
            ng: side * ng_front,
            ns: side * ns_front,
            front,
            wo: normalize_or(-ray.d, side * ng_front),
            uv,
            frame: Frame {
                n: ns_front,
                dpdu,
                dpdv,
            },
            ng_front,
            tri: hit.tri,
            material: info.material,
            light: info.light,
        }
    }

    /// Whether the hit triangle belongs to an area light.
    pub fn is_emitter(&self) -> bool {
        self.light != NO_LIGHT
    }
}

/// The unit normal of the front (CCW) face of triangle `v`, computed in
/// `f64` so that tiny triangles still have one; `+z` for a degenerate one.
#[inline]
pub fn front_normal(v: [Vec3; 3]) -> Vec3 {
    let dv = v.map(|x| x.as_dvec3());
    normalize_or(
        (dv[1] - dv[0])
            .cross(dv[2] - dv[0])
            .normalize_or_zero()
            .as_vec3(),
        Vec3::Z,
    )
}

/// dp/du and dp/dv of a triangle (pbrt-v4's `Triangle`), or any tangent
/// basis when the uv mapping is degenerate.
fn uv_derivatives(p: [DVec3; 3], uv: [Vec2; 3], ng: Vec3) -> (Vec3, Vec3) {
    let duv02 = (uv[0] - uv[2]).as_dvec2();
    let duv12 = (uv[1] - uv[2]).as_dvec2();
    let (dp02, dp12) = (p[0] - p[2], p[1] - p[2]);
    let det = duv02.x * duv12.y - duv02.y * duv12.x;
    if det.abs() >= 1e-12 {
        let inv = 1.0 / det;
        let dpdu = ((duv12.y * dp02 - duv02.y * dp12) * inv).as_vec3();
        let dpdv = ((duv02.x * dp12 - duv12.x * dp02) * inv).as_vec3();
        if dpdu.cross(dpdv).length_squared() > 0.0 && dpdu.is_finite() && dpdv.is_finite() {
            return (dpdu, dpdv);
        }
    }
    coordinate_system(ng)
}

/// The kind of one BSDF lobe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LobeKind {
    Diffuse,
    Phong { sharpness: f32 },
}

/// One lobe resolved at a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lobe {
    pub kind: LobeKind,
    pub albedo: Vec3,
    /// Unit shading normal of this lobe, on the side the ray arrived from.
    pub n: Vec3,
}

impl Lobe {
    /// The BSDF value f(wo, wi) (without the cosine).
    pub fn f(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self.kind {
            LobeKind::Diffuse => self.albedo * FRAC_1_PI,
            LobeKind::Phong { sharpness: s } => {
                // Zero outside the hemisphere around the mirror direction,
                // also at s = 0: the lobe's support is where its sampling
                // density lives (docs/decisions.md).
                let axis = normalize_or(self.mirror(wo), self.n);
                self.albedo * ((s + 2.0) / (2.0 * PI) * cos_pow_between(s, axis, wi))
            }
        }
    }
}

/// The BSDF at one surface point: the sum of its lobes.
#[derive(Clone, Debug, Default)]
pub struct Bsdf {
    pub lobes: Vec<Lobe>,
}

impl Bsdf {
    /// `sum over lobes f(wo, wi) max(0, n . wi)`, the reflected radiance per
    /// unit irradiance arriving perpendicular from `wi`. The caller makes sure
    /// that `wi` is on the geometric side the ray arrived from.
    pub fn eval_cos(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.lobes.iter().fold(Vec3::ZERO, |acc, l| {
            let cos = l.n.dot(wi);
            if cos > 0.0 {
                acc + l.f(wo, wi) * cos
            } else {
                acc
            }
        })
    }

    /// Whether it reflects nothing (empty material or null material).
    pub fn is_black(&self) -> bool {
        self.lobes.is_empty()
    }

    /// [`Bsdf::eval_cos_in`] for variant `V`: a variant without phong lobes
    /// or sums has one diffuse lobe at most, evaluated directly.
    #[inline]
    pub fn eval_cos_v<V: Variant>(&self, set: LobeSet, wo: Vec3, wi: Vec3) -> Vec3 {
        if V::SINGLE_DIFFUSE {
            return match (set, self.lobes.first()) {
                (LobeSet::All, Some(l)) => l.albedo * (FRAC_1_PI * l.n.dot(wi).max(0.0)),
                _ => Vec3::ZERO,
            };
        }
        self.eval_cos_in(set, wo, wi)
    }

    /// [`Bsdf::pdf`] for variant `V` (see [`Bsdf::eval_cos_v`]).
    #[inline]
    pub fn pdf_v<V: Variant>(&self, set: LobeSet, wo: Vec3, wi: Vec3) -> f32 {
        if V::SINGLE_DIFFUSE {
            return match (set, self.lobes.first()) {
                (LobeSet::All, Some(l)) => cosine_hemisphere_pdf(l.n.dot(wi)),
                _ => 0.0,
            };
        }
        self.pdf(set, wo, wi)
    }

    /// [`Bsdf::sample`] for variant `V`: one diffuse lobe is sampled by
    /// its cosine, with weight `albedo` (f cos / pdf cancels exactly).
    #[inline]
    pub fn sample_v<V: Variant>(
        &self,
        set: LobeSet,
        wo: Vec3,
        ng: Vec3,
        u_lobe: f32,
        u: [f32; 2],
    ) -> Option<BsdfSample> {
        if V::SINGLE_DIFFUSE {
            let l = self.lobes.first().filter(|_| set == LobeSet::All)?;
            let wi = to_world(l.n, sample_cosine_hemisphere(u));
            let pdf = cosine_hemisphere_pdf(l.n.dot(wi));
            if wi.dot(ng) <= 0.0 || pdf <= 0.0 || !wi.is_finite() {
                return None;
            }
            return Some(BsdfSample {
                wi,
                weight: l.albedo,
                pdf,
            });
        }
        self.sample(set, wo, ng, u_lobe, u)
    }

    /// Whether `set` has a lobe to sample here, for variant `V`.
    #[inline]
    pub fn can_sample_v<V: Variant>(&self, set: LobeSet) -> bool {
        if V::SINGLE_DIFFUSE {
            return set == LobeSet::All && !self.lobes.is_empty();
        }
        self.can_sample(set)
    }

    /// [`Bsdf::eval_cos`] over the lobes of `set` only.
    pub fn eval_cos_in(&self, set: LobeSet, wo: Vec3, wi: Vec3) -> Vec3 {
        self.lobes
            .iter()
            .filter(|l| set.contains(l))
            .fold(Vec3::ZERO, |acc, l| {
                let cos = l.n.dot(wi);
                if cos > 0.0 {
                    acc + l.f(wo, wi) * cos
                } else {
                    acc
                }
            })
    }

    /// Whether `set` has a lobe to sample here.
    pub fn can_sample(&self, set: LobeSet) -> bool {
        self.lobes.iter().any(|l| set.contains(l))
    }

    /// The solid-angle density with which [`Bsdf::sample`] over `set`
    /// returns `wi`: the lobes' densities mixed by their selection weights.
    pub fn pdf(&self, set: LobeSet, wo: Vec3, wi: Vec3) -> f32 {
        let (mut sum, mut total) = (0.0f32, 0.0f32);
        for l in self.lobes.iter().filter(|l| set.contains(l)) {
            let w = l.weight();
            total += w;
            sum += w * l.pdf(wo, wi);
        }
        if total > 0.0 {
            sum / total
        } else {
            0.0
        }
    }

    /// Samples a direction from the lobes of `set`: a lobe is chosen in
    /// proportion to its mean albedo with `u_lobe`, then a direction from its
    /// density with `u`. The weight is `sum_set f cos / pdf` (every lobe of
    /// the set evaluated, with the mixture pdf), so that a sum of lobes is
    /// one estimator. `None` when nothing can be sampled, or the direction
    /// leaves the geometric side `ng` the ray arrived from (reflection only)
    /// or carries nothing.
    pub fn sample(
        &self,
        set: LobeSet,
        wo: Vec3,
        ng: Vec3,
        u_lobe: f32,
        u: [f32; 2],
    ) -> Option<BsdfSample> {
        let total: f32 = self
            .lobes
            .iter()
            .filter(|l| set.contains(l))
            .map(Lobe::weight)
            .sum();
        if total <= 0.0 || !total.is_finite() {
            return None;
        }
        let mut pick = u_lobe * total;
        let mut chosen = None;
        for l in self.lobes.iter().filter(|l| set.contains(l)) {
            chosen = Some(l);
            pick -= l.weight();
            if pick < 0.0 {
                break;
            }
        }
        let wi = chosen?.sample_dir(wo, u);
        if wi.dot(ng) <= 0.0 || !wi.is_finite() {
            return None;
        }
        let pdf = self.pdf(set, wo, wi);
        let f = self.eval_cos_in(set, wo, wi);
        if pdf.is_nan() || pdf <= 0.0 || f == Vec3::ZERO {
            return None;
        }
        let weight = f / pdf;
        weight.is_finite().then_some(BsdfSample { wi, weight, pdf })
    }
}

/// Which lobes a sampling strategy draws from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LobeSet {
    /// Every lobe (path tracing).
    All,
    /// The phong lobes only (recursive ray tracing follows glossy reflection).
    Glossy,
}

impl LobeSet {
    pub fn contains(self, l: &Lobe) -> bool {
        match self {
            LobeSet::All => true,
            LobeSet::Glossy => matches!(l.kind, LobeKind::Phong { .. }),
        }
    }
}

/// A direction sampled from a [`Bsdf`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfSample {
    pub wi: Vec3,
    /// `f cos / pdf` over the sampled lobe set.
    pub weight: Vec3,
    /// Solid-angle density of `wi`.
    pub pdf: f32,
}

impl Lobe {
    /// The selection weight of this lobe in a sum: its mean albedo.
    pub fn weight(&self) -> f32 {
        (self.albedo.x + self.albedo.y + self.albedo.z) / 3.0
    }

    /// The mirror direction of `wo` about this lobe's normal.
    pub fn mirror(&self, wo: Vec3) -> Vec3 {
        2.0 * self.n.dot(wo) * self.n - wo
    }

    /// A direction from this lobe's own density: cosine-weighted around `n`
    /// for diffuse, the phong lobe around the mirror direction for phong.
    pub fn sample_dir(&self, wo: Vec3, u: [f32; 2]) -> Vec3 {
        match self.kind {
            LobeKind::Diffuse => to_world(self.n, sample_cosine_hemisphere(u)),
            LobeKind::Phong { sharpness } => {
                let axis = normalize_or(self.mirror(wo), self.n);
                to_world(axis, sample_phong_lobe(sharpness, u))
            }
        }
    }

    /// The solid-angle density of [`Lobe::sample_dir`].
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self.kind {
            LobeKind::Diffuse => cosine_hemisphere_pdf(self.n.dot(wi)),
            LobeKind::Phong { sharpness } => {
                let axis = normalize_or(self.mirror(wo), self.n);
                phong_lobe_pdf_between(sharpness, axis, wi)
            }
        }
    }
}

/// Why a material cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MaterialError {
    #[error("material `{0}` unfolds into more than {MAX_LEAVES} lobes")]
    TooComplex(String),
}

/// Upper bound on the lobes of one material once shared subtrees are unfolded.
pub const MAX_LEAVES: usize = 1024;

/// One leaf of a material tree with the frame transforms above it.
#[derive(Clone, Debug, PartialEq)]
struct LeafPath {
    leaf: u32,
    /// Map nodes from the innermost (applied first) to the outermost.
    maps: Vec<u32>,
}

/// Every material's tree unfolded into leaf paths, once per render.
#[derive(Clone, Debug)]
pub struct Materials<'a> {
    blob: &'a Blob<'a>,
    paths: Vec<Vec<LeafPath>>,
    textures: Vec<Texture<'a>>,
    /// Per material: the albedo of its one diffuse lobe where that is all
    /// it is, with a constant albedo and no map (what `bsdf_in` would
    /// resolve it to, for the variants that can take the short way).
    constant_diffuse: Vec<Option<Vec3>>,
}

/// An albedo as materials use it, constant or looked up: negative
/// components clamped to 0, black if not finite.
fn albedo_value(v: Vec3) -> Vec3 {
    if v.is_finite() {
        v.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    }
}

impl<'a> Materials<'a> {
    pub fn new(blob: &'a Blob<'a>) -> Result<Materials<'a>, MaterialError> {
        let paths = blob
            .manifest
            .materials
            .iter()
            .map(unfold)
            .collect::<Result<_, _>>()?;
        let textures = blob
            .manifest
            .textures
            .iter()
            .map(|d| Texture::new(d, blob.texels))
            .collect();
        let constant_diffuse = blob
            .manifest
            .materials
            .iter()
            .zip(&paths)
            .map(|(mat, paths): (_, &Vec<LeafPath>)| match paths.as_slice() {
                [p] if p.maps.is_empty() => match mat.nodes.get(p.leaf as usize) {
                    Some(BsdfNode::Diffuse {
                        albedo: ColorSource::Const(v),
                    }) => Some(albedo_value(Vec3::from_array(*v))),
                    _ => None,
                },
                _ => None,
            })
            .collect();
        Ok(Materials {
            blob,
            paths,
            textures,
            constant_diffuse,
        })
    }

    /// The albedo of every material's one diffuse lobe, zero for a material
    /// with no lobe, as [`Materials::bsdf_in`] resolves them in a variant
    /// with one diffuse lobe and no maps; `None` if some material is neither
    /// (its lobe's albedo is looked up, or it has more than one).
    pub fn diffuse_albedos(&self) -> Option<Vec<Vec3>> {
        self.constant_diffuse
            .iter()
            .zip(&self.paths)
            .map(|(c, paths)| match c {
                Some(albedo) => Some(*albedo),
                None => paths.is_empty().then_some(Vec3::ZERO),
            })
            .collect()
    }

    /// The texture with this manifest index (black if out of range).
    pub fn texture(&self, i: u32) -> Option<&Texture<'a>> {
        self.textures.get(i as usize)
    }

    /// Resolves the material of `sp` into `out` (cleared first): textures
    /// looked up, frame transforms applied, normals flipped to the ray's side.
    pub fn bsdf(&self, sp: &SurfacePoint, out: &mut Bsdf) {
        self.bsdf_in::<General>(sp, out)
    }

    /// [`Materials::bsdf`] for a surface point made by
    /// [`SurfacePoint::new_in::<V>`]: map chains only where `V` has maps.
    #[inline]
    pub fn bsdf_in<V: Variant>(&self, sp: &SurfacePoint, out: &mut Bsdf) {
        out.lobes.clear();
        let m = sp.material as usize;
        // The short way: one diffuse lobe of constant albedo, no map (the
        // same lobe as the loop below gives it).
        if V::SINGLE_DIFFUSE && !V::MAPS {
            if let Some(&Some(albedo)) = self.constant_diffuse.get(m) {
                if albedo != Vec3::ZERO {
                    let side = if sp.front { 1.0 } else { -1.0 };
                    out.lobes.push(Lobe {
                        kind: LobeKind::Diffuse,
                        albedo,
                        n: side * sp.frame.n,
                    });
                }
                return;
            }
        }
        let (Some(mat), Some(paths)) = (self.blob.manifest.materials.get(m), self.paths.get(m))
        else {
            return;
        };
        let side = if sp.front { 1.0 } else { -1.0 };
        for path in paths {
            let mut frame = sp.frame;
            for &mi in path.maps.iter().filter(|_| V::MAPS) {
                frame = match &mat.nodes[mi as usize] {
                    BsdfNode::NormalMap { texture, .. } => match self.texture(*texture) {
                        Some(t) => frame::normal_map(frame, t, sp.uv, sp.ng_front),
                        None => frame,
                    },
                    BsdfNode::BumpMap {
                        texture,
                        scale,
                        channel,
                        ..
                    } => match self.texture(*texture) {
                        Some(t) => frame::bump_map(frame, t, *scale, *channel, sp.uv, sp.ng_front),
                        None => frame,
                    },
                    _ => frame,
                };
            }
            let n = side * frame.n;
            let lobe = match &mat.nodes[path.leaf as usize] {
                BsdfNode::Diffuse { albedo } => Lobe {
                    kind: LobeKind::Diffuse,
                    albedo: self.color(albedo, sp.uv),
                    n,
                },
                BsdfNode::Phong { albedo, sharpness } => Lobe {
                    kind: LobeKind::Phong {
                        sharpness: self.scalar(sharpness, sp.uv),
                    },
                    albedo: self.color(albedo, sp.uv),
                    n,
                },
                _ => continue,
            };
            if lobe.albedo != Vec3::ZERO {
                out.lobes.push(lobe);
            }
        }
    }

    fn color(&self, c: &ColorSource, uv: Vec2) -> Vec3 {
        albedo_value(match c {
            ColorSource::Const(v) => Vec3::from_array(*v),
            ColorSource::Texture { texture } => self
                .texture(*texture)
                .map_or(Vec3::ZERO, |t| t.lookup(uv).truncate()),
        })
    }

    fn scalar(&self, s: &ScalarSource, uv: Vec2) -> f32 {
        let v = match s {
            ScalarSource::Const(v) => *v,
            ScalarSource::Texture {
                texture,
                channel,
                scale,
            } => {
                scale
                    * self
                        .texture(*texture)
                        .map_or(0.0, |t| t.lookup(uv)[(*channel as usize).min(3)])
            }
        };
        if v.is_finite() {
            v.max(0.0)
        } else {
            0.0
        }
    }
}

/// Unfolds a material tree (children before parents, so indices decrease
/// going down and the walk terminates) into its leaf paths.
fn unfold(mat: &formats::Material) -> Result<Vec<LeafPath>, MaterialError> {
    let too_complex = || MaterialError::TooComplex(mat.name.clone());
    let mut out = Vec::new();
    // (node, maps from the outermost down to this node)
    let mut stack: Vec<(u32, Vec<u32>)> = vec![(mat.root, Vec::new())];
    let mut visits = 0usize;
    while let Some((i, maps)) = stack.pop() {
        visits += 1;
        if visits > 16 * MAX_LEAVES {
            return Err(too_complex());
        }
        let Some(node) = mat.nodes.get(i as usize) else {
            continue;
        };
        match node {
            BsdfNode::Diffuse { .. } | BsdfNode::Phong { .. } => {
                if out.len() == MAX_LEAVES {
                    return Err(too_complex());
                }
                // Innermost map first.
                out.push(LeafPath {
                    leaf: i,
                    maps: maps.iter().rev().copied().collect(),
                });
            }
            BsdfNode::Sum(children) => {
                // Reverse, so that leaves come out in document order.
                for &c in children.iter().rev() {
                    if c < i {
                        stack.push((c, maps.clone()));
                    }
                }
            }
            BsdfNode::NormalMap { inner, .. } | BsdfNode::BumpMap { inner, .. } => {
                if *inner < i {
                    let mut m = maps;
                    m.push(i);
                    stack.push((*inner, m));
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::Material;

    fn mat(nodes: Vec<BsdfNode>) -> Material {
        let root = nodes.len() as u32 - 1;
        Material {
            name: "m".into(),
            nodes,
            root,
        }
    }

    fn diffuse(a: f32) -> BsdfNode {
        BsdfNode::Diffuse {
            albedo: ColorSource::Const([a; 3]),
        }
    }

    #[test]
    fn unfolds_sums_and_map_chains() {
        // root = Sum(normal(bump(d0)), d1)
        let m = mat(vec![
            diffuse(0.1),
            diffuse(0.2),
            BsdfNode::BumpMap {
                texture: 0,
                scale: 1.0,
                channel: 0,
                inner: 0,
            },
            BsdfNode::NormalMap {
                texture: 0,
                inner: 2,
            },
            BsdfNode::Sum(vec![3, 1]),
        ]);
        let paths = unfold(&m).unwrap();
        assert_eq!(
            paths,
            vec![
                LeafPath {
                    leaf: 0,
                    maps: vec![2, 3]
                },
                LeafPath {
                    leaf: 1,
                    maps: vec![]
                }
            ]
        );
    }

    #[test]
    fn exponential_sharing_is_rejected_not_hung() {
        let mut nodes = vec![diffuse(0.5)];
        for i in 0..64u32 {
            nodes.push(BsdfNode::Sum(vec![i, i]));
        }
        assert!(matches!(
            unfold(&mat(nodes)),
            Err(MaterialError::TooComplex(_))
        ));
    }

    #[test]
    fn lobes_evaluate_their_formulas() {
        let n = Vec3::Z;
        let d = Lobe {
            kind: LobeKind::Diffuse,
            albedo: Vec3::splat(0.5),
            n,
        };
        let wi = Vec3::new(0.6, 0.0, 0.8);
        assert!((d.f(n, wi) - Vec3::splat(0.5 / PI)).length() < 1e-7);
        let bsdf = Bsdf { lobes: vec![d] };
        assert!((bsdf.eval_cos(n, wi).x - 0.5 / PI * 0.8).abs() < 1e-7);
        // Light below the shading normal contributes nothing.
        assert_eq!(bsdf.eval_cos(n, -wi), Vec3::ZERO);
        // Phong: at the mirror direction cos a = 1; at 60 degrees off, cos a = 1/2.
        let s = 10.0;
        let p = Lobe {
            kind: LobeKind::Phong { sharpness: s },
            albedo: Vec3::ONE,
            n,
        };
        let wo = Vec3::new(-0.6, 0.0, 0.8);
        let peak = (s + 2.0) / (2.0 * PI);
        assert!((p.f(wo, wi).x - peak).abs() < 1e-5);
        let wi60 = Vec3::new(0.6, 0.0, 0.8).normalize();
        let r = Vec3::new(0.6, 0.0, 0.8);
        let off = (r * 0.5 + r.cross(Vec3::Y).normalize() * 0.75f32.sqrt()).normalize();
        assert!((p.f(wo, off).x - peak * 0.5f32.powf(s)).abs() < 1e-5);
        assert!(p.f(wo, wi60).x > p.f(wo, off).x);
        // Sharpness 0 is the diffuse lobe.
        let p0 = Lobe {
            kind: LobeKind::Phong { sharpness: 0.0 },
            albedo: Vec3::ONE,
            n,
        };
        assert!((p0.f(wo, -wo + 2.0 * Vec3::Z).x - 1.0 / PI).abs() < 1e-6);
    }
}

#[cfg(test)]
mod surface_tests {
    use super::*;
    use crate::geometry::{Accel, Intersector};
    use crate::lights::{direct, DirectStats};
    use crate::sampling::Rng;
    use crate::testutil::SceneBuilder;
    use formats::{AlignedBuf, Light};

    fn hit<'a>(blob: &'a Blob<'a>, o: Vec3, d: Vec3) -> SurfacePoint {
        let ray = Ray::new(o, d);
        let h = Accel::new(blob).closest_hit(&ray, f32::INFINITY).unwrap();
        SurfacePoint::new(blob, &ray, &h)
    }

    #[test]
    fn frame_is_flipped_to_the_arrival_side() {
        let mut b = SceneBuilder::new();
        b.quad_z(0.0, 1.0, 0);
        let bytes = b.finish();
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let top = hit(&blob, Vec3::new(0.2, 0.1, 1.0), Vec3::NEG_Z);
        assert!(top.front && top.ng == Vec3::Z && top.ns == Vec3::Z);
        let below = hit(&blob, Vec3::new(0.2, 0.1, -1.0), Vec3::Z);
        assert!(!below.front && below.ng == Vec3::NEG_Z && below.ns == Vec3::NEG_Z);
        assert!((below.uv - Vec2::new(0.6, 0.55)).length() < 1e-6);
        assert!((below.frame.dpdu - Vec3::X * 2.0).length() < 1e-6);
        let materials = Materials::new(&blob).unwrap();
        let mut bsdf = Bsdf::default();
        materials.bsdf(&below, &mut bsdf);
        assert_eq!(bsdf.lobes[0].n, Vec3::NEG_Z);
    }

    /// Interpolated normals that lean over the edge of the surface never let
    /// light from behind the geometric surface in.
    #[test]
    fn shading_normals_do_not_leak_light_from_behind() {
        let mut b = SceneBuilder::new();
        let [t0, t1] = b.quad_z(0.0, 1.0, 0);
        let lean = Vec3::new(0.95, 0.0, 0.312).normalize().to_array();
        for t in [t0, t1] {
            let sh = &mut b.shading[t as usize];
            sh.n = [lean; 3];
            sh.flags |= SHADING_HAS_NORMALS;
        }
        // Below the plane, but above the leaning shading normal's horizon.
        b.light(Light::Point {
            position: [5.0, 0.0, -0.5],
            power: [100.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        });
        let bytes = b.finish();
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let sp = hit(&blob, Vec3::new(0.0, 0.0, 1.0), Vec3::NEG_Z);
        assert!((sp.ns - Vec3::from(lean)).length() < 1e-6);
        let wi = (Vec3::new(5.0, 0.0, -0.5) - sp.p).normalize();
        assert!(sp.ns.dot(wi) > 0.0 && sp.ng.dot(wi) < 0.0);
        let materials = Materials::new(&blob).unwrap();
        let mut bsdf = Bsdf::default();
        materials.bsdf(&sp, &mut bsdf);
        let accel = Accel::new(&blob);
        let mut stats = DirectStats::default();
        let l = direct(
            &crate::lights::Lights::new(&blob),
            &accel,
            &sp,
            &bsdf,
            None,
            &mut Rng::new(0, 0),
            &mut stats,
        );
        assert_eq!(l, Vec3::ZERO);
        assert_eq!(stats.shadow_rays, 0);
    }

    #[test]
    fn flat_normal_map_and_zero_bump_change_nothing() {
        let mut b = SceneBuilder::new();
        b.textures.push(formats::TextureDesc {
            name: "flat".into(),
            width: 1,
            height: 1,
            filter: formats::Filter::Bilinear,
            repeat: true,
            color_space: formats::ColorSpace::Linear,
            first_texel: 0,
        });
        b.texels.push(formats::Texel {
            rgba: [0.5, 0.5, 1.0, 0.25],
        });
        let m = b.material(formats::Material {
            name: "mapped".into(),
            nodes: vec![
                BsdfNode::Diffuse {
                    albedo: ColorSource::Const([0.5; 3]),
                },
                BsdfNode::NormalMap {
                    texture: 0,
                    inner: 0,
                },
                BsdfNode::BumpMap {
                    texture: 0,
                    scale: 2.0,
                    channel: 3,
                    inner: 1,
                },
            ],
            root: 2,
        });
        b.quad_z(0.0, 1.0, m);
        let bytes = b.finish();
        let buf = AlignedBuf::new(&bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        let materials = Materials::new(&blob).unwrap();
        let mut bsdf = Bsdf::default();
        for (o, d) in [(Vec3::Z, Vec3::NEG_Z), (Vec3::NEG_Z, Vec3::Z)] {
            let sp = hit(&blob, o + Vec3::new(0.3, -0.2, 0.0), d);
            materials.bsdf(&sp, &mut bsdf);
            assert_eq!(bsdf.lobes.len(), 1);
            assert!(
                (bsdf.lobes[0].n - sp.ng).length() < 1e-6,
                "{:?} vs {:?}",
                bsdf.lobes[0].n,
                sp.ng
            );
        }
    }
}
