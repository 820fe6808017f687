//! Reading and validating a blob.

use crate::layout::*;
use crate::manifest::*;
use crate::{decode_manifest, FeatureSet};
use thiserror::Error;

/// Why a blob was rejected.
#[derive(Debug, Error, PartialEq)]
pub enum BlobError {
    #[error("not a kiln blob (bad magic); compile the scene with `scenec scene.xml -o scene.bin`")]
    BadMagic,
    #[error(
        "blob format version {found}, this kernel reads version {expected}: recompile with scenec"
    )]
    Version { found: u32, expected: u32 },
    #[error("blob was written with a different byte order")]
    Endian,
    #[error(
        "blob is truncated or has trailing bytes: header says {expected} bytes, file has {found}"
    )]
    Length { expected: u64, found: u64 },
    #[error("blob buffer is not aligned for in-place use")]
    Misaligned,
    #[error("unknown section kind {0}: recompile with scenec")]
    UnknownSection(u32),
    #[error("section `{0}` appears twice")]
    DuplicateSection(&'static str),
    #[error("section `{0}` is missing")]
    MissingSection(&'static str),
    #[error("section `{name}` is malformed: {why}")]
    Section { name: &'static str, why: String },
    #[error("section `{0}` fails its checksum (corrupt file)")]
    Checksum(&'static str),
    #[error("unknown feature bits {0:#x}: recompile with scenec")]
    Features(u64),
    #[error("manifest cannot be decoded: {0}")]
    Manifest(String),
    #[error("invalid blob: {0}")]
    Invalid(String),
}

/// Bytes with an alignment suitable for casting any blob record (used where
/// the blob is not memory-mapped, e.g. in tests).
pub struct AlignedBuf {
    words: Vec<u64>,
    len: usize,
}

impl AlignedBuf {
    pub fn new(bytes: &[u8]) -> AlignedBuf {
        let mut words = vec![0u64; bytes.len().div_ceil(8)];
        bytemuck::cast_slice_mut::<u64, u8>(&mut words)[..bytes.len()].copy_from_slice(bytes);
        AlignedBuf {
            words,
            len: bytes.len(),
        }
    }
    pub fn as_bytes(&self) -> &[u8] {
        &bytemuck::cast_slice::<u64, u8>(&self.words)[..self.len]
    }
}

/// A validated blob: typed views into the bytes it was parsed from.
#[derive(Debug)]
pub struct Blob<'a> {
    pub header: Header,
    pub features: FeatureSet,
    pub manifest: Manifest,
    pub triangles: &'a [Triangle],
    pub shading: &'a [TriShading],
    pub tri_info: &'a [TriInfo],
    pub bvh_nodes: &'a [BvhNode],
    pub bvh4_nodes: &'a [Bvh4Node],
    pub bvh4q_nodes: &'a [Bvh4QNode],
    pub bvh8q_nodes: &'a [Bvh8QNode],
    pub emitter_tris: &'a [EmitterTri],
    pub texels: &'a [Texel],
    /// The section table as found (for `kernel info`).
    pub sections: Vec<SectionEntry>,
}

/// blake3 of the header (checksum field zeroed) and the section table.
pub(crate) fn header_checksum(header_and_table: &[u8]) -> [u8; 32] {
    let mut h = blake3::Hasher::new();
    h.update(&header_and_table[..HEADER_CHECKSUM_AT]);
    h.update(&[0u8; 32]);
    h.update(&header_and_table[HEADER_CHECKSUM_AT + 32..]);
    *h.finalize().as_bytes()
}

fn invalid(why: impl Into<String>) -> BlobError {
    BlobError::Invalid(why.into())
}

fn cast<T: bytemuck::Pod>(bytes: &[u8], kind: SectionKind) -> Result<&[T], BlobError> {
    // An absent optional section is `&[]`, whose dangling pointer need not
    // be aligned for `T`; bytemuck would reject it.
    if bytes.is_empty() {
        return Ok(&[]);
    }
    bytemuck::try_cast_slice(bytes).map_err(|e| BlobError::Section {
        name: kind.name(),
        why: format!("{e:?}"),
    })
}

impl<'a> Blob<'a> {
    /// Checks every byte of `bytes` once and returns typed views.
    pub fn parse(bytes: &'a [u8]) -> Result<Blob<'a>, BlobError> {
        Self::parse_with(bytes, true)
    }

    /// [`Blob::parse`] for a blob this program has already validated in
    /// full (the kernel's own compile cache, whose record of the file's size
    /// and modification time still matches): every structural check and
    /// every index is checked as always, so the typed views are as safe to
    /// use; the section checksums, the zero padding and the finiteness of
    /// every vertex and shading record (what guards against corruption, not
    /// against out-of-bounds access) are not re-read. A few milliseconds for
    /// a million triangles instead of tens.
    pub fn parse_trusted(bytes: &'a [u8]) -> Result<Blob<'a>, BlobError> {
        Self::parse_with(bytes, false)
    }

    fn parse_with(bytes: &'a [u8], full: bool) -> Result<Blob<'a>, BlobError> {
        let header_len = std::mem::size_of::<Header>();
        if bytes.len() < header_len || bytes[..8] != MAGIC {
            return Err(BlobError::BadMagic);
        }
        let header: Header = bytemuck::pod_read_unaligned(&bytes[..header_len]);
        if header.version != VERSION {
            return Err(BlobError::Version {
                found: header.version,
                expected: VERSION,
            });
        }
        if u32::from_le(header.endian) != ENDIAN_MARKER || !cfg!(target_endian = "little") {
            return Err(BlobError::Endian);
        }
        if header.file_len != bytes.len() as u64 {
            return Err(BlobError::Length {
                expected: header.file_len,
                found: bytes.len() as u64,
            });
        }
        if !(bytes.as_ptr() as usize).is_multiple_of(8) {
            return Err(BlobError::Misaligned);
        }
        if header.features & !FeatureSet::known_bits() != 0 {
            return Err(BlobError::Features(
                header.features & !FeatureSet::known_bits(),
            ));
        }
        let entry_len = std::mem::size_of::<SectionEntry>();
        let table_end = (header.section_count as usize)
            .checked_mul(entry_len)
            .and_then(|n| n.checked_add(header_len))
            .filter(|&end| end <= bytes.len())
            .ok_or_else(|| invalid("section table runs past the end of the blob"))?;
        if header_checksum(&bytes[..table_end]) != header.header_checksum {
            return Err(BlobError::Checksum("header"));
        }
        let mut sections = Vec::with_capacity(header.section_count as usize);
        let mut found: [Option<&'a [u8]>; 11] = [None; 11];
        for chunk in bytes[header_len..table_end].chunks_exact(entry_len) {
            let e: SectionEntry = bytemuck::pod_read_unaligned(chunk);
            let kind = SectionKind::from_u32(e.kind).ok_or(BlobError::UnknownSection(e.kind))?;
            let name = kind.name();
            let bad = |why: String| BlobError::Section { name, why };
            if e.elem_size != kind.elem_size() {
                return Err(bad(format!(
                    "record size {} instead of {}",
                    e.elem_size,
                    kind.elem_size()
                )));
            }
            if !e.offset.is_multiple_of(SECTION_ALIGN) || e.offset < table_end as u64 {
                return Err(bad(format!(
                    "offset {} is not 64-byte aligned after the table",
                    e.offset
                )));
            }
            if !e.len.is_multiple_of(e.elem_size as u64) {
                return Err(bad(format!(
                    "length {} is not a multiple of {}",
                    e.len, e.elem_size
                )));
            }
            let end = e
                .offset
                .checked_add(e.len)
                .filter(|&end| end <= bytes.len() as u64)
                .ok_or_else(|| bad("runs past the end of the blob".into()))?;
            let data = &bytes[e.offset as usize..end as usize];
            let checked = full || kind == SectionKind::Manifest;
            if checked && crate::checksum(data) != e.checksum {
                return Err(BlobError::Checksum(name));
            }
            let slot = &mut found[kind as usize];
            if slot.is_some() {
                return Err(BlobError::DuplicateSection(name));
            }
            *slot = Some(data);
            sections.push(e);
        }
        // Bytes between and after sections are zero padding.
        let mut covered: Vec<(u64, u64)> = sections
            .iter()
            .map(|e| (e.offset, e.offset + e.len))
            .collect();
        covered.sort_unstable();
        let mut at = table_end as u64;
        for (start, end) in covered
            .iter()
            .copied()
            .chain(std::iter::once((bytes.len() as u64, bytes.len() as u64)))
        {
            if start < at {
                return Err(invalid("sections overlap"));
            }
            if full && bytes[at as usize..start as usize].iter().any(|&b| b != 0) {
                return Err(invalid("non-zero bytes in the padding between sections"));
            }
            at = end;
        }
        let get = |kind: SectionKind| found[kind as usize];
        let need = |kind: SectionKind| get(kind).ok_or(BlobError::MissingSection(kind.name()));
        let manifest = decode_manifest(need(SectionKind::Manifest)?)?;
        // Sections a blob may leave out are empty slices.
        fn optional_in<'b, T: bytemuck::Pod>(
            found: &[Option<&'b [u8]>],
            kind: SectionKind,
        ) -> Result<&'b [T], BlobError> {
            found[kind as usize].map_or(Ok(&[]), |bytes| cast(bytes, kind))
        }
        let blob = Blob {
            header,
            features: FeatureSet(header.features),
            triangles: cast(need(SectionKind::Triangles)?, SectionKind::Triangles)?,
            shading: cast(need(SectionKind::Shading)?, SectionKind::Shading)?,
            tri_info: cast(need(SectionKind::TriInfo)?, SectionKind::TriInfo)?,
            bvh_nodes: optional_in(&found, SectionKind::BvhNodes)?,
            bvh4_nodes: optional_in(&found, SectionKind::Bvh4Nodes)?,
            bvh4q_nodes: optional_in(&found, SectionKind::Bvh4QNodes)?,
            bvh8q_nodes: optional_in(&found, SectionKind::Bvh8QNodes)?,
            emitter_tris: optional_in(&found, SectionKind::EmitterTris)?,
            texels: optional_in(&found, SectionKind::Texels)?,
            manifest,
            sections,
        };
        blob.validate(full)?;
        Ok(blob)
    }

    /// Reads only the header and the manifest of a blob from `r` (a file,
    /// say), checking the header, the section table and the manifest's own
    /// checksum: enough for an up-to-date check, without reading (or
    /// validating) the large sections. Use [`Blob::parse`] to render.
    pub fn read_manifest<R: std::io::Read + std::io::Seek>(
        r: &mut R,
    ) -> Result<(Header, Manifest), BlobError> {
        use std::io::SeekFrom;
        let io = |e: std::io::Error| invalid(format!("cannot read the blob: {e}"));
        let header_len = std::mem::size_of::<Header>();
        let mut head = vec![0u8; header_len];
        r.read_exact(&mut head).map_err(|_| BlobError::BadMagic)?;
        if head[..8] != MAGIC {
            return Err(BlobError::BadMagic);
        }
        let header: Header = bytemuck::pod_read_unaligned(&head);
        if header.version != VERSION {
            return Err(BlobError::Version {
                found: header.version,
                expected: VERSION,
            });
        }
        let entry_len = std::mem::size_of::<SectionEntry>();
        let count = (header.section_count as usize).min(64);
        let mut table = vec![0u8; count * entry_len];
        r.read_exact(&mut table).map_err(io)?;
        head.extend_from_slice(&table);
        if header.section_count as usize != count
            || header_checksum(&head) != header.header_checksum
        {
            return Err(BlobError::Checksum("header"));
        }
        let entry = table
            .chunks_exact(entry_len)
            .map(bytemuck::pod_read_unaligned::<SectionEntry>)
            .find(|e| e.kind == SectionKind::Manifest as u32)
            .ok_or(BlobError::MissingSection(SectionKind::Manifest.name()))?;
        if entry
            .offset
            .checked_add(entry.len)
            .is_none_or(|end| end > header.file_len)
            || entry.len > 1 << 30
        {
            return Err(invalid("the manifest runs past the end of the blob"));
        }
        r.seek(SeekFrom::Start(entry.offset)).map_err(io)?;
        let mut data = vec![0u8; entry.len as usize];
        r.read_exact(&mut data).map_err(io)?;
        if crate::checksum(&data) != entry.checksum {
            return Err(BlobError::Checksum(SectionKind::Manifest.name()));
        }
        Ok((header, decode_manifest(&data)?))
    }

    /// Checks every index and every number the kernel relies on (`full`:
    /// also the finiteness of every vertex and shading record).
    fn validate(&self, full: bool) -> Result<(), BlobError> {
        let m = &self.manifest;
        let n = self.triangles.len();
        if self.shading.len() != n || self.tri_info.len() != n {
            return Err(invalid(format!(
                "{} triangles but {} shading and {} tri-info records",
                n,
                self.shading.len(),
                self.tri_info.len()
            )));
        }
        if n > u32::MAX as usize - 1 {
            return Err(invalid("too many triangles"));
        }
        let finite3 = |v: &[f32; 3]| v.iter().all(|x| x.is_finite());
        let (triangles, shading) = if full {
            (self.triangles, self.shading)
        } else {
            (&[][..], &[][..])
        };
        for (i, t) in triangles.iter().enumerate() {
            if !t.v.iter().all(finite3) {
                return Err(invalid(format!("triangle {i} has a non-finite vertex")));
            }
        }
        for (i, s) in shading.iter().enumerate() {
            if !s.n.iter().all(finite3) || !s.uv.iter().flatten().all(|x| x.is_finite()) {
                return Err(invalid(format!("triangle {i} has non-finite shading data")));
            }
        }
        for (i, t) in self.tri_info.iter().enumerate() {
            if t.material as usize >= m.materials.len() {
                return Err(invalid(format!(
                    "triangle {i} names material {} of {}",
                    t.material,
                    m.materials.len()
                )));
            }
            if t.source as usize >= n {
                return Err(invalid(format!(
                    "triangle {i} has document position {} of {n}",
                    t.source
                )));
            }
            if t.light != NO_LIGHT && t.light as usize >= m.lights.len() {
                return Err(invalid(format!(
                    "triangle {i} names light {} of {}",
                    t.light,
                    m.lights.len()
                )));
            }
        }
        self.validate_camera()?;
        self.validate_materials()?;
        self.validate_textures()?;
        self.validate_lights()?;
        self.validate_bvh()?;
        self.validate_bvh4()?;
        self.validate_bvh4q()?;
        self.validate_bvh8q()?;
        Ok(())
    }

    fn validate_camera(&self) -> Result<(), BlobError> {
        let c = &self.manifest.camera;
        let ok = [c.eye, c.forward, c.right, c.up]
            .iter()
            .flatten()
            .all(|x| x.is_finite())
            && c.fov_y_deg > 0.0
            && c.fov_y_deg < 180.0
            && (1..=16384).contains(&c.width)
            && (1..=16384).contains(&c.height);
        if !ok {
            return Err(invalid("camera is out of range"));
        }
        let spp = match self.manifest.renderer {
            Renderer::Raycasting => 1,
            Renderer::RecursiveRaytracing {
                max_depth,
                samples_per_pixel,
            } => {
                if max_depth > 1024 {
                    return Err(invalid("maxDepth is out of range"));
                }
                samples_per_pixel
            }
            Renderer::Pathtracing {
                samples_per_pixel, ..
            } => samples_per_pixel,
        };
        if !(1..=65536).contains(&spp) {
            return Err(invalid("samplesPerPixel is out of range"));
        }
        if self.manifest.intersector == Intersector::Linear
            && !(self.bvh_nodes.is_empty()
                && self.bvh4_nodes.is_empty()
                && self.bvh4q_nodes.is_empty()
                && self.bvh8q_nodes.is_empty())
        {
            return Err(invalid(
                "a BVH section in a blob whose intersector is `linear`",
            ));
        }
        Ok(())
    }

    fn validate_materials(&self) -> Result<(), BlobError> {
        let ntex = self.manifest.textures.len();
        let tex_ok = |t: u32| (t as usize) < ntex;
        let color_ok = |c: &ColorSource| match c {
            ColorSource::Const(v) => v.iter().all(|x| x.is_finite() && *x >= 0.0),
            ColorSource::Texture { texture } => tex_ok(*texture),
        };
        let scalar_ok = |s: &ScalarSource| match s {
            ScalarSource::Const(v) => v.is_finite() && *v >= 0.0,
            ScalarSource::Texture {
                texture,
                channel,
                scale,
            } => tex_ok(*texture) && *channel < 4 && scale.is_finite() && *scale >= 0.0,
        };
        for (mi, mat) in self.manifest.materials.iter().enumerate() {
            let bad = |why: &str| invalid(format!("material {mi} (`{}`): {why}", mat.name));
            if mat.root as usize >= mat.nodes.len() {
                return Err(bad("root index out of range"));
            }
            for (i, node) in mat.nodes.iter().enumerate() {
                let child_ok = |c: u32| (c as usize) < i;
                let ok = match node {
                    BsdfNode::Diffuse { albedo } => color_ok(albedo),
                    BsdfNode::Phong { albedo, sharpness } => {
                        color_ok(albedo) && scalar_ok(sharpness)
                    }
                    BsdfNode::Sum(children) => children.iter().all(|&c| child_ok(c)),
                    BsdfNode::NormalMap { texture, inner } => tex_ok(*texture) && child_ok(*inner),
                    BsdfNode::BumpMap {
                        texture,
                        scale,
                        channel,
                        inner,
                    } => tex_ok(*texture) && scale.is_finite() && *channel < 4 && child_ok(*inner),
                };
                if !ok {
                    return Err(bad(&format!("node {i} has an invalid index or value")));
                }
            }
        }
        Ok(())
    }

    fn validate_textures(&self) -> Result<(), BlobError> {
        for (i, t) in self.manifest.textures.iter().enumerate() {
            let end = (t.width as u64)
                .checked_mul(t.height as u64)
                .and_then(|n| n.checked_add(t.first_texel));
            let ok = t.width >= 1
                && t.height >= 1
                && t.width <= 16384
                && t.height <= 16384
                && end.is_some_and(|end| end <= self.texels.len() as u64);
            if !ok {
                return Err(invalid(format!(
                    "texture {i} (`{}`) lies outside the texel section",
                    t.name
                )));
            }
        }
        if !self
            .texels
            .iter()
            .all(|t| t.rgba.iter().all(|x| x.is_finite()))
        {
            return Err(invalid("a texel is not finite"));
        }
        Ok(())
    }

    fn validate_lights(&self) -> Result<(), BlobError> {
        let finite = |v: &[f32; 3]| v.iter().all(|x| x.is_finite());
        let nonneg = |v: &[f32; 3]| v.iter().all(|x| x.is_finite() && *x >= 0.0);
        let att_ok = |a: &[f32; 3]| nonneg(a) && a.iter().any(|x| *x > 0.0);
        let unit = |v: &[f32; 3]| {
            finite(v) && ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 1.0).abs() < 1e-3
        };
        for (i, l) in self.manifest.lights.iter().enumerate() {
            let ok = match l {
                Light::Point {
                    position,
                    power,
                    attenuation,
                } => finite(position) && nonneg(power) && att_ok(attenuation),
                Light::Spot {
                    position,
                    direction,
                    power,
                    cutoff_deg,
                    sharpness,
                    attenuation,
                } => {
                    finite(position)
                        && unit(direction)
                        && nonneg(power)
                        && *cutoff_deg > 0.0
                        && *cutoff_deg <= 180.0
                        && sharpness.is_finite()
                        && *sharpness >= 0.0
                        && att_ok(attenuation)
                }
                Light::Directional {
                    direction,
                    irradiance,
                } => unit(direction) && nonneg(irradiance),
                Light::Area {
                    power,
                    attenuation,
                    radiance,
                    area,
                    first,
                    count,
                } => {
                    let range = (*first as usize)
                        .checked_add(*count as usize)
                        .filter(|&end| end <= self.emitter_tris.len() && *count > 0);
                    nonneg(power)
                        && att_ok(attenuation)
                        && nonneg(radiance)
                        && area.is_finite()
                        && *area > 0.0
                        && range.is_some_and(|end| {
                            let tris = &self.emitter_tris[*first as usize..end];
                            let mut prev = 0.0f32;
                            tris.iter().all(|e| {
                                let ok = (e.triangle as usize) < self.triangles.len()
                                    && self.tri_info[e.triangle as usize].light == i as u32
                                    && e.cdf >= prev
                                    && e.cdf <= 1.0;
                                prev = e.cdf;
                                ok
                            }) && prev == 1.0
                        })
                }
            };
            if !ok {
                return Err(invalid(format!("light {i} has an invalid value or range")));
            }
        }
        Ok(())
    }

    /// The BVH is a binary tree laid out depth-first (left child right after
    /// its parent, every node reached exactly once), and its leaves cover
    /// every triangle exactly once. A blob whose intersector is `bvh` must
    /// have a BVH (binary or 4-wide) when it has triangles.
    fn validate_bvh(&self) -> Result<(), BlobError> {
        let nodes = self.bvh_nodes;
        let ntri = self.triangles.len();
        if nodes.is_empty() {
            if self.manifest.intersector == Intersector::Bvh
                && ntri > 0
                && self.bvh4_nodes.is_empty()
                && self.bvh4q_nodes.is_empty()
                && self.bvh8q_nodes.is_empty()
            {
                return Err(invalid(
                    "the intersector is `bvh` but the blob has no BVH: recompile with scenec",
                ));
            }
            return Ok(());
        }
        let bad = |i: usize, why: &str| invalid(format!("BVH node {i} {why}"));
        let mut covered = vec![0u64; ntri.div_ceil(64)];
        // Right children still to visit, deepest last.
        let mut pending: Vec<u32> = Vec::new();
        for (i, node) in nodes.iter().enumerate() {
            let ok_box = node.min.iter().chain(&node.max).all(|x| x.is_finite())
                && (0..3).all(|a| node.min[a] <= node.max[a]);
            if !ok_box {
                return Err(bad(i, "has a non-finite or inverted box"));
            }
            if node.count == 0 {
                // Interior: left child is i + 1, the right child after it.
                let r = node.index as usize;
                if r <= i + 1 || r >= nodes.len() {
                    return Err(bad(i, "has an invalid child"));
                }
                pending.push(node.index);
            } else {
                let first = node.index as usize;
                let end = first
                    .checked_add(node.count as usize)
                    .filter(|&end| end <= ntri)
                    .ok_or_else(|| bad(i, "has a triangle range past the end"))?;
                for t in first..end {
                    let (word, bit) = (t / 64, 1u64 << (t % 64));
                    if covered[word] & bit != 0 {
                        return Err(bad(i, &format!("holds triangle {t}, already in a leaf")));
                    }
                    covered[word] |= bit;
                }
                // Depth-first: after a leaf comes the right child of the
                // deepest interior node whose right side is not yet visited.
                let next = pending.pop();
                if next.map_or(i + 1 != nodes.len(), |r| r as usize != i + 1) {
                    return Err(bad(
                        i,
                        "is followed by a node outside the depth-first order",
                    ));
                }
            }
        }
        // The last node is a leaf (an interior one fails above) and nothing
        // is pending after it.
        if let Some(t) = (0..ntri).find(|&t| covered[t / 64] & (1 << (t % 64)) == 0) {
            return Err(invalid(format!("triangle {t} is in no BVH leaf")));
        }
        Ok(())
    }

    /// The 4-wide BVH is a tree rooted at node 0 whose interior children
    /// come strictly after their parent (so traversal terminates), each
    /// node referenced once; used slots have finite boxes and leaves cover
    /// every triangle exactly once.
    fn validate_bvh4(&self) -> Result<(), BlobError> {
        let nodes = self.bvh4_nodes;
        if nodes.is_empty() {
            return Ok(());
        }
        let ntri = self.triangles.len();
        let bad = |i: usize, s: usize, why: &str| invalid(format!("BVH4 node {i} slot {s} {why}"));
        let mut covered = vec![0u64; ntri.div_ceil(64)];
        let mut referenced = vec![false; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            if i > 0 && !referenced[i] {
                return Err(invalid(format!("BVH4 node {i} has no parent")));
            }
            for s in 0..4 {
                if node.is_empty_slot(s) {
                    continue;
                }
                let slot = Slot {
                    node: i,
                    slot: s,
                    bounds: node.slot_box(s),
                    child: node.child[s],
                    count: node.count[s],
                };
                slot.check(nodes.len(), ntri, &mut referenced, &mut covered, &bad)?;
            }
        }
        if let Some(t) = (0..ntri).find(|&t| covered[t / 64] & (1 << (t % 64)) == 0) {
            return Err(invalid(format!("triangle {t} is in no BVH4 leaf")));
        }
        Ok(())
    }
}

impl Blob<'_> {
    /// As [`Blob::validate_bvh4`] for the quantised nodes, plus: exponents
    /// in [`BVH4Q_EXP`], a finite origin, `used` bits that agree with the
    /// empty-slot marker, and finite, non-inverted decoded boxes.
    fn validate_bvh4q(&self) -> Result<(), BlobError> {
        let nodes = self.bvh4q_nodes;
        if nodes.is_empty() {
            return Ok(());
        }
        let ntri = self.triangles.len();
        let bad = |i: usize, s: usize, why: &str| invalid(format!("BVH4Q node {i} slot {s} {why}"));
        let mut covered = vec![0u64; ntri.div_ceil(64)];
        let mut referenced = vec![false; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            if i > 0 && !referenced[i] {
                return Err(invalid(format!("BVH4Q node {i} has no parent")));
            }
            if node.used > 0xf
                || !node.origin.iter().all(|x| x.is_finite())
                || !node.exp.iter().all(|e| BVH4Q_EXP.contains(e))
            {
                return Err(invalid(format!(
                    "BVH4Q node {i} has an invalid origin, scale or slot mask"
                )));
            }
            for s in 0..4 {
                let empty = node.child[s] == BVH4_EMPTY && node.count[s] == 0;
                if empty != node.is_empty_slot(s) {
                    return Err(bad(i, s, "disagrees with the slot mask"));
                }
                if empty {
                    continue;
                }
                let slot = Slot {
                    node: i,
                    slot: s,
                    bounds: node.slot_box(s),
                    child: node.child[s],
                    count: u32::from(node.count[s]),
                };
                slot.check(nodes.len(), ntri, &mut referenced, &mut covered, &bad)?;
            }
        }
        if let Some(t) = (0..ntri).find(|&t| covered[t / 64] & (1 << (t % 64)) == 0) {
            return Err(invalid(format!("triangle {t} is in no BVH4Q leaf")));
        }
        Ok(())
    }
}

impl Blob<'_> {
    /// As [`Blob::validate_bvh4q`] for the 8-wide quantised nodes: a tree
    /// rooted at node 0 whose interior children come strictly after their
    /// parent, each node referenced once; exponents in [`BVH4Q_EXP`], a
    /// finite origin, `used` bits that agree with the empty-slot marker,
    /// used slots first, zero reserved bytes, finite non-inverted decoded
    /// boxes, and leaves covering every triangle exactly once.
    fn validate_bvh8q(&self) -> Result<(), BlobError> {
        let nodes = self.bvh8q_nodes;
        if nodes.is_empty() {
            return Ok(());
        }
        let ntri = self.triangles.len();
        let bad = |i: usize, s: usize, why: &str| invalid(format!("BVH8Q node {i} slot {s} {why}"));
        let mut covered = vec![0u64; ntri.div_ceil(64)];
        let mut referenced = vec![false; nodes.len()];
        for (i, node) in nodes.iter().enumerate() {
            if i > 0 && !referenced[i] {
                return Err(invalid(format!("BVH8Q node {i} has no parent")));
            }
            if node.used == 0
                || node.used & node.used.wrapping_add(1) != 0
                || node._reserved != [0; 4]
                || !node.origin.iter().all(|x| x.is_finite())
                || !node.exp.iter().all(|e| BVH4Q_EXP.contains(e))
            {
                return Err(invalid(format!(
                    "BVH8Q node {i} has an invalid origin, scale, slot mask or reserved field"
                )));
            }
            for s in 0..8 {
                if node.is_empty_slot(s) {
                    let inert = node.child[s] == BVH4_EMPTY
                        && node.count[s] == 0
                        && (0..3).all(|a| node.q[8 * a + s] == 255 && node.q[24 + 8 * a + s] == 0);
                    if !inert {
                        return Err(bad(i, s, "is unused but not empty"));
                    }
                    continue;
                }
                let slot = Slot {
                    node: i,
                    slot: s,
                    bounds: node.slot_box(s),
                    child: node.child[s],
                    count: u32::from(node.count[s]),
                };
                slot.check(nodes.len(), ntri, &mut referenced, &mut covered, &bad)?;
            }
        }
        if let Some(t) = (0..ntri).find(|&t| covered[t / 64] & (1 << (t % 64)) == 0) {
            return Err(invalid(format!("triangle {t} is in no BVH8Q leaf")));
        }
        Ok(())
    }
}

/// Summary figures of a binary BVH in the blob layout (for `kernel info`
/// and `scenec --emit ir`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    pub nodes: u64,
    pub leaves: u64,
    /// Most triangles in one leaf.
    pub max_leaf: u32,
    /// Edges from the root to the deepest leaf (0 for a lone leaf).
    pub max_depth: u32,
    /// Sum over nodes of `area(node) / area(root)` times the node's cost:
    /// 1 for an interior node (traversal), its triangle count for a leaf
    /// (one intersection each).
    pub sah_cost: f64,
    pub bytes: u64,
}

/// One used slot of a 4-wide node (either layout), as the validator sees it.
struct Slot {
    node: usize,
    slot: usize,
    bounds: ([f32; 3], [f32; 3]),
    child: u32,
    count: u32,
}

impl Slot {
    /// A finite, non-inverted box; an interior child strictly after its
    /// node, in range and referenced once; a leaf range in bounds whose
    /// triangles no other leaf holds (marked in `covered`).
    fn check(
        &self,
        n_nodes: usize,
        ntri: usize,
        referenced: &mut [bool],
        covered: &mut [u64],
        bad: &dyn Fn(usize, usize, &str) -> BlobError,
    ) -> Result<(), BlobError> {
        let (i, s) = (self.node, self.slot);
        let (min, max) = self.bounds;
        if !min.iter().chain(&max).all(|x| x.is_finite()) || (0..3).any(|a| min[a] > max[a]) {
            return Err(bad(i, s, "has a non-finite or inverted box"));
        }
        let child = self.child as usize;
        if self.count == 0 {
            if child <= i || child >= n_nodes || referenced[child] {
                return Err(bad(i, s, "has an invalid child"));
            }
            referenced[child] = true;
            return Ok(());
        }
        let end = child
            .checked_add(self.count as usize)
            .filter(|&end| end <= ntri)
            .ok_or_else(|| bad(i, s, "has a triangle range past the end"))?;
        for t in child..end {
            let (word, bit) = (t / 64, 1u64 << (t % 64));
            if covered[word] & bit != 0 {
                return Err(bad(i, s, &format!("holds triangle {t}, already in a leaf")));
            }
            covered[word] |= bit;
        }
        Ok(())
    }
}

/// Half the surface area of a box (0 for an empty one), in f64.
fn half_area(lo: [f32; 3], hi: [f32; 3]) -> f64 {
    let d: [f64; 3] = std::array::from_fn(|a| (hi[a] as f64 - lo[a] as f64).max(0.0));
    d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
}

/// [`BvhStats`] of depth-first `nodes`, in one pass. Never panics; the
/// figures are meaningful for a validated BVH.
pub fn bvh_stats(nodes: &[BvhNode]) -> BvhStats {
    let area = |n: &BvhNode| half_area(n.min, n.max);
    let mut s = BvhStats {
        nodes: nodes.len() as u64,
        bytes: std::mem::size_of_val(nodes) as u64,
        ..BvhStats::default()
    };
    let Some(root) = nodes.first() else {
        return s;
    };
    let root_area = area(root);
    // Depths of the right children still to visit.
    let mut pending: Vec<u32> = Vec::new();
    let mut depth = 0u32;
    for n in nodes {
        let weight = if root_area > 0.0 {
            area(n) / root_area
        } else {
            1.0
        };
        if n.count == 0 {
            s.sah_cost += weight;
            depth += 1;
            pending.push(depth);
        } else {
            s.sah_cost += weight * n.count as f64;
            s.leaves += 1;
            s.max_leaf = s.max_leaf.max(n.count);
            s.max_depth = s.max_depth.max(depth);
            depth = pending.pop().unwrap_or(0);
        }
    }
    s
}

/// [`BvhStats`] of a 4-wide BVH (root at node 0). Interior slots count as
/// nodes of their own and leaf slots as leaves, so the figures compare with
/// the binary tree's; the SAH cost counts one traversal step per 4-wide node
/// visited. Never panics; the depth walk is bounded by the node count.
pub fn bvh4_stats(nodes: &[Bvh4Node]) -> BvhStats {
    wide_stats(nodes.len(), std::mem::size_of_val(nodes), 4, |i, k| {
        let n = &nodes[i];
        (!n.is_empty_slot(k)).then(|| (n.slot_box(k), n.child[k], n.count[k]))
    })
}

/// [`bvh4_stats`] of an 8-wide quantised BVH, on the decoded boxes.
pub fn bvh8q_stats(nodes: &[Bvh8QNode]) -> BvhStats {
    wide_stats(nodes.len(), std::mem::size_of_val(nodes), 8, |i, k| {
        let n = &nodes[i];
        (!n.is_empty_slot(k)).then(|| (n.slot_box(k), n.child[k], u32::from(n.count[k])))
    })
}

/// The stats of a wide BVH of `len` nodes of `width` slots, slot `k` of
/// node `i` given by `slot(i, k)` (`None` when empty) as its box, child and
/// count.
fn wide_stats(
    len: usize,
    bytes: usize,
    width: usize,
    slot: impl Fn(usize, usize) -> Option<(([f32; 3], [f32; 3]), u32, u32)>,
) -> BvhStats {
    let area = |(lo, hi): ([f32; 3], [f32; 3])| half_area(lo, hi);
    let mut s = BvhStats {
        nodes: len as u64,
        bytes: bytes as u64,
        ..BvhStats::default()
    };
    if len == 0 {
        return s;
    }
    let root_box = (0..width).filter_map(|k| slot(0, k)).map(|x| x.0).fold(
        ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
        |(lo, hi), (l, h)| {
            (
                std::array::from_fn(|a| lo[a].min(l[a])),
                std::array::from_fn(|a| hi[a].max(h[a])),
            )
        },
    );
    let root_area = area(root_box);
    s.sah_cost = 1.0;
    // (node, depth) still to visit; children come after their parent.
    let mut stack = vec![(0usize, 0u32)];
    while let Some((i, depth)) = stack.pop() {
        if i >= len {
            continue;
        }
        for (bounds, child, count) in (0..width).filter_map(|k| slot(i, k)) {
            let w = if root_area > 0.0 {
                area(bounds) / root_area
            } else {
                1.0
            };
            if count > 0 {
                s.sah_cost += w * count as f64;
                s.leaves += 1;
                s.max_leaf = s.max_leaf.max(count);
                s.max_depth = s.max_depth.max(depth + 1);
            } else if (child as usize) > i && stack.len() < len {
                s.sah_cost += w;
                stack.push((child as usize, depth + 1));
            }
        }
    }
    s
}
