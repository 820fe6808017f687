//! Raw `#[repr(C)]` Pod records of the blob, kept apart from the reading API.
//!
//! Every record is little-endian, has no padding bytes that are not named
//! fields, and has an alignment of at most 8, so each section (64-byte
//! aligned) can be cast in place.

use bytemuck::{Pod, Zeroable};

/// The first eight bytes of every blob.
pub const MAGIC: [u8; 8] = *b"KILNBLOB";
/// The blob format version. Any layout change bumps it.
pub const VERSION: u32 = 4;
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
    /// [`Bvh4Node`] records: the binary BVH collapsed to 4 children per node
    /// (present only when the intersector is `bvh`; the kernel prefers it
    /// to `BvhNodes`).
    Bvh4Nodes = 8,
    /// [`Bvh4QNode`] records: the 4-wide BVH with child boxes quantised to
    /// 8 bits, rounded outward (the kernel prefers it to `Bvh4Nodes`).
    Bvh4QNodes = 9,
    /// [`Bvh8QNode`] records: the binary BVH collapsed to 8 children per
    /// node, boxes quantised to 8 bits (the kernel prefers it to the others).
    Bvh8QNodes = 10,
}

impl SectionKind {
    /// Every kind this version knows, in table order.
    pub const ALL: [SectionKind; 10] = [
        SectionKind::Manifest,
        SectionKind::Triangles,
        SectionKind::Shading,
        SectionKind::TriInfo,
        SectionKind::BvhNodes,
        SectionKind::EmitterTris,
        SectionKind::Texels,
        SectionKind::Bvh4Nodes,
        SectionKind::Bvh4QNodes,
        SectionKind::Bvh8QNodes,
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
            SectionKind::Bvh4Nodes => std::mem::size_of::<Bvh4Node>(),
            SectionKind::Bvh4QNodes => std::mem::size_of::<Bvh4QNode>(),
            SectionKind::Bvh8QNodes => std::mem::size_of::<Bvh8QNode>(),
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
            SectionKind::Bvh4Nodes => "bvh4-nodes",
            SectionKind::Bvh4QNodes => "bvh4q-nodes",
            SectionKind::Bvh8QNodes => "bvh8q-nodes",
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
    /// The triangle's place in the scene's document order (before the BVH
    /// reorders triangles into leaf order): the key that breaks ties
    /// between equally close hits, so that every intersector, over any
    /// blob of the same scene, returns the same triangle (SEMANTICS §10).
    pub source: u32,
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

/// [`Bvh4Node::child`] of an unused child slot (its `count` is 0).
pub const BVH4_EMPTY: u32 = u32::MAX;

/// A node of the 4-wide BVH (depth-first, root at 0, every interior child
/// after its parent). The boxes of the four children are stored SoA so that
/// one SIMD instruction tests a plane of all four. Child slot `i` is
/// - a leaf when `count[i] > 0`: `count[i]` triangles from `child[i]`,
/// - an interior node when `count[i] == 0`: node `child[i]`,
/// - empty when `count[i] == 0` and `child[i] == BVH4_EMPTY` (the box is
///   then `+inf..-inf`, which no slab test enters).
///
/// Used slots come first, in the binary tree's depth-first order, so leaf
/// ranges increase with the slot. 128 bytes: in a 64-byte aligned section
/// every node spans exactly two cache lines.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Bvh4Node {
    pub min_x: [f32; 4],
    pub min_y: [f32; 4],
    pub min_z: [f32; 4],
    pub max_x: [f32; 4],
    pub max_y: [f32; 4],
    pub max_z: [f32; 4],
    pub child: [u32; 4],
    pub count: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<Bvh4Node>() == 128);

impl Bvh4Node {
    /// A node whose four slots are empty.
    pub const EMPTY: Bvh4Node = Bvh4Node {
        min_x: [f32::INFINITY; 4],
        min_y: [f32::INFINITY; 4],
        min_z: [f32::INFINITY; 4],
        max_x: [f32::NEG_INFINITY; 4],
        max_y: [f32::NEG_INFINITY; 4],
        max_z: [f32::NEG_INFINITY; 4],
        child: [BVH4_EMPTY; 4],
        count: [0; 4],
    };

    /// Whether slot `i` holds no child.
    pub fn is_empty_slot(&self, i: usize) -> bool {
        self.count[i] == 0 && self.child[i] == BVH4_EMPTY
    }

    /// The box of slot `i` as `(min, max)`.
    #[inline]
    pub fn slot_box(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        (
            [self.min_x[i], self.min_y[i], self.min_z[i]],
            [self.max_x[i], self.max_y[i], self.max_z[i]],
        )
    }

    /// Sets the box of slot `i`.
    pub fn set_slot_box(&mut self, i: usize, min: [f32; 3], max: [f32; 3]) {
        self.min_x[i] = min[0];
        self.min_y[i] = min[1];
        self.min_z[i] = min[2];
        self.max_x[i] = max[0];
        self.max_y[i] = max[1];
        self.max_z[i] = max[2];
    }
}

/// Smallest and largest [`Bvh4QNode::exp`].
pub const BVH4Q_EXP: std::ops::RangeInclusive<i8> = -126..=119;

/// A [`Bvh4Node`] in 64 bytes (one cache line): the child boxes are 8-bit
/// offsets from `origin` in steps of `2^exp` per axis, decoded as
/// `origin[a] + (q as f32) * 2^exp[a]` in `f32` (the product is exact, the
/// sum rounds to nearest). [`Bvh4QNode::quantise`] rounds min planes down
/// and max planes up, checking the decoded value, so every decoded box
/// contains the exact one. `q` holds `min_x, min_y, min_z, max_x, max_y,
/// max_z` as 4 bytes each (the `[f32; 32]` offsets of [`Bvh4Node`]).
/// `used` has bit `i` set when slot `i` holds a child; an empty slot has
/// `child == BVH4_EMPTY`, `count == 0` and `q` min 255, max 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Bvh4QNode {
    pub origin: [f32; 3],
    pub exp: [i8; 3],
    pub used: u8,
    pub q: [u8; 24],
    pub child: [u32; 4],
    pub count: [u16; 4],
}

const _: () = assert!(std::mem::size_of::<Bvh4QNode>() == 64);

impl Bvh4QNode {
    /// `2^exp[a]`.
    pub fn scale(&self, a: usize) -> f32 {
        f32::from_bits(((self.exp[a] as i32 + 127) as u32) << 23)
    }

    /// Whether slot `i` holds no child.
    pub fn is_empty_slot(&self, i: usize) -> bool {
        self.used >> i & 1 == 0
    }

    /// The decoded box of slot `i` as `(min, max)`.
    #[inline]
    pub fn slot_box(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        let d = |a: usize, k: usize| self.origin[a] + self.q[k + i] as f32 * self.scale(a);
        (
            std::array::from_fn(|a| d(a, 4 * a)),
            std::array::from_fn(|a| d(a, 4 * a + 12)),
        )
    }

    /// The node of `n` with its boxes rounded outward, or `None` when a
    /// leaf has more than `u16::MAX` triangles or a box is not finite.
    pub fn quantise(n: &Bvh4Node) -> Option<Bvh4QNode> {
        let used: Vec<usize> = (0..4).filter(|&i| !n.is_empty_slot(i)).collect();
        let mut out = Bvh4QNode {
            origin: [0.0; 3],
            exp: [*BVH4Q_EXP.start(); 3],
            used: 0,
            q: [0; 24],
            child: n.child,
            count: [0; 4],
        };
        for i in 0..4 {
            out.q[i..24]
                .iter_mut()
                .step_by(4)
                .take(3)
                .for_each(|q| *q = 255);
            out.q[12 + i..24].iter_mut().step_by(4).for_each(|q| *q = 0);
        }
        for &i in &used {
            out.used |= 1 << i;
            out.count[i] = u16::try_from(n.count[i]).ok()?;
        }
        for a in 0..3 {
            let boxes: Vec<(f32, f32)> = used
                .iter()
                .map(|&i| (n.slot_box(i).0[a], n.slot_box(i).1[a]))
                .collect();
            if boxes.is_empty() {
                continue;
            }
            let (origin, e, qs) = quantise_axis(&boxes)?;
            out.origin[a] = origin;
            out.exp[a] = e;
            for (&i, (qmin, qmax)) in used.iter().zip(qs) {
                out.q[4 * a + i] = qmin;
                out.q[12 + 4 * a + i] = qmax;
            }
        }
        Some(out)
    }
}

/// `2^e` for an exponent in [`BVH4Q_EXP`].
fn pow2(e: i8) -> f32 {
    f32::from_bits(((e as i32 + 127) as u32) << 23)
}

/// An axis' origin, exponent and `(q_min, q_max)` per box.
type QuantisedAxis = (f32, i8, [(u8, u8); 8]);

/// One axis of a quantised node: the origin (the smallest min plane), the
/// smallest exponent whose 255 steps reach the largest max plane, and for
/// each `(min, max)` the largest `q` decoding to `<= min` and the smallest
/// decoding to `>= max` (decoding, `origin + q * 2^e`, is monotonic in `q`).
/// `None` when a plane is not finite or a box is inverted.
fn quantise_axis(boxes: &[(f32, f32)]) -> Option<QuantisedAxis> {
    if boxes.len() > 8 {
        return None;
    }
    let lo = boxes.iter().map(|b| b.0).fold(f32::INFINITY, f32::min);
    let hi = boxes.iter().map(|b| b.1).fold(f32::NEG_INFINITY, f32::max);
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return None;
    }
    let dec = |e: i8, q: u8| lo + q as f32 * pow2(e);
    // `dec(e, 255)` is nondecreasing in `e` (a sum with a growing term,
    // rounded monotonically), so the smallest `e` that reaches `hi` is found
    // by bisection: the same answer as a linear scan, in 8 steps instead of
    // up to 246.
    let (mut a, mut b) = (*BVH4Q_EXP.start() as i32, *BVH4Q_EXP.end() as i32);
    if dec(b as i8, 255) < hi {
        return None;
    }
    while a < b {
        let m = (a + b).div_euclid(2);
        if dec(m as i8, 255) >= hi {
            b = m;
        } else {
            a = m + 1;
        }
    }
    let e = a as i8;
    // 2^-e: e is at least -126, so this is at most 2^126, finite.
    let inv_s = f32::from_bits(((127 - e as i32) as u32) << 23);
    let mut out = [(0u8, 0u8); 8];
    for (&(bmin, bmax), slot) in boxes.iter().zip(&mut out) {
        // Inverted (or NaN, which `lo`/`hi` let through) boxes.
        if bmin.partial_cmp(&bmax).is_none_or(|o| o.is_gt()) {
            return None;
        }
        // First guesses, corrected by the loops below (so any guess gives
        // the same answer): the steps from `lo`, by a multiplication with
        // the exact reciprocal of the power of two, truncated (`as`
        // saturates, and the differences are not negative) and rounded up.
        let steps = |x: f32| ((x - lo) * inv_s).clamp(0.0, 255.0);
        let mut qmin = steps(bmin) as u8;
        while qmin > 0 && dec(e, qmin) > bmin {
            qmin -= 1;
        }
        while qmin < 255 && dec(e, qmin + 1) <= bmin {
            qmin += 1;
        }
        let f = steps(bmax);
        let mut qmax = f as u8;
        if (qmax as f32) < f {
            qmax += 1;
        }
        while qmax < 255 && dec(e, qmax) < bmax {
            qmax += 1;
        }
        while qmax > 0 && dec(e, qmax - 1) >= bmax {
            qmax -= 1;
        }
        if dec(e, qmin) > bmin || dec(e, qmax) < bmax {
            return None;
        }
        *slot = (qmin, qmax);
    }
    Some((lo, e, out))
}

/// [`Bvh8QNode::count`] of an interior child; a leaf has 1 to
/// [`BVH8Q_MAX_LEAF`] triangles.
pub const BVH8Q_MAX_LEAF: u32 = u16::MAX as u32;

/// A node of the 8-wide quantised BVH (depth-first, root at 0, every
/// interior child after its parent), 128 bytes: two cache lines in a
/// 64-byte aligned section. The first line holds everything the child-box
/// test reads (`origin`, `exp`, `used`, `q`), the second what the traversal
/// reads for the children it enters (`child`, `count`).
///
/// The child boxes are 8-bit offsets from `origin` in steps of `2^exp` per
/// axis, decoded as `origin[a] + (q as f32) * 2^exp[a]` in `f32` (the
/// product is exact, the sum rounds to nearest), rounded outward by
/// [`Bvh8QNode::quantise`] so every decoded box contains the exact one.
/// `q` holds the planes `min_x, min_y, min_z, max_x, max_y, max_z` as 8
/// bytes each (slot `i` at byte `8 * plane + i`). Child slot `i` is
/// - empty when bit `i` of `used` is clear: `child == BVH4_EMPTY`,
///   `count == 0`, `q` min 255 and max 0;
/// - a leaf when `count[i] > 0`: `count[i]` triangles from `child[i]`;
/// - an interior node when `count[i] == 0`: node `child[i]`.
///
/// Used slots come first, in the binary tree's depth-first order, so leaf
/// ranges increase with the slot. `_reserved` is zero.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Bvh8QNode {
    pub origin: [f32; 3],
    pub exp: [i8; 3],
    pub used: u8,
    pub q: [u8; 48],
    pub child: [u32; 8],
    pub count: [u16; 8],
    pub _reserved: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<Bvh8QNode>() == 128);
const _: () = assert!(std::mem::offset_of!(Bvh8QNode, child) == 64);

impl Bvh8QNode {
    /// A node whose eight slots are empty.
    pub const EMPTY: Bvh8QNode = Bvh8QNode {
        origin: [0.0; 3],
        exp: [*BVH4Q_EXP.start(); 3],
        used: 0,
        q: {
            let mut q = [0u8; 48];
            let mut k = 0;
            while k < 24 {
                q[k] = 255;
                k += 1;
            }
            q
        },
        child: [BVH4_EMPTY; 8],
        count: [0; 8],
        _reserved: [0; 4],
    };

    /// `2^exp[a]`.
    pub fn scale(&self, a: usize) -> f32 {
        pow2(self.exp[a])
    }

    /// Whether slot `i` holds no child.
    pub fn is_empty_slot(&self, i: usize) -> bool {
        self.used >> i & 1 == 0
    }

    /// The decoded box of slot `i` as `(min, max)`.
    #[inline]
    pub fn slot_box(&self, i: usize) -> ([f32; 3], [f32; 3]) {
        let d = |a: usize, k: usize| self.origin[a] + self.q[k + i] as f32 * self.scale(a);
        (
            std::array::from_fn(|a| d(a, 8 * a)),
            std::array::from_fn(|a| d(a, 8 * a + 24)),
        )
    }

    /// A node of up to 8 used slots `(min, max, child, count)` (slot `i`
    /// from `slots[i]`; `count == 0` for an interior child, whose `child`
    /// may be patched later), boxes rounded outward. `None` when there are
    /// no or more than 8 slots, a leaf has more than [`BVH8Q_MAX_LEAF`]
    /// triangles, or a box is not finite or inverted.
    pub fn quantise(slots: &[([f32; 3], [f32; 3], u32, u32)]) -> Option<Bvh8QNode> {
        if slots.is_empty() || slots.len() > 8 {
            return None;
        }
        let mut out = Bvh8QNode::EMPTY;
        for (i, &(_, _, child, count)) in slots.iter().enumerate() {
            if count > BVH8Q_MAX_LEAF {
                return None;
            }
            out.used |= 1 << i;
            out.child[i] = child;
            out.count[i] = count as u16;
        }
        for a in 0..3 {
            let mut boxes = [(0.0f32, 0.0f32); 8];
            for (b, s) in boxes.iter_mut().zip(slots) {
                *b = (s.0[a], s.1[a]);
            }
            let (origin, e, qs) = quantise_axis(&boxes[..slots.len()])?;
            out.origin[a] = origin;
            out.exp[a] = e;
            for (i, &(qmin, qmax)) in qs[..slots.len()].iter().enumerate() {
                out.q[8 * a + i] = qmin;
                out.q[24 + 8 * a + i] = qmax;
            }
        }
        Some(out)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The bisection in `quantise_axis` picks the exponent a linear scan
    /// of [`BVH4Q_EXP`] would, at every scale.
    #[test]
    fn quantise_axis_exponent_is_the_smallest_that_reaches() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 40) as f32 / (1u64 << 24) as f32
        };
        for k in 0..20_000 {
            let scale = [1e-30f32, 1e-6, 1.0, 3.0, 1e6, 1e30][k % 6];
            let lo = (next() - 0.5) * scale;
            let w = next() * scale * if k % 7 == 0 { 0.0 } else { 1.0 };
            let boxes = [(lo, lo + w), (lo + w * 0.25, lo + w * 0.5)];
            let linear = BVH4Q_EXP.clone().find(|&e| lo + 255.0 * pow2(e) >= lo + w);
            let got = quantise_axis(&boxes).map(|(_, e, _)| e);
            assert_eq!(got, linear, "{boxes:?}");
        }
    }
}
