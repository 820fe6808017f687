//! Stage 4: the scene graph flattened into world-space triangles.
//!
//! Every instance (each path from a root through refs to a mesh) gets its
//! own copy of the geometry with its world transform baked in, composed in
//! f64 and stored as f32 (SEMANTICS §3). Normals use the inverse transpose;
//! a mirroring transform swaps two vertices so the front face stays in
//! front. Zero-area triangles (as stored) are dropped and counted.

use crate::assets::ObjMesh;
use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::ir::*;
use crate::polygon;
use bytemuck::Zeroable;
use formats::{TriShading, Triangle, NO_LIGHT, SHADING_HAS_NORMALS, SHADING_HAS_UVS};
use glam::{DMat3, DMat4, DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Most triangles one scene may expand to (instancing multiplies).
pub const MAX_TRIANGLES: u64 = 100_000_000;

/// Which material shades an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MatKey {
    /// No binding anywhere above: diffuse 0.5.
    Default,
    /// Area light geometry without a material: reflects nothing.
    Null,
    Bound(Handle<MaterialIr>),
}

/// One placed mesh, for the IR listing.
pub struct Instance {
    pub path: String,
    pub node: Handle<Node>,
    pub material: MatKey,
    pub light: Option<u32>,
    pub world: DMat4,
    pub first: usize,
    pub count: usize,
}

/// The flattened scene.
#[derive(Default)]
pub struct Baked {
    pub triangles: Vec<Triangle>,
    pub shading: Vec<TriShading>,
    /// Per triangle: material key and light index (or `NO_LIGHT`).
    pub keys: Vec<(MatKey, u32)>,
    pub instances: Vec<Instance>,
    pub degenerate: u64,
    pub flat_fallback: u64,
}

impl Baked {
    /// World bounds of all triangles, or `None` for an empty scene.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self.triangles.iter().flat_map(|t| t.v.iter());
        let first = DVec3::from(it.next()?.map(f64::from));
        Some(it.fold((first, first), |(lo, hi), v| {
            let p = DVec3::from(v.map(f64::from));
            (lo.min(p), hi.max(p))
        }))
    }
}

/// A triangle in a mesh's local space.
#[derive(Clone, Copy)]
struct LocalTri {
    p: [DVec3; 3],
    n: Option<[DVec3; 3]>,
    t: Option<[DVec2; 3]>,
}

/// Inputs to baking besides the IR.
pub struct BakeInputs<'a> {
    /// Loaded OBJ meshes by node.
    pub objs: &'a HashMap<Handle<Node>, Arc<ObjMesh>>,
    /// Whether a material needs texture coordinates.
    pub needs_uv: &'a dyn Fn(MatKey) -> bool,
    /// Material name for messages.
    pub mat_name: &'a dyn Fn(MatKey) -> String,
}

pub fn bake(ir: &Ir, inputs: &BakeInputs, diags: &mut Diagnostics) -> Baked {
    let mut b = Baker {
        ir,
        inputs,
        diags,
        out: Baked::default(),
        inline: HashMap::new(),
        counts: HashMap::new(),
        default_uses: Vec::new(),
    };
    let mut total: u64 = 0;
    for &r in &ir.roots {
        total = total.saturating_add(b.count(r));
    }
    for l in &ir.lights {
        if let LightIr::Area { geometry, .. } = l {
            for &g in geometry {
                total = total.saturating_add(b.count(g));
            }
        }
    }
    if total > MAX_TRIANGLES {
        b.diags.push(
            Diagnostic::error(format!(
                "the scene expands to {total} triangles, more than the limit of {MAX_TRIANGLES}"
            ))
            .at(
                ir.roots
                    .first()
                    .map_or(Span::default(), |r| ir.nodes[*r].span),
                "instancing multiplies geometry",
            )
            .help("instance fewer copies, or simplify the meshes"),
        );
        return b.out;
    }
    b.out.triangles.reserve(total as usize);
    b.out.shading.reserve(total as usize);
    b.out.keys.reserve(total as usize);
    for &r in &ir.roots {
        b.visit(r, DMat4::IDENTITY, MatKey::Default, None, &mut Vec::new());
    }
    for (i, l) in ir.lights.iter().enumerate() {
        if let LightIr::Area {
            geometry, material, ..
        } = l
        {
            let key = material.map_or(MatKey::Null, MatKey::Bound);
            for &g in geometry {
                b.visit(g, DMat4::IDENTITY, key, Some(i as u32), &mut Vec::new());
            }
        }
    }
    if let Some(&first) = b.default_uses.first() {
        let n = b.default_uses.len();
        b.diags.push(
            Diagnostic::warning(format!(
                "{} without a material get the default diffuse albedo 0.5",
                if n == 1 {
                    "1 mesh".to_string()
                } else {
                    format!("{n} meshes")
                }
            ))
            .at(first, "no material bound here or above")
            .help("bind one with a `<material>` child of the mesh or of a node above it"),
        );
    }
    if b.out.degenerate > 0 {
        b.diags.push(Diagnostic::warning(format!(
            "{} zero-area triangle{} dropped",
            b.out.degenerate,
            if b.out.degenerate == 1 { "" } else { "s" }
        )));
    }
    if b.out.flat_fallback > 0 {
        b.diags.push(Diagnostic::warning(format!(
            "{} triangle{} with unusable vertex normals (zero or not finite after transform) are flat-shaded",
            b.out.flat_fallback,
            if b.out.flat_fallback == 1 { "" } else { "s" }
        )));
    }
    b.out
}

struct Baker<'a, 'd> {
    ir: &'a Ir,
    inputs: &'a BakeInputs<'a>,
    diags: &'d mut Diagnostics,
    out: Baked,
    inline: HashMap<Handle<Node>, Arc<Vec<LocalTri>>>,
    counts: HashMap<Handle<Node>, u64>,
    default_uses: Vec<Span>,
}

impl Baker<'_, '_> {
    /// Upper bound of the triangles a node expands to (memoised).
    fn count(&mut self, h: Handle<Node>) -> u64 {
        if let Some(&c) = self.counts.get(&h) {
            return c;
        }
        let node = &self.ir.nodes[h];
        let mut c: u64 = 0;
        if let NodeKind::Mesh { faces, .. } = &node.kind {
            c = faces
                .iter()
                .map(|f| f.vertices.len().saturating_sub(2) as u64)
                .sum();
            if let Some(m) = self.inputs.objs.get(&h) {
                c += m.faces.len() as u64;
            }
        }
        for &ch in &node.children {
            c = c.saturating_add(self.count(ch));
        }
        self.counts.insert(h, c);
        c
    }

    fn visit(
        &mut self,
        h: Handle<Node>,
        parent: DMat4,
        binding: MatKey,
        light: Option<u32>,
        path: &mut Vec<String>,
    ) {
        let node = &self.ir.nodes[h];
        let world = parent * node.local;
        let key = node.material.map_or(binding, MatKey::Bound);
        path.push(match &node.id {
            Some(id) => format!(
                "{}#{id}",
                if matches!(node.kind, NodeKind::Group) {
                    "sceneGraphNode"
                } else {
                    "triangleMesh"
                }
            ),
            None => (if matches!(node.kind, NodeKind::Group) {
                "sceneGraphNode"
            } else {
                "triangleMesh"
            })
            .to_string(),
        });
        if let NodeKind::Mesh { faces, obj } = &node.kind {
            self.mesh(h, faces, obj.as_ref(), world, key, light, path.join(" > "));
        }
        for &c in &node.children {
            self.visit(c, world, key, light, path);
        }
        path.pop();
    }

    #[allow(clippy::too_many_arguments)]
    fn mesh(
        &mut self,
        h: Handle<Node>,
        faces: &[Face],
        obj: Option<&ObjRef>,
        world: DMat4,
        key: MatKey,
        light: Option<u32>,
        path: String,
    ) {
        let node_span = self.ir.nodes[h].span;
        let det = world.determinant();
        if !det.is_finite() || det.abs() < 1e-300 {
            self.diags.push(
                Diagnostic::error("singular transformation: the world matrix of this mesh cannot be inverted")
                    .at(node_span, "here")
                    .help("the product of the transformations above this mesh collapses it; check for tiny or huge scales")
                    .note(format!("in {path}")),
            );
            return;
        }
        if key == MatKey::Default {
            self.default_uses.push(node_span);
        }
        let xf = Xform::new(world);
        let needs_uv = (self.inputs.needs_uv)(key);
        let first = self.out.triangles.len();
        let light_idx = light.unwrap_or(NO_LIGHT);
        // Inline faces.
        if !faces.is_empty() {
            if needs_uv {
                if let Some(f) = faces
                    .iter()
                    .find(|f| f.vertices.first().is_some_and(|v| v.t.is_none()))
                {
                    self.no_uv_error(f.span, key, &path);
                    return;
                }
            }
            let local = match self.inline.get(&h) {
                Some(l) => l.clone(),
                None => {
                    let l = Arc::new(self.triangulate(faces, &path));
                    self.inline.insert(h, l.clone());
                    l
                }
            };
            for lt in local.iter() {
                if let Some((tri, sh, flat)) = xf.apply(lt) {
                    self.out.triangles.push(tri);
                    self.out.shading.push(sh);
                    self.out.keys.push((key, light_idx));
                    self.out.flat_fallback += flat as u64;
                } else {
                    self.out.degenerate += 1;
                }
            }
        }
        // OBJ faces, in parallel.
        if let (Some(mesh), Some(obj)) = (self.inputs.objs.get(&h), obj) {
            if needs_uv && mesh.faces.iter().any(|f| f.t.is_none()) {
                self.no_uv_error(obj.span, key, &path);
                return;
            }
            // Each vertex is transformed once, then faces gather.
            let wp: Vec<Vec3> = mesh
                .positions
                .par_iter()
                .with_min_len(4096)
                .map(|p| xf.point(DVec3::from(p.map(f64::from))))
                .collect();
            let wn: Vec<Option<Vec3>> = mesh
                .normals
                .par_iter()
                .with_min_len(4096)
                .map(|n| xf.normal(DVec3::from(n.map(f64::from))))
                .collect();
            // Written in place, in parallel; zero-area faces are compacted
            // out afterwards (they are rare).
            let base = self.out.triangles.len();
            let n = mesh.faces.len();
            self.out.triangles.resize(base + n, Triangle::zeroed());
            self.out.shading.resize(base + n, TriShading::zeroed());
            let mut state = vec![0u8; n];
            self.out.triangles[base..]
                .par_iter_mut()
                .zip(self.out.shading[base..].par_iter_mut())
                .zip(state.par_iter_mut())
                .zip(mesh.faces.par_iter())
                .with_min_len(4096)
                .for_each(|(((tri, sh), st), f)| {
                    let p = f.p.map(|i| wp[i as usize]);
                    let n = f.n.map(|n| n.map(|i| wn[i as usize]));
                    let t =
                        f.t.map(|t| t.map(|i| Vec2::from(mesh.texcoords[i as usize])));
                    if let Some((a, b, flat)) = xf.assemble(p, n, t) {
                        (*tri, *sh, *st) = (a, b, 1 + flat as u8);
                    }
                });
            let kept = compact(&mut self.out.triangles, &mut self.out.shading, base, &state);
            self.out.degenerate += (n - kept) as u64;
            self.out.flat_fallback += state.iter().filter(|&&s| s == 2).count() as u64;
            self.out.keys.resize(base + kept, (key, light_idx));
        }
        let count = self.out.triangles.len() - first;
        if self.out.triangles[first..]
            .iter()
            .any(|t| !t.v.iter().flatten().all(|x| x.is_finite()))
        {
            self.diags.push(
                Diagnostic::error("vertex coordinates overflow 32-bit floats after the transform")
                    .at(node_span, "here")
                    .help("scene coordinates must stay below about 3e38; reduce the scale")
                    .note(format!("in {path}")),
            );
        }
        self.out.instances.push(Instance {
            path,
            node: h,
            material: key,
            light,
            world,
            first,
            count,
        });
    }

    fn no_uv_error(&mut self, span: Span, key: MatKey, path: &str) {
        self.diags.push(
            Diagnostic::error("a textured face has no texture coordinates")
                .at(span, "no `t` on these vertices")
                .help(format!(
                    "material {} uses a texture; give every vertex `t=\"u v\"` (or `vt` in the OBJ file), or use an untextured material",
                    (self.inputs.mat_name)(key)
                ))
                .note(format!("in {path}")),
        );
    }

    /// Inline faces in local space: triangles as they are, polygons by ear clipping.
    fn triangulate(&mut self, faces: &[Face], path: &str) -> Vec<LocalTri> {
        let mut out = Vec::new();
        for f in faces {
            let v = &f.vertices;
            let tri = |a: usize, b: usize, c: usize| LocalTri {
                p: [v[a].p, v[b].p, v[c].p],
                n: v[a].n.and_then(|na| Some([na, v[b].n?, v[c].n?])),
                t: v[a].t.and_then(|ta| Some([ta, v[b].t?, v[c].t?])),
            };
            if !f.polygon {
                out.push(tri(0, 1, 2));
                continue;
            }
            let pts: Vec<DVec3> = v.iter().map(|x| x.p).collect();
            match polygon::triangulate(&pts) {
                Ok(ids) => out.extend(ids.iter().map(|[a, b, c]| tri(*a, *b, *c))),
                Err(polygon::PolygonError::ZeroArea) => self.out.degenerate += 1,
                Err(e) => self.diags.push(
                    Diagnostic::error(format!("cannot triangulate this polygon: {e}"))
                        .at(f.span, "here")
                        .help("polygons must be planar and simple (edges may not cross); split it into simpler polygons")
                        .note(format!("in {path}")),
                ),
            }
        }
        out
    }
}

/// Removes the records after `base` whose `state` is 0 (zero area),
/// keeping order; returns how many were kept.
fn compact(
    tris: &mut Vec<Triangle>,
    shading: &mut Vec<TriShading>,
    base: usize,
    state: &[u8],
) -> usize {
    let Some(first) = state.iter().position(|&s| s == 0) else {
        return state.len();
    };
    let mut w = base + first;
    for (k, &st) in state.iter().enumerate().skip(first) {
        if st != 0 {
            tris[w] = tris[base + k];
            shading[w] = shading[base + k];
            w += 1;
        }
    }
    tris.truncate(w);
    shading.truncate(w);
    w - base
}

/// A world transform ready to apply: M for points, the inverse transpose
/// for normals, and whether it mirrors.
#[derive(Clone, Copy)]
struct Xform {
    m: DMat4,
    normal: DMat3,
    mirror: bool,
}

impl Xform {
    fn new(m: DMat4) -> Xform {
        let m3 = DMat3::from_mat4(m);
        Xform {
            m,
            normal: m3.inverse().transpose(),
            mirror: m3.determinant() < 0.0,
        }
    }

    /// A point in world space, stored precision.
    fn point(&self, p: DVec3) -> Vec3 {
        self.m.transform_point3(p).as_vec3()
    }

    /// A unit world-space normal, or `None` when it is unusable (zero or
    /// not finite after the transform).
    fn normal(&self, n: DVec3) -> Option<Vec3> {
        let w = (self.normal * n).normalize_or_zero().as_vec3();
        (w.is_finite() && w.length_squared() > 0.0).then_some(w)
    }

    /// A local triangle transformed and stored.
    fn apply(&self, t: &LocalTri) -> Option<(Triangle, TriShading, bool)> {
        let p = t.p.map(|p| self.point(p));
        let n = t.n.map(|n| n.map(|n| self.normal(n)));
        let uv = t.t.map(|t| t.map(|t| t.as_vec2()));
        self.assemble(p, n, uv)
    }

    /// The stored triangle from world-space vertices, or `None` when it has
    /// zero area as stored. The flag says vertex normals were unusable and
    /// dropped (the triangle is flat-shaded).
    fn assemble(
        &self,
        mut p: [Vec3; 3],
        mut n: Option<[Option<Vec3>; 3]>,
        mut uv: Option<[Vec2; 3]>,
    ) -> Option<(Triangle, TriShading, bool)> {
        if self.mirror {
            p.swap(1, 2);
            if let Some(n) = &mut n {
                n.swap(1, 2);
            }
            if let Some(uv) = &mut uv {
                uv.swap(1, 2);
            }
        }
        let q = p.map(|v| v.as_dvec3());
        let area2 = (q[1] - q[0]).cross(q[2] - q[0]).length_squared();
        if area2.is_nan() || area2 <= 0.0 {
            return None;
        }
        let mut flags = 0;
        let mut sn = [[0.0f32; 3]; 3];
        let mut flat = false;
        if let Some(n) = n {
            match n {
                [Some(a), Some(b), Some(c)] => {
                    sn = [a.to_array(), b.to_array(), c.to_array()];
                    flags |= SHADING_HAS_NORMALS;
                }
                _ => flat = true,
            }
        }
        let mut suv = [[0.0f32; 2]; 3];
        if let Some(uv) = uv {
            suv = uv.map(|t| t.to_array());
            flags |= SHADING_HAS_UVS;
        }
        Some((
            Triangle {
                v: p.map(|v| v.to_array()),
            },
            TriShading {
                n: sn,
                uv: suv,
                flags,
            },
            flat,
        ))
    }
}
