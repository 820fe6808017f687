//! Assembling a blob in memory.

use crate::layout::*;
use crate::{encode_manifest, FeatureSet, Manifest};
use std::borrow::Cow;

/// Collects sections (borrowed, not copied), then lays them out with the
/// header and table.
#[derive(Default)]
pub struct BlobWriter<'a> {
    sections: Vec<(SectionKind, Cow<'a, [u8]>)>,
}

impl<'a> BlobWriter<'a> {
    pub fn new() -> BlobWriter<'a> {
        BlobWriter::default()
    }

    /// Adds a section of Pod records.
    pub fn pod<T: bytemuck::Pod>(&mut self, kind: SectionKind, records: &'a [T]) -> &mut Self {
        debug_assert_eq!(kind.elem_size() as usize, std::mem::size_of::<T>());
        self.sections
            .push((kind, Cow::Borrowed(bytemuck::cast_slice(records))));
        self
    }

    /// Adds the manifest section.
    pub fn manifest(&mut self, manifest: &Manifest) -> &mut Self {
        self.sections
            .push((SectionKind::Manifest, Cow::Owned(encode_manifest(manifest))));
        self
    }

    /// Lays out header, table and 64-byte aligned sections.
    pub fn finish(&self, features: FeatureSet, content_hash: [u8; 32]) -> Vec<u8> {
        let header_len = std::mem::size_of::<Header>() as u64;
        let table_len = (self.sections.len() * std::mem::size_of::<SectionEntry>()) as u64;
        let mut offset = align_up(header_len + table_len);
        let mut entries = Vec::with_capacity(self.sections.len());
        for (kind, bytes) in &self.sections {
            entries.push(SectionEntry {
                kind: *kind as u32,
                elem_size: kind.elem_size(),
                offset,
                len: bytes.len() as u64,
                _reserved: 0,
                checksum: crate::checksum(bytes),
            });
            offset = align_up(offset + bytes.len() as u64);
        }
        let header = Header {
            magic: MAGIC,
            version: VERSION,
            endian: ENDIAN_MARKER.to_le(),
            features: features.0,
            file_len: offset,
            content_hash,
            section_count: self.sections.len() as u32,
            _reserved0: 0,
            header_checksum: [0; 32],
            _reserved: [0; 3],
        };
        let mut out = Vec::with_capacity(offset as usize);
        out.extend_from_slice(bytemuck::bytes_of(&header));
        for e in &entries {
            out.extend_from_slice(bytemuck::bytes_of(e));
        }
        let sum = crate::blob::header_checksum(&out);
        out[HEADER_CHECKSUM_AT..HEADER_CHECKSUM_AT + 32].copy_from_slice(&sum);
        for (e, (_, bytes)) in entries.iter().zip(&self.sections) {
            out.resize(e.offset as usize, 0);
            out.extend_from_slice(bytes);
        }
        out.resize(offset as usize, 0);
        out
    }
}

fn align_up(x: u64) -> u64 {
    x.div_ceil(SECTION_ALIGN) * SECTION_ALIGN
}
