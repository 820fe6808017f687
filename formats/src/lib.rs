//! The kiln blob: the one thing `scenec` and `kernel` share.
//!
//! A blob is a little-endian file made of
//! - a fixed [`Header`] (magic, format version, endianness marker, feature
//!   set, blake3 hash of every compiler input, section count),
//! - a table of [`SectionEntry`] records, one per section,
//! - the sections themselves, each starting on a 64-byte boundary and carrying
//!   its own blake3 checksum in the table.
//!
//! Large arrays (triangles, shading attributes, per-triangle info, BVH nodes,
//! emitter CDFs, texels) are `#[repr(C)]` Pod records ([`layout`]) that the
//! kernel uses in place from a memory map. The small [`manifest`] (camera,
//! renderer, materials, lights, texture descriptors) is serde + bincode 1.3.3,
//! kept behind the single pair [`encode_manifest`] / [`decode_manifest`] so the
//! serialiser can be swapped.
//!
//! [`Blob::parse`] is the only way to read a blob. It checks everything once
//! (magic, version, sizes, alignment, checksums, every index, with checked
//! arithmetic); afterwards the typed views it hands out can be indexed
//! without further checks. A crafted or truncated blob yields a
//! [`BlobError`], never a panic.
//!
//! This crate knows nothing of files, XML, OBJ, images or rendering.

pub mod blob;
pub mod features;
pub mod layout;
pub mod manifest;
pub mod write;

pub use blob::{AlignedBuf, Blob, BlobError};
pub use features::FeatureSet;
pub use layout::*;
pub use manifest::*;
pub use write::BlobWriter;

/// blake3 of a section's bytes (multi-threaded for large sections).
pub fn checksum(bytes: &[u8]) -> [u8; 32] {
    if bytes.len() >= 1 << 20 {
        *blake3::Hasher::new()
            .update_rayon(bytes)
            .finalize()
            .as_bytes()
    } else {
        *blake3::hash(bytes).as_bytes()
    }
}

/// Upper bound on the manifest's encoded size, so that a crafted length
/// prefix cannot make the decoder allocate without bound.
pub const MANIFEST_LIMIT: u64 = 1 << 30;

fn bincode_options() -> impl bincode::Options {
    use bincode::Options;
    bincode::DefaultOptions::new()
        .with_limit(MANIFEST_LIMIT)
        .with_little_endian()
        .with_varint_encoding()
        .reject_trailing_bytes()
}

/// Encodes the manifest (the only place that names the serialiser).
pub fn encode_manifest(manifest: &Manifest) -> Vec<u8> {
    use bincode::Options;
    bincode_options()
        .serialize(manifest)
        .expect("manifest serialisation cannot fail: all types are plain data")
}

/// Decodes the manifest (the only place that names the deserialiser).
pub fn decode_manifest(bytes: &[u8]) -> Result<Manifest, BlobError> {
    use bincode::Options;
    bincode_options()
        .deserialize(bytes)
        .map_err(|e| BlobError::Manifest(e.to_string()))
}
