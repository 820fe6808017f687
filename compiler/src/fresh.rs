//! Compile once: the content hash of a scene's inputs, and the check that
//! a blob on disk is up to date with them.
//!
//! The hash covers the compiler version and build (a hash of its
//! sources, [`crate::SOURCE_HASH`]), the XML bytes, and the path
//! (relative to the scene's folder) and blake3 hash of every file the
//! scene read. A blob's manifest lists those files with their size and
//! modification time as they were when read ([`formats::InputFile`]), so
//! that [`check`] needs no parse of the XML: if the XML bytes are the same,
//! the scene reads the same files; a file whose stat is unchanged keeps its
//! recorded hash (as `make` and ccache's direct mode trust a stat), any
//! other is hashed again. The blob is up to date when the hash equals the
//! one in its header.

use crate::assets::stat;
use formats::{Blob, InputFile};
use std::path::Path;

/// The content hash of a scene: compiler version and build, options
/// ([`crate::Options::key`]), XML bytes, and every input file's path and
/// hash (in the given order, sorted by the caller).
pub fn content_hash(xml: &[u8], inputs: &[InputFile], options: &str) -> [u8; 32] {
    hash_for(crate::SOURCE_HASH, xml, inputs, options)
}

/// [`content_hash`] as a compiler built from sources with hash `build`
/// computes it.
fn hash_for(build: &str, xml: &[u8], inputs: &[InputFile], options: &str) -> [u8; 32] {
    let mut hasher = blake3::Hasher::new();
    hasher.update(b"kiln scenec ");
    hasher.update(crate::VERSION.as_bytes());
    hasher.update(b" ");
    hasher.update(build.as_bytes());
    hasher.update(&(options.len() as u64).to_le_bytes());
    hasher.update(options.as_bytes());
    hasher.update(&(xml.len() as u64).to_le_bytes());
    hasher.update(xml);
    for f in inputs {
        hasher.update(f.path.as_bytes());
        hasher.update(&f.hash);
    }
    *hasher.finalize().as_bytes()
}

/// Whether a blob needs compiling again.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Freshness {
    /// Its hash matches the inputs as they are now; `inputs` files besides
    /// the XML were checked, `rehashed` of them read again (stat changed).
    UpToDate { inputs: usize, rehashed: usize },
    /// It must be compiled: why.
    Stale(String),
}

/// Checks the blob at `blob_path` against the scene at `scene`, the files
/// it read and the options it would be compiled with now. Anything
/// unreadable (no blob, another format version, a missing input) is
/// [`Freshness::Stale`], never an error: compiling again is always correct.
pub fn check(scene: &Path, blob_path: &Path, options: &crate::Options) -> Freshness {
    let stale = |why: String| Freshness::Stale(why);
    let xml = match std::fs::read(scene) {
        Ok(x) => x,
        Err(e) => return stale(format!("cannot read the scene: {e}")),
    };
    let mut file = match std::fs::File::open(blob_path) {
        Ok(f) => f,
        Err(_) => return stale("no compiled blob yet".into()),
    };
    let (header, manifest) = match Blob::read_manifest(&mut file) {
        Ok(x) => x,
        Err(e) => return stale(format!("the blob cannot be reused: {e}")),
    };
    let base = scene.parent().filter(|p| !p.as_os_str().is_empty());
    let base = base.unwrap_or(Path::new("."));
    let base = std::fs::canonicalize(base).unwrap_or_else(|_| base.to_path_buf());
    let mut inputs = manifest.inputs.clone();
    let mut rehashed = 0;
    for f in &mut inputs {
        let path = base.join(&f.path);
        match stat(&path) {
            Ok((size, mtime)) if (size, mtime) == (f.size, f.mtime_ns) => {}
            Ok(_) => {
                let Ok(bytes) = std::fs::read(&path) else {
                    return stale(format!("cannot read `{}`", path.display()));
                };
                f.hash = crate::formats_checksum(&bytes);
                rehashed += 1;
            }
            Err(_) => return stale(format!("`{}` is gone", path.display())),
        }
    }
    if content_hash(&xml, &inputs, &options.key()) == header.content_hash {
        Freshness::UpToDate {
            inputs: inputs.len(),
            rehashed,
        }
    } else {
        stale("the scene, a file it reads, the options or the compiler build changed".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Another build of the same version gives another hash, so its blobs
    /// are compiled again; the same build, the same hash.
    #[test]
    fn the_build_is_part_of_the_hash() {
        let xml = b"<scene/>";
        let here = content_hash(xml, &[], "bvh");
        assert_eq!(here, hash_for(crate::SOURCE_HASH, xml, &[], "bvh"));
        assert_ne!(here, hash_for("0123456789abcdef", xml, &[], "bvh"));
        assert_eq!(crate::SOURCE_HASH.len(), 16);
        assert!(crate::SOURCE_HASH.bytes().all(|b| b.is_ascii_hexdigit()));
    }
}
