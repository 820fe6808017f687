//! Raw `#[repr(C)]` Pod records of the blob, kept apart from the reading API.
//!
//! Every record is little-endian, has no padding bytes that are not named
//! fields, and has an alignment of at most 8, so each section (64-byte
//! aligned) can be cast in place.

use bytemuck::{Pod, Zeroable};

/// The first eight bytes of every blob.
pub const MAGIC: [u8; 8] = *b"KILNBLOB";
/// The blob format version. Any layout change bumps it.
pub const VERSION: u32 = 1;
/// Written as a native `u32`; reads back as this value only on little-endian hosts.
pub const ENDIAN_MARKER: u32 = 0x0102_0304;
/// Alignment of every section's offset, in bytes.
pub const SECTION_ALIGN: u64 = 64;
/// Byte offset of [`Header::header_checksum`].
pub const HEADER_CHECKSUM_AT: usize = 72;
/// A triangle that belongs to no light.
pub const NO_LIGHT: u32 = u32::MAX;

/// The fixed-size header at offset 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Header {
    pub magic: [u8; 8],
    pub version: u32,
    pub endian: u32,
    /// [`crate::FeatureSet`] bits.
    pub features: u64,
    /// Total length of the blob in bytes.
    pub file_len: u64,
    /// blake3 of every compiler input (XML bytes, referenced files, compiler
    /// version, options).
    pub content_hash: [u8; 32],
    /// Number of [`SectionEntry`] records right after the header.
    pub section_count: u32,
    pub _reserved0: u32,
    /// blake3 of the header (with this field zeroed) followed by the
    /// section table, so no header or table byte can change unnoticed.
    pub header_checksum: [u8; 32],
    pub _reserved: [u64; 3],
}

const _: () = assert!(std::mem::offset_of!(Header, header_checksum) == HEADER_CHECKSUM_AT);
const _: () = assert!(std::mem::size_of::<Header>() == 128);
const _: () = assert!(std::mem::size_of::<SectionEntry>() == 64);

/// One row of the section table.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SectionEntry {
    /// A [`SectionKind`] value.
    pub kind: u32,
    /// Size of one record in bytes (1 for byte sections).
    pub elem_size: u32,
    /// Byte offset from the start of the blob; a multiple of [`SECTION_ALIGN`].
    pub offset: u64,
    /// Length in bytes; a multiple of `elem_size`.
    pub len: u64,
    pub _reserved: u64,
    /// blake3 of the section's bytes.
    pub checksum: [u8; 32],
}

/// What a section holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u32)]
pub enum SectionKind {
    /// bincode-encoded [`crate::Manifest`].
    Manifest = 1,
    /// [`Triangle`] records in intersection order.
    Triangles = 2,
    /// [`TriShading`] records, parallel to `Triangles`.
    Shading = 3,
    /// [`TriInfo`] records, parallel to `Triangles`.
    TriInfo = 4,
    /// [`BvhNode`] records (present only when the intersector is `bvh`).
    BvhNodes = 5,
    /// [`EmitterTri`] records: for each area light, its triangles with a CDF.
    EmitterTris = 6,
    /// [`Texel`] records of every texture, one after another.
    Texels = 7,
}

impl SectionKind {
    /// Every kind this version knows, in table order.
    pub const ALL: [SectionKind; 7] = [
        SectionKind::Manifest,
        SectionKind::Triangles,
        SectionKind::Shading,
        SectionKind::TriInfo,
        SectionKind::BvhNodes,
        SectionKind::EmitterTris,
        SectionKind::Texels,
    ];

    /// The kind with this numeric value.
    pub fn from_u32(v: u32) -> Option<SectionKind> {
        Self::ALL.into_iter().find(|k| *k as u32 == v)
    }

    /// Size of one record of this kind.
    pub fn elem_size(self) -> u32 {
        (match self {
            SectionKind::Manifest => 1,
            SectionKind::Triangles => std::mem::size_of::<Triangle>(),
            SectionKind::Shading => std::mem::size_of::<TriShading>(),
            SectionKind::TriInfo => std::mem::size_of::<TriInfo>(),
            SectionKind::BvhNodes => std::mem::size_of::<BvhNode>(),
            SectionKind::EmitterTris => std::mem::size_of::<EmitterTri>(),
            SectionKind::Texels => std::mem::size_of::<Texel>(),
        }) as u32
    }

    /// A lower-case name for messages.
    pub fn name(self) -> &'static str {
        match self {
            SectionKind::Manifest => "manifest",
            SectionKind::Triangles => "triangles",
            SectionKind::Shading => "shading",
            SectionKind::TriInfo => "tri-info",
            SectionKind::BvhNodes => "bvh-nodes",
            SectionKind::EmitterTris => "emitter-tris",
            SectionKind::Texels => "texels",
        }
    }
}

/// A world-space triangle in intersection layout.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Triangle {
    pub v: [[f32; 3]; 3],
}

/// [`TriShading::flags`]: the triangle has per-vertex normals.
pub const SHADING_HAS_NORMALS: u32 = 1;
/// [`TriShading::flags`]: the triangle has texture coordinates.
pub const SHADING_HAS_UVS: u32 = 2;

/// Shading attributes of one triangle (world-space normals, texture coordinates).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct TriShading {
    /// Unit per-vertex normals (zero when absent).
    pub n: [[f32; 3]; 3],
    /// Per-vertex texture coordinates (zero when absent).
    pub uv: [[f32; 2]; 3],
    /// `SHADING_HAS_*` bits.
    pub flags: u32,
}

/// Which material shades a triangle and which light, if any, it emits for.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq, Eq)]
pub struct TriInfo {
    /// Index into `Manifest::materials`.
    pub material: u32,
    /// Index into `Manifest::lights`, or [`NO_LIGHT`].
    pub light: u32,
}

/// A BVH node (binary, depth-first). Interior nodes: `count == 0`, the left
/// child follows the node, `index` is the right child. Leaves: `count > 0`
/// triangles starting at `index`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct BvhNode {
    pub min: [f32; 3],
    pub index: u32,
    pub max: [f32; 3],
    pub count: u32,
}

/// One triangle of an area light with the light's area CDF up to and
/// including it (the last of a light is exactly 1).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct EmitterTri {
    pub triangle: u32,
    pub cdf: f32,
}

/// A linear RGBA texel.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Texel {
    pub rgba: [f32; 4],
}
