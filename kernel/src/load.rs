//! Opening a blob file: memory-map it, then let [`formats::Blob::parse`]
//! validate every byte once.
//!
//! The mapping is the only `unsafe` in the kernel. Afterwards the blob's
//! typed views point straight into the mapped pages: triangles, texels and
//! BVH nodes are never copied.
//!
//! Every failure is a [`LoadError`] whose message names the file, e.g.
//! `scene.bin: not a kiln blob (bad magic); ...`; none of them panics.

use formats::{Blob, BlobError, Header, MAGIC};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Why a blob file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be opened, inspected or mapped.
    #[error("{}: cannot read the blob: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The path names a directory or another non-file.
    #[error("{}: not a regular file", path.display())]
    NotAFile { path: PathBuf },
    /// The file starts like a blob but ends inside the header.
    #[error("{}: truncated kiln blob ({len} bytes, shorter than its {header}-byte header): recompile with scenec", path.display())]
    Truncated {
        path: PathBuf,
        len: u64,
        header: usize,
    },
    /// The bytes are not a valid blob (bad magic, version, checksum, index...).
    #[error("{}: {source}", path.display())]
    Blob { path: PathBuf, source: BlobError },
}

impl LoadError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            LoadError::Io { path, .. }
            | LoadError::NotAFile { path }
            | LoadError::Truncated { path, .. }
            | LoadError::Blob { path, .. } => path,
        }
    }
}

/// A blob file mapped into memory, not yet validated.
///
/// [`BlobFile::parse`] validates it and borrows the typed [`Blob`] views from
/// the mapping, so the `BlobFile` must outlive the `Blob`.
#[derive(Debug)]
pub struct BlobFile {
    path: PathBuf,
    map: Option<memmap2::Mmap>,
}

/// Opens and maps `path`. Fails if the file cannot be read; the contents are
/// checked by [`BlobFile::parse`].
pub fn open(path: &Path) -> Result<BlobFile, LoadError> {
    let io = |source| LoadError::Io {
        path: path.to_owned(),
        source,
    };
    let file = File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(LoadError::NotAFile {
            path: path.to_owned(),
        });
    }
    let map = if meta.len() == 0 {
        None
    } else {
        // Safety: the map is read-only and private, and nothing in this
        // process writes the file. The remaining hazard is another process
        // truncating or rewriting the file while it is mapped (SIGBUS or
        // changed bytes after validation). scenec writes blobs to a temporary
        // file and renames it into place, so a blob being rendered is never
        // modified in place; we accept that contract as memmap2 users do.
        Some(unsafe { memmap2::Mmap::map(&file) }.map_err(io)?)
    };
    Ok(BlobFile {
        path: path.to_owned(),
        map,
    })
}

impl BlobFile {
    /// The path the file was opened from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The mapped bytes (page-aligned, so every Pod section can be cast in place).
    pub fn bytes(&self) -> &[u8] {
        self.map.as_deref().unwrap_or(&[])
    }

    /// Validates the blob and returns its typed views.
    pub fn parse(&self) -> Result<Blob<'_>, LoadError> {
        parse_bytes(&self.path, self.bytes())
    }

    /// [`formats::Blob::parse_trusted`]: for a blob of the kernel's own
    /// compile cache that it validated in full when it wrote it.
    pub fn parse_trusted(&self) -> Result<Blob<'_>, LoadError> {
        Blob::parse_trusted(self.bytes()).map_err(|source| LoadError::Blob {
            path: self.path.clone(),
            source,
        })
    }
}

/// Validates `bytes` as a blob read from `path` (used for buffers that are
/// not mapped, e.g. [`formats::AlignedBuf`] in tests).
pub fn parse_bytes<'a>(path: &Path, bytes: &'a [u8]) -> Result<Blob<'a>, LoadError> {
    let header = std::mem::size_of::<Header>();
    let starts_like_blob =
        !bytes.is_empty() && MAGIC.starts_with(&bytes[..bytes.len().min(MAGIC.len())]);
    if bytes.len() < header && starts_like_blob {
        return Err(LoadError::Truncated {
            path: path.to_owned(),
            len: bytes.len() as u64,
            header,
        });
    }
    Blob::parse(bytes).map_err(|source| LoadError::Blob {
        path: path.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;
    use std::io::Write;

    fn write_tmp(bytes: &[u8]) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(bytes).unwrap();
        f.flush().unwrap();
        f
    }

    fn load_err(bytes: &[u8]) -> String {
        let f = write_tmp(bytes);
        let file = open(f.path()).unwrap();
        let err = file.parse().unwrap_err();
        assert_eq!(err.path(), f.path());
        err.to_string()
    }

    #[test]
    fn opens_a_valid_blob() {
        let bytes = testutil::quad_with_point_light().finish();
        let f = write_tmp(&bytes);
        let file = open(f.path()).unwrap();
        let blob = file.parse().unwrap();
        assert_eq!(blob.triangles.len(), 2);
    }

    #[test]
    fn missing_file_is_a_clear_error() {
        let err = open(Path::new("/nonexistent/scene.bin")).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.starts_with("/nonexistent/scene.bin: cannot read the blob"),
            "{msg}"
        );
    }

    #[test]
    fn directory_is_not_a_blob() {
        let dir = tempfile::tempdir().unwrap();
        let err = open(dir.path()).unwrap_err();
        assert!(matches!(err, LoadError::NotAFile { .. }), "{err}");
    }

    #[test]
    fn empty_and_foreign_files_are_not_blobs() {
        assert!(load_err(b"").contains("not a kiln blob"));
        assert!(load_err(b"\x89PNG\r\n\x1a\n and more bytes").contains("not a kiln blob"));
    }

    #[test]
    fn truncated_blob_is_a_clear_error() {
        let bytes = testutil::quad_with_point_light().finish();
        let short = load_err(&bytes[..20]);
        assert!(short.contains("truncated kiln blob"), "{short}");
        let cut = load_err(&bytes[..bytes.len() - 64]);
        assert!(cut.contains("truncated"), "{cut}");
    }

    #[test]
    fn wrong_version_says_recompile() {
        let mut bytes = testutil::quad_with_point_light().finish();
        bytes[8..12].copy_from_slice(&(formats::VERSION + 1).to_le_bytes());
        let msg = load_err(&bytes);
        assert!(msg.contains("recompile with scenec"), "{msg}");
    }

    #[test]
    fn corrupt_section_fails_its_checksum() {
        let mut bytes = testutil::quad_with_point_light().finish();
        let at = {
            let buf = formats::AlignedBuf::new(&bytes);
            let parsed = Blob::parse(buf.as_bytes()).unwrap();
            parsed.sections.iter().find(|s| s.len > 0).unwrap().offset as usize
        };
        bytes[at] ^= 0xff;
        let msg = load_err(&bytes);
        assert!(msg.contains("checksum"), "{msg}");
    }
}
