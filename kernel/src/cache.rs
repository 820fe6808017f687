//! `kernel scene.xml`: rendering a scene file through a compile cache.
//!
//! This module belongs to the `kernel` binary, not the library: the library
//! never sees XML. The binary hands an XML scene to `scenec`'s library and
//! keeps the blob in a cache directory (`$KILN_CACHE_DIR`, else
//! `$XDG_CACHE_HOME/kiln`, else `$HOME/.cache/kiln`), one entry per scene
//! path (`<blake3 of the canonical path>.bin`). A later render of the same
//! scene reuses the entry when [`scenec::fresh::check`] finds it up to date
//! (the content hash of the XML, every file it reads and the compiler),
//! which needs only the XML, the blob's header and manifest and a `stat`
//! of each input.
//!
//! Trust: after the kernel has validated an entry in full, it writes a
//! stamp beside it (`.bin.ok`: the entry's size, modification time and
//! content hash). While the stamp matches the file, the entry is opened
//! with [`formats::Blob::parse_trusted`] (every structure and index
//! checked, checksums and vertex finiteness not re-read), so the second
//! render of a million-triangle scene starts in milliseconds. Any other
//! change to the file makes it fully validated again.
//!
//! Writes are atomic (a temporary file in the cache directory, then a
//! rename): two processes compiling the same scene at once both succeed,
//! and the entry is one of their two complete, valid blobs.

use formats::AlignedBuf;
use kernel::load::BlobFile;
use std::path::{Path, PathBuf};

/// Where a render's blob comes from.
pub enum Prepared {
    /// A cache entry (or a blob file), mapped (`trusted`: opened with
    /// `parse_trusted`).
    Cached { file: BlobFile, trusted: bool },
    /// Compiled in memory (`--no-cache`, or the cache cannot be written).
    InMemory { buf: AlignedBuf },
}

/// Why an XML scene cannot be prepared.
pub enum PrepareError {
    /// The scene has errors (already printed): exit 1.
    Compile,
    /// Anything else: message, exit 1.
    Other(String),
}

/// The cache directory.
pub fn cache_dir() -> Option<PathBuf> {
    let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    if let Some(d) = env("KILN_CACHE_DIR") {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = env("XDG_CACHE_HOME") {
        return Some(PathBuf::from(d).join("kiln"));
    }
    env("HOME").map(|h| PathBuf::from(h).join(".cache").join("kiln"))
}

/// The cache entry of the scene at `xml`.
fn entry(dir: &Path, xml: &Path) -> PathBuf {
    let canonical = std::fs::canonicalize(xml).unwrap_or_else(|_| xml.to_path_buf());
    let key = blake3::hash(canonical.to_string_lossy().as_bytes()).to_hex();
    dir.join(format!("{}.bin", &key[..32]))
}

fn stamp_path(entry: &Path) -> PathBuf {
    let mut s = entry.as_os_str().to_owned();
    s.push(".ok");
    PathBuf::from(s)
}

/// The stamp of a validated entry: size, mtime (ns) and content hash.
fn stamp_of(entry: &Path, content_hash: &[u8; 32]) -> Option<String> {
    let m = std::fs::metadata(entry).ok()?;
    let mtime = m
        .modified()
        .ok()?
        .duration_since(std::time::UNIX_EPOCH)
        .ok()?
        .as_nanos();
    let hash: String = content_hash.iter().map(|b| format!("{b:02x}")).collect();
    Some(format!("{} {mtime} {hash}\n", m.len()))
}

fn write_stamp(entry: &Path, content_hash: &[u8; 32]) {
    if let Some(s) = stamp_of(entry, content_hash) {
        // Best effort: without a stamp the next render validates in full.
        let _ = scenec::write_atomic(&stamp_path(entry), s.as_bytes());
    }
}

/// Compiles `xml`, printing its diagnostics.
fn compile(xml: &Path, color: bool) -> Result<scenec::Output, PrepareError> {
    let c = scenec::compile(xml);
    eprint!("{}", c.render_diagnostics(color));
    c.output.ok_or(PrepareError::Compile)
}

/// Prepares the blob of the scene `xml`: from the cache when it is up to
/// date (unless `force`), else compiled (into the cache unless `no_cache`).
/// Also says what it did.
pub fn prepare(
    xml: &Path,
    no_cache: bool,
    force: bool,
    color: bool,
) -> Result<(Prepared, String), PrepareError> {
    let dir = if no_cache { None } else { cache_dir() };
    let Some(dir) = dir else {
        let out = compile(xml, color)?;
        let why = if no_cache {
            "compiled in memory (--no-cache)"
        } else {
            "compiled in memory (no cache directory: set KILN_CACHE_DIR or HOME)"
        };
        return Ok((
            Prepared::InMemory {
                buf: AlignedBuf::new(&out.blob),
            },
            why.into(),
        ));
    };
    let entry = entry(&dir, xml);
    if !force {
        if let scenec::fresh::Freshness::UpToDate { inputs, .. } =
            scenec::fresh::check(xml, &entry, &scenec::Options::default())
        {
            // The stamp must describe the file that is mapped: the same
            // stat before and after opening (no rename in between).
            let before = std::fs::metadata(&entry)
                .ok()
                .map(|m| (m.len(), m.modified().ok()));
            if let Ok(file) = kernel::load::open(&entry) {
                let after = std::fs::metadata(&entry)
                    .ok()
                    .map(|m| (m.len(), m.modified().ok()));
                let hash = file
                    .bytes()
                    .get(..std::mem::size_of::<formats::Header>())
                    .map(bytemuck::pod_read_unaligned::<formats::Header>)
                    .map(|h| h.content_hash);
                let stamp = std::fs::read_to_string(stamp_path(&entry)).ok();
                let trusted = before.is_some()
                    && before == after
                    && hash.is_some_and(|h| stamp.is_some() && stamp == stamp_of(&entry, &h));
                let what = format!(
                    "up to date in the cache ({} input file{})",
                    inputs,
                    if inputs == 1 { "" } else { "s" }
                );
                return Ok((Prepared::Cached { file, trusted }, what));
            }
        }
    }
    let out = compile(xml, color)?;
    if let Err(e) =
        std::fs::create_dir_all(&dir).and_then(|_| scenec::write_atomic(&entry, &out.blob))
    {
        eprintln!(
            "warning: cannot write the compile cache `{}` ({e}); rendering from memory",
            dir.display()
        );
        return Ok((
            Prepared::InMemory {
                buf: AlignedBuf::new(&out.blob),
            },
            "compiled in memory".into(),
        ));
    }
    let file = kernel::load::open(&entry).map_err(|e| PrepareError::Other(e.to_string()))?;
    Ok((
        Prepared::Cached {
            file,
            trusted: false,
        },
        format!("compiled into the cache `{}`", entry.display()),
    ))
}

/// Marks a cache entry validated in full (the caller parsed it with
/// `parse`), so the next render may trust it.
pub fn validated(file: &BlobFile, content_hash: &[u8; 32]) {
    write_stamp(file.path(), content_hash);
}
