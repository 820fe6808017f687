//! The resolved scene: every id and ref bound, every default filled in,
//! every value type-checked. Elements live in arenas indexed by typed
//! handles (as in naga); a ref is simply a second use of the same handle.
//!
//! The IR still has the scene graph; `bake` flattens it.

use crate::diag::Span;
use formats::{ColorSpace, Filter, Intersector, Renderer};
use glam::{DMat4, DVec2, DVec3};
use std::marker::PhantomData;
use std::path::PathBuf;

/// A typed index into an [`Arena`].
pub struct Handle<T>(u32, PhantomData<fn() -> T>);

impl<T> Handle<T> {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
impl<T> Clone for Handle<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Handle<T> {}
impl<T> PartialEq for Handle<T> {
    fn eq(&self, o: &Self) -> bool {
        self.0 == o.0
    }
}
impl<T> Eq for Handle<T> {}
impl<T> std::hash::Hash for Handle<T> {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.0.hash(h)
    }
}
impl<T> PartialOrd for Handle<T> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl<T> Ord for Handle<T> {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.cmp(&o.0)
    }
}
impl<T> std::fmt::Debug for Handle<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// A growable store of `T` addressed by [`Handle<T>`].
pub struct Arena<T> {
    items: Vec<T>,
}

impl<T> Default for Arena<T> {
    fn default() -> Self {
        Arena { items: Vec::new() }
    }
}

impl<T> Arena<T> {
    pub fn push(&mut self, item: T) -> Handle<T> {
        self.items.push(item);
        Handle((self.items.len() - 1) as u32, PhantomData)
    }
    pub fn len(&self) -> usize {
        self.items.len()
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    pub fn iter(&self) -> impl Iterator<Item = (Handle<T>, &T)> {
        self.items
            .iter()
            .enumerate()
            .map(|(i, t)| (Handle(i as u32, PhantomData), t))
    }
}

impl<T> std::ops::Index<Handle<T>> for Arena<T> {
    type Output = T;
    fn index(&self, h: Handle<T>) -> &T {
        &self.items[h.index()]
    }
}
impl<T> std::ops::IndexMut<Handle<T>> for Arena<T> {
    fn index_mut(&mut self, h: Handle<T>) -> &mut T {
        &mut self.items[h.index()]
    }
}

/// The whole resolved scene.
#[derive(Default)]
pub struct Ir {
    pub camera: CameraIr,
    pub renderer: Option<Renderer>,
    pub intersector: Option<Intersector>,
    pub nodes: Arena<Node>,
    pub materials: Arena<MaterialIr>,
    pub diffuse: Arena<DiffuseIr>,
    pub phong: Arena<PhongIr>,
    pub textures: Arena<TextureIr>,
    pub lights: Vec<LightIr>,
    /// Geometry directly under `<scene>`, in document order.
    pub roots: Vec<Handle<Node>>,
    /// Materials defined directly under `<scene>` (definitions only), in
    /// document order.
    pub material_defs: Vec<Handle<MaterialIr>>,
}

impl Ir {
    pub fn renderer(&self) -> Renderer {
        self.renderer.unwrap_or(Renderer::Raycasting)
    }
    pub fn intersector(&self) -> Intersector {
        self.intersector.unwrap_or(Intersector::Bvh)
    }
}

/// `<camera>` with defaults filled in (not yet solved for `auto`).
#[derive(Clone, Debug)]
pub struct CameraIr {
    pub eye: DVec3,
    pub view: DVec3,
    pub up: DVec3,
    pub fov: f64,
    pub width: u32,
    pub height: u32,
    pub auto: bool,
    pub span: Option<Span>,
}

impl Default for CameraIr {
    fn default() -> Self {
        CameraIr {
            eye: DVec3::ZERO,
            view: DVec3::Z,
            up: DVec3::Y,
            fov: 60.0,
            width: 256,
            height: 256,
            auto: false,
            span: None,
        }
    }
}

/// A `sceneGraphNode` or `triangleMesh`.
pub struct Node {
    pub kind: NodeKind,
    pub id: Option<String>,
    /// Product of the node's `<transformation>` children.
    pub local: DMat4,
    pub material: Option<Handle<MaterialIr>>,
    pub children: Vec<Handle<Node>>,
    pub span: Span,
}

pub enum NodeKind {
    Group,
    Mesh {
        obj: Option<ObjRef>,
        faces: Vec<Face>,
    },
}

/// An OBJ file named by a `triangleMesh`.
#[derive(Clone, Debug)]
pub struct ObjRef {
    /// As written in the scene.
    pub name: String,
    /// Resolved against the scene's folder.
    pub path: PathBuf,
    pub span: Span,
}

/// An inline `<triangle>` or `<polygon>`.
pub struct Face {
    pub vertices: Vec<Vertex>,
    pub polygon: bool,
    pub span: Span,
}

#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    pub p: DVec3,
    pub n: Option<DVec3>,
    pub t: Option<DVec2>,
}

/// A `<material>` or `<compound>`: the sum of its items.
pub struct MaterialIr {
    pub id: Option<String>,
    pub items: Vec<BsdfIr>,
    pub span: Span,
}

pub enum BsdfIr {
    Diffuse(Handle<DiffuseIr>),
    Phong(Handle<PhongIr>),
    Material(Handle<MaterialIr>),
    Frame {
        frame: FrameIr,
        items: Vec<BsdfIr>,
        span: Span,
    },
}

pub enum FrameIr {
    NormalMap {
        texture: Handle<TextureIr>,
    },
    BumpMap {
        texture: Handle<TextureIr>,
        scale: f64,
        channel: u8,
    },
}

pub struct DiffuseIr {
    pub id: Option<String>,
    pub albedo: ColorIr,
    pub span: Span,
}

pub struct PhongIr {
    pub id: Option<String>,
    pub albedo: ColorIr,
    pub sharpness: ScalarIr,
    pub span: Span,
}

#[derive(Clone, Copy, Debug)]
pub enum ColorIr {
    Const(DVec3),
    Texture(Handle<TextureIr>),
}

#[derive(Clone, Copy, Debug)]
pub enum ScalarIr {
    Const(f64),
    Texture {
        texture: Handle<TextureIr>,
        channel: u8,
        scale: f64,
    },
}

/// One use of an image: the cache key is (file, filter); `repeat` and the
/// colour space come from the use.
pub struct TextureIr {
    pub name: String,
    pub path: PathBuf,
    pub filter: Filter,
    pub repeat: bool,
    pub color_space: ColorSpace,
    /// A `<texture>` directly under `<scene>` (a preload).
    pub preload: bool,
    pub span: Span,
    pub file_span: Span,
}

pub enum LightIr {
    Point {
        position: DVec3,
        power: DVec3,
        attenuation: DVec3,
        span: Span,
    },
    Spot {
        position: DVec3,
        direction: DVec3,
        power: DVec3,
        cutoff: f64,
        sharpness: f64,
        attenuation: DVec3,
        span: Span,
    },
    Directional {
        direction: DVec3,
        power: DVec3,
        span: Span,
    },
    Area {
        power: DVec3,
        attenuation: DVec3,
        material: Option<Handle<MaterialIr>>,
        geometry: Vec<Handle<Node>>,
        span: Span,
    },
}

impl LightIr {
    pub fn span(&self) -> Span {
        match self {
            LightIr::Point { span, .. }
            | LightIr::Spot { span, .. }
            | LightIr::Directional { span, .. }
            | LightIr::Area { span, .. } => *span,
        }
    }
}
