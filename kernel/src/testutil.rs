//! Test scenes built in memory with `formats::BlobWriter`.
//!
//! For tests and benchmarks only (the kernel's unit tests, its integration
//! tests and the `kiln-tests` crate): not part of the kernel's API, hidden
//! from its documentation. Blobs are written by hand, so that tests need no
//! compiler and can hold what the compiler would never write (degenerate
//! triangles, BVHs made by hand).

use formats::*;
use glam::Vec3;

/// Builds a blob from triangles, materials and lights.
pub struct SceneBuilder {
    pub triangles: Vec<Triangle>,
    pub shading: Vec<TriShading>,
    pub info: Vec<TriInfo>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    pub textures: Vec<TextureDesc>,
    pub texels: Vec<Texel>,
    pub emitters: Vec<EmitterTri>,
    pub camera: Camera,
    pub renderer: Renderer,
    /// Store a BVH, built here ([`bvh_order`]) unless `nodes` gives one.
    pub bvh: bool,
    /// Leave out [`FeatureSet::SHADOWS`] (no shadow rays traced).
    pub no_shadows: bool,
    /// A BVH given by hand over the triangles in the order they were added
    /// (which must be its order); stored as is, and implies `bvh`.
    pub nodes: Option<Vec<BvhNode>>,
    /// The manifest's `source` (the scene file it claims to come from).
    pub source: String,
    /// The header's content hash.
    pub content_hash: [u8; 32],
}

impl Default for SceneBuilder {
    fn default() -> SceneBuilder {
        SceneBuilder::new()
    }
}

/// A material with one diffuse lobe.
pub fn diffuse(name: &str, albedo: [f32; 3]) -> Material {
    Material {
        name: name.into(),
        nodes: vec![BsdfNode::Diffuse {
            albedo: ColorSource::Const(albedo),
        }],
        root: 0,
    }
}

impl SceneBuilder {
    /// Material 0 is diffuse albedo 0.5; the camera looks down -z from
    /// (0, 0, 5) with a 60 degree fov on 33 x 33 pixels; no lights,
    /// raycasting, the linear intersector, source `test.xml`, content hash
    /// `07...07`.
    pub fn new() -> SceneBuilder {
        SceneBuilder {
            triangles: vec![],
            shading: vec![],
            info: vec![],
            materials: vec![diffuse("default", [0.5; 3])],
            lights: vec![],
            textures: vec![],
            texels: vec![],
            emitters: vec![],
            camera: Camera {
                eye: [0.0, 0.0, 5.0],
                forward: [0.0, 0.0, -1.0],
                right: [1.0, 0.0, 0.0],
                up: [0.0, 1.0, 0.0],
                fov_y_deg: 60.0,
                width: 33,
                height: 33,
            },
            renderer: Renderer::Raycasting,
            bvh: false,
            no_shadows: false,
            nodes: None,
            source: "test.xml".into(),
            content_hash: [7; 32],
        }
    }

    pub fn material(&mut self, m: Material) -> u32 {
        self.materials.push(m);
        self.materials.len() as u32 - 1
    }

    pub fn light(&mut self, l: Light) -> usize {
        self.lights.push(l);
        self.lights.len() - 1
    }

    /// Adds one triangle (CCW seen from its front).
    pub fn triangle(&mut self, v: [Vec3; 3], material: u32, light: u32) -> u32 {
        self.triangles.push(Triangle {
            v: v.map(|p| p.to_array()),
        });
        self.shading.push(TriShading {
            n: [[0.0; 3]; 3],
            uv: [[0.0; 2]; 3],
            flags: 0,
        });
        let source = self.info.len() as u32;
        self.info.push(TriInfo {
            material,
            light,
            source,
        });
        self.triangles.len() as u32 - 1
    }

    /// Adds `tris` as given, all with `material` and no light; returns the
    /// index of the first.
    pub fn mesh(&mut self, tris: &[Triangle], material: u32) -> u32 {
        let first = self.triangles.len() as u32;
        for t in tris {
            self.triangle(t.v.map(Vec3::from_array), material, NO_LIGHT);
        }
        first
    }

    /// Stores `nodes` as the blob's BVH: the triangles, as added, must be in
    /// its order (see [`SceneBuilder::nodes`]).
    pub fn given_bvh(&mut self, nodes: Vec<BvhNode>) {
        self.nodes = Some(nodes);
    }

    /// Whether the blob gets a BVH (built or given).
    fn has_bvh(&self) -> bool {
        self.bvh || self.nodes.is_some()
    }

    /// A square `[-half, half]^2` at height `z` facing +z, with uvs (0,0)
    /// at its (-half, -half) corner and (1,1) at (half, half).
    pub fn quad_z(&mut self, z: f32, half: f32, material: u32) -> [u32; 2] {
        let p = [
            Vec3::new(-half, -half, z),
            Vec3::new(half, -half, z),
            Vec3::new(half, half, z),
            Vec3::new(-half, half, z),
        ];
        let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let a = self.triangle([p[0], p[1], p[2]], material, NO_LIGHT);
        let b = self.triangle([p[0], p[2], p[3]], material, NO_LIGHT);
        self.shading[a as usize].uv = [uv[0], uv[1], uv[2]];
        self.shading[b as usize].uv = [uv[0], uv[2], uv[3]];
        self.shading[a as usize].flags = SHADING_HAS_UVS;
        self.shading[b as usize].flags = SHADING_HAS_UVS;
        [a, b]
    }

    /// A square area light `[-half, half]^2` at height `z` whose front faces
    /// -z, reflecting nothing.
    pub fn area_light_quad_facing_down(&mut self, z: f32, half: f32, radiance: f32) -> usize {
        let null = self.material(Material {
            name: "null".into(),
            nodes: vec![BsdfNode::Sum(vec![])],
            root: 0,
        });
        let light = self.lights.len() as u32;
        let p = [
            Vec3::new(-half, -half, z),
            Vec3::new(-half, half, z),
            Vec3::new(half, half, z),
            Vec3::new(half, -half, z),
        ];
        let a = self.triangle([p[0], p[1], p[2]], null, light);
        let b = self.triangle([p[0], p[2], p[3]], null, light);
        let area = 4.0 * half * half;
        let first = self.emitters.len() as u32;
        self.emitters.push(EmitterTri {
            triangle: a,
            cdf: 0.5,
        });
        self.emitters.push(EmitterTri {
            triangle: b,
            cdf: 1.0,
        });
        self.light(Light::Area {
            power: [radiance * std::f32::consts::PI * area; 3],
            attenuation: [0.0, 0.0, 1.0],
            radiance: [radiance; 3],
            area,
            first,
            count: 2,
        })
    }

    fn features(&self) -> FeatureSet {
        let mut f = FeatureSet::EMPTY;
        for m in &self.materials {
            for n in &m.nodes {
                f.insert(match n {
                    BsdfNode::Diffuse { .. } => FeatureSet::DIFFUSE,
                    BsdfNode::Phong { .. } => FeatureSet::PHONG,
                    BsdfNode::Sum(_) => FeatureSet::SUM,
                    BsdfNode::NormalMap { .. } => FeatureSet::NORMAL_MAP,
                    BsdfNode::BumpMap { .. } => FeatureSet::BUMP_MAP,
                });
            }
        }
        for l in &self.lights {
            f.insert(match l {
                Light::Point { .. } => FeatureSet::POINT_LIGHT,
                Light::Spot { .. } => FeatureSet::SPOT_LIGHT,
                Light::Directional { .. } => FeatureSet::DIRECTIONAL_LIGHT,
                Light::Area { .. } => FeatureSet::AREA_LIGHT,
            });
        }
        if self.has_bvh() {
            f.insert(FeatureSet::BVH);
        }
        // Shadow rays are traced whenever there is a light (the compiler
        // drops the feature only where no shadow can be cast).
        if !self.lights.is_empty() && !self.no_shadows {
            f.insert(FeatureSet::SHADOWS);
        }
        f
    }

    /// The blob's bytes.
    pub fn finish(&self) -> Vec<u8> {
        let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for v in self.triangles.iter().flat_map(|t| t.v) {
            lo = lo.min(Vec3::from(v));
            hi = hi.max(Vec3::from(v));
        }
        let bounds = Aabb {
            min: lo.to_array(),
            max: hi.to_array(),
        };
        let manifest = Manifest {
            source: self.source.clone(),
            compiler_version: "test".into(),
            camera: self.camera,
            renderer: self.renderer,
            intersector: if self.has_bvh() {
                Intersector::Bvh
            } else {
                Intersector::Linear
            },
            materials: self.materials.clone(),
            textures: self.textures.clone(),
            lights: self.lights.clone(),
            bounds,
            stats: CompileStats {
                triangles: self.triangles.len() as u64,
                ..Default::default()
            },
            inputs: vec![],
        };
        let mut w = BlobWriter::new();
        w.manifest(&manifest);
        // With a BVH built here, triangles (and their parallel records) are
        // stored in BVH order and emitter records renumbered; a given BVH
        // is over the triangles as added.
        let identity = || (0..self.triangles.len() as u32).collect();
        let (order, nodes) = match &self.nodes {
            Some(nodes) => (identity(), nodes.clone()),
            None if self.bvh => bvh_order(&self.triangles),
            None => (identity(), vec![]),
        };
        let mut new_index = vec![0u32; order.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old as usize] = new as u32;
        }
        let permute = |i: &u32| *i as usize;
        let tris: Vec<Triangle> = order.iter().map(|i| self.triangles[permute(i)]).collect();
        let shading: Vec<TriShading> = order.iter().map(|i| self.shading[permute(i)]).collect();
        let info: Vec<TriInfo> = order.iter().map(|i| self.info[permute(i)]).collect();
        let emitters: Vec<EmitterTri> = self
            .emitters
            .iter()
            .map(|e| EmitterTri {
                triangle: new_index[e.triangle as usize],
                cdf: e.cdf,
            })
            .collect();
        w.pod(SectionKind::Triangles, &tris);
        w.pod(SectionKind::Shading, &shading);
        w.pod(SectionKind::TriInfo, &info);
        if self.has_bvh() {
            w.pod(SectionKind::BvhNodes, &nodes);
        }
        if !emitters.is_empty() {
            w.pod(SectionKind::EmitterTris, &emitters);
        }
        if !self.texels.is_empty() {
            w.pod(SectionKind::Texels, &self.texels);
        }
        w.finish(self.features(), self.content_hash)
    }
}

/// The unit octahedron: its six vertices (`±x`, `±y`, `±z`) and its eight
/// faces as vertex indices, a closed mesh whose edges and vertices are
/// where a ray test that is not watertight leaks.
pub fn octahedron() -> ([Vec3; 6], [[usize; 3]; 8]) {
    (
        [
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
        ],
        [
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ],
    )
}

/// One quad (diffuse 0.5) at z = 0, half-size 2, a point light of power
/// 100 at the eye (0, 0, 5), raycasting on 33 x 33 pixels.
pub fn quad_with_point_light() -> SceneBuilder {
    let mut b = SceneBuilder::new();
    b.quad_z(0.0, 2.0, 0);
    b.light(Light::Point {
        position: [0.0, 0.0, 5.0],
        power: [100.0; 3],
        attenuation: [0.0, 0.0, 1.0],
    });
    b
}

/// A simple binary BVH (median split on centroids along the widest axis,
/// stable, one triangle per leaf). Returns the triangles in BVH order.
pub fn build_bvh(tris: &[Triangle]) -> (Vec<Triangle>, Vec<BvhNode>) {
    build_bvh_with_leaves(tris, 1)
}

/// [`build_bvh`] with up to `leaf` triangles per leaf. Node boxes are
/// exactly the bounds of the triangles below them.
pub fn build_bvh_with_leaves(tris: &[Triangle], leaf: usize) -> (Vec<Triangle>, Vec<BvhNode>) {
    let (order, nodes) = bvh_order_with_leaves(tris, leaf);
    (order.iter().map(|&i| tris[i as usize]).collect(), nodes)
}

/// The BVH of [`build_bvh`] as a permutation (new position -> old index).
pub fn bvh_order(tris: &[Triangle]) -> (Vec<u32>, Vec<BvhNode>) {
    bvh_order_with_leaves(tris, 1)
}

/// The BVH of [`build_bvh_with_leaves`] as a permutation.
pub fn bvh_order_with_leaves(tris: &[Triangle], leaf: usize) -> (Vec<u32>, Vec<BvhNode>) {
    let mut items: Vec<u32> = (0..tris.len() as u32).collect();
    let mut nodes = Vec::new();
    if !items.is_empty() {
        build(tris, &mut items, 0, leaf.max(1), &mut nodes);
    }
    (items, nodes)
}

fn centroid(t: &Triangle) -> Vec3 {
    (Vec3::from(t.v[0]) + Vec3::from(t.v[1]) + Vec3::from(t.v[2])) / 3.0
}

fn build(
    tris: &[Triangle],
    items: &mut [u32],
    offset: u32,
    leaf: usize,
    nodes: &mut Vec<BvhNode>,
) -> u32 {
    let me = nodes.len();
    let (mut lo, mut hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let (mut clo, mut chi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    for &i in items.iter() {
        let t = &tris[i as usize];
        for v in &t.v {
            lo = lo.min(Vec3::from(*v));
            hi = hi.max(Vec3::from(*v));
        }
        clo = clo.min(centroid(t));
        chi = chi.max(centroid(t));
    }
    nodes.push(BvhNode {
        min: lo.to_array(),
        index: offset,
        max: hi.to_array(),
        count: items.len() as u32,
    });
    if items.len() > leaf {
        let axis = (chi - clo).max_position();
        items.sort_by(|&a, &b| {
            centroid(&tris[a as usize])[axis].total_cmp(&centroid(&tris[b as usize])[axis])
        });
        let mid = items.len() / 2;
        let (left, right) = items.split_at_mut(mid);
        build(tris, left, offset, leaf, nodes);
        let r = build(tris, right, offset + mid as u32, leaf, nodes);
        nodes[me].index = r;
        nodes[me].count = 0;
    }
    me as u32
}
