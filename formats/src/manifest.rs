//! The manifest: the small, structured part of a blob (camera, renderer,
//! materials, lights, texture descriptors), serialised with serde.
//!
//! Recursive structures (material trees) are stored flattened in arenas with
//! children before parents, so decoding never recurses and validation can
//! check that every child index is smaller than its parent's.

use serde::{Deserialize, Serialize};

/// Everything in a blob that is not a large array.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The scene file the blob was compiled from (for messages).
    pub source: String,
    /// The compiler that wrote the blob.
    pub compiler_version: String,
    pub camera: Camera,
    pub renderer: Renderer,
    pub intersector: Intersector,
    pub materials: Vec<Material>,
    pub textures: Vec<TextureDesc>,
    pub lights: Vec<Light>,
    /// World bounding box of all geometry (empty: min > max).
    pub bounds: Aabb,
    pub stats: CompileStats,
    /// Every file the scene read besides its XML (OBJ meshes, images),
    /// sorted by path: what an up-to-date check must look at again.
    pub inputs: Vec<InputFile>,
}

/// A file a scene read, as the content hash covers it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// Relative to the scene file's folder when inside it (so the hash does
    /// not depend on where a checkout lives), else absolute.
    pub path: String,
    /// Size and modification time (ns since the epoch) when it was read: an
    /// unchanged stat lets an up-to-date check skip re-hashing the file.
    pub size: u64,
    pub mtime_ns: u64,
    /// blake3 of its bytes.
    pub hash: [u8; 32],
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    pub min: [f32; 3],
    pub max: [f32; 3],
}

/// A pinhole camera, already solved (auto placement done by the compiler).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    pub eye: [f32; 3],
    /// Unit viewing direction `w`.
    pub forward: [f32; 3],
    /// Unit `normalize(w x up)`.
    pub right: [f32; 3],
    /// Unit `right x w`.
    pub up: [f32; 3],
    /// Full vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f32,
    pub width: u32,
    pub height: u32,
}

/// Which renderer to run, with its settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Renderer {
    Raycasting,
    RecursiveRaytracing {
        max_depth: u32,
        samples_per_pixel: u32,
    },
    Pathtracing {
        samples_per_pixel: u32,
        direct_only: bool,
    },
}

/// Which intersector to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Intersector {
    Linear,
    Bvh,
}

/// A material: a BSDF tree stored children-first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// The `id` it was defined with, or a generated description.
    pub name: String,
    /// Nodes; every child index is smaller than its parent's.
    pub nodes: Vec<BsdfNode>,
    /// Index of the root node in `nodes`.
    pub root: u32,
}

/// One node of a material's BSDF tree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BsdfNode {
    /// Lambertian: f = albedo / pi.
    Diffuse { albedo: ColorSource },
    /// Normalised modified Phong: f = albedo (s + 2) / (2 pi) cos^s a.
    Phong {
        albedo: ColorSource,
        sharpness: ScalarSource,
    },
    /// The sum of the children (empty: reflects nothing).
    Sum(Vec<u32>),
    /// Tangent-space normal map applied to `inner`.
    NormalMap { texture: u32, inner: u32 },
    /// Height map `h = scale * texel[channel]` applied to `inner`.
    BumpMap {
        texture: u32,
        scale: f32,
        channel: u8,
        inner: u32,
    },
}

/// A colour that is constant or looked up in a texture.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ColorSource {
    Const([f32; 3]),
    Texture { texture: u32 },
}

/// A scalar that is constant or `scale * texel[channel]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ScalarSource {
    Const(f32),
    Texture {
        texture: u32,
        channel: u8,
        scale: f32,
    },
}

/// Texture look-up filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Filter {
    Nearest,
    Bilinear,
}

/// How texels were decoded at compile time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ColorSpace {
    /// 8-bit sRGB decoded to linear (albedo).
    Srgb,
    /// Stored values taken as they are (data, float images).
    Linear,
}

/// A texture: a rectangle of the texel section plus its sampling mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextureDesc {
    /// The image file, as written in the scene.
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub filter: Filter,
    /// true: wrap; false: clamp to edge.
    pub repeat: bool,
    pub color_space: ColorSpace,
    /// Index of the first texel in the texel section. Row 0 is the image's
    /// bottom row, so texel (i, j) sits at uv ((i + 0.5)/w, (j + 0.5)/h).
    pub first_texel: u64,
}

/// A light source.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Light {
    /// Isotropic point light, intensity power / (4 pi).
    Point {
        position: [f32; 3],
        power: [f32; 3],
        attenuation: [f32; 3],
    },
    /// A point light masked by a cone around the unit `direction`.
    Spot {
        position: [f32; 3],
        direction: [f32; 3],
        power: [f32; 3],
        cutoff_deg: f32,
        sharpness: f32,
        attenuation: [f32; 3],
    },
    /// Light travelling along the unit `direction`; `irradiance` on a surface facing it.
    Directional {
        direction: [f32; 3],
        irradiance: [f32; 3],
    },
    /// Lambertian emitter over its triangles' front faces.
    Area {
        power: [f32; 3],
        attenuation: [f32; 3],
        /// power / (pi * area).
        radiance: [f32; 3],
        /// Total world-space area.
        area: f32,
        /// Range of this light's records in the emitter section.
        first: u32,
        count: u32,
    },
}

/// Counts the compiler reports and the kernel shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CompileStats {
    pub triangles: u64,
    pub degenerate_dropped: u64,
    pub instances: u64,
    pub warnings: u64,
}
