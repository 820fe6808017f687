//! Asset loading: OBJ meshes ([`obj`]) and texture images ([`image`]), read
//! once per file and cached ([`AssetCache`]).
//!
//! This is the `assets` stage of the compiler (DESIGN.md). It knows files,
//! OBJ and image decoding, and nothing of the scene: the caller resolves a
//! scene's `filename` attribute to a path (relative to the XML file's folder)
//! and maps the scene's texture cache key (file name and filter type) onto
//! [`AssetCache::texture`], which keys by canonical path and [`Usage`].
//!
//! Every file the cache reads is hashed (blake3 of its bytes) so the blob's
//! content hash can cover the scene's inputs: [`AssetCache::input_hashes`].
//!
//! Errors are [`AssetError`]s: plain data carrying the path as the caller gave
//! it and a human message, rendered at the edge like every compiler error.
//! Loading never panics on any file content.

pub mod image;
pub mod obj;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

pub use self::image::{load_texture, srgb_to_linear, TextureImage, Usage, MAX_TEXTURE_SIZE};
pub use self::obj::{load_obj, triangle_count, ObjMesh, ObjTri};

/// Why an asset could not be loaded. Each variant carries the path as the
/// caller spelt it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AssetError {
    /// The file could not be opened or read (`message` is the OS's reason).
    Io { path: PathBuf, message: String },
    /// The OBJ file is malformed (`message` names the line and face).
    Obj { path: PathBuf, message: String },
    /// The image is corrupt, in an unsupported format, or unusable.
    Image { path: PathBuf, message: String },
    /// The image is larger than [`MAX_TEXTURE_SIZE`] in either dimension.
    TooLarge {
        path: PathBuf,
        width: u32,
        height: u32,
    },
}

impl AssetError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            AssetError::Io { path, .. }
            | AssetError::Obj { path, .. }
            | AssetError::Image { path, .. }
            | AssetError::TooLarge { path, .. } => path,
        }
    }

    pub(crate) fn io(path: &Path, err: &std::io::Error) -> Self {
        AssetError::Io {
            path: path.to_path_buf(),
            message: io_message(err),
        }
    }

    pub(crate) fn obj(path: &Path, message: impl Into<String>) -> Self {
        AssetError::Obj {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn image(path: &Path, message: impl Into<String>) -> Self {
        AssetError::Image {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl fmt::Display for AssetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AssetError::Io { path, message } => {
                write!(f, "cannot open `{}`: {message}", path.display())
            }
            AssetError::Obj { path, message } => {
                write!(f, "OBJ file `{}`: {message}", path.display())
            }
            AssetError::Image { path, message } => {
                write!(f, "image `{}`: {message}", path.display())
            }
            AssetError::TooLarge {
                path,
                width,
                height,
            } => write!(
                f,
                "image `{}` is {width} x {height}, larger than the \
                 {MAX_TEXTURE_SIZE} x {MAX_TEXTURE_SIZE} limit",
                path.display()
            ),
        }
    }
}

impl std::error::Error for AssetError {}

/// An I/O error as a sentence, without the "(os error 2)" suffix.
fn io_message(err: &std::io::Error) -> String {
    let text = err.to_string();
    match text.find(" (os error ") {
        Some(at) if text.ends_with(')') => text[..at].to_string(),
        _ => text,
    }
}

/// Reads a whole file, with an [`AssetError::Io`] naming it on failure.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, AssetError> {
    std::fs::read(path).map_err(|e| AssetError::io(path, &e))
}

/// What the cache remembers of a file it read: its hash, and its size and
/// modification time taken before reading (so a change after the stat
/// shows as a stale stat and the file is hashed again).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputRecord {
    pub hash: [u8; 32],
    pub size: u64,
    pub mtime_ns: u64,
}

/// A file's size and modification time in ns since the epoch (0 if the
/// platform gives none).
pub fn stat(path: &Path) -> std::io::Result<(u64, u64)> {
    let m = std::fs::metadata(path)?;
    let mtime = m
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos() as u64);
    Ok((m.len(), mtime))
}

/// A cache slot: filled once, by whichever thread asks first.
type Slot<T> = Arc<OnceLock<Result<Arc<T>, AssetError>>>;

/// Loads each OBJ file once per canonical path and each texture once per
/// (canonical path, [`Usage`]), handing out shared [`Arc`]s, and remembers the
/// blake3 hash of every file it read.
///
/// The cache is `Sync`: assets may be requested from several threads at
/// once; concurrent requests for the same asset wait for one load. Failures
/// are cached too, so a broken file is read and reported once per key.
#[derive(Debug, Default)]
pub struct AssetCache {
    objs: Mutex<HashMap<PathBuf, Slot<ObjMesh>>>,
    textures: Mutex<HashMap<(PathBuf, Usage), Slot<TextureImage>>>,
    hashes: Mutex<BTreeMap<PathBuf, InputRecord>>,
    decodes: AtomicUsize,
}

/// Locks a mutex, ignoring poisoning: the maps stay consistent because a
/// slot is inserted whole and filled through its `OnceLock`.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl AssetCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The OBJ mesh at `path`, loaded on first use.
    pub fn obj(&self, path: &Path) -> Result<Arc<ObjMesh>, AssetError> {
        let key = canonical(path)?;
        let slot = Arc::clone(lock(&self.objs).entry(key.clone()).or_default());
        slot.get_or_init(|| {
            self.read_with(path, key, |bytes| obj::parse_obj(bytes, path))?
                .map(Arc::new)
        })
        .clone()
    }

    /// The texture at `path` decoded for `usage`, loaded on first use.
    pub fn texture(&self, path: &Path, usage: Usage) -> Result<Arc<TextureImage>, AssetError> {
        let key = canonical(path)?;
        let slot = Arc::clone(
            lock(&self.textures)
                .entry((key.clone(), usage))
                .or_default(),
        );
        slot.get_or_init(|| {
            self.read_with(path, key, |bytes| image::decode_texture(bytes, path, usage))?
                .map(Arc::new)
        })
        .clone()
    }

    /// The blake3 hash of every file read so far, keyed by canonical path and
    /// sorted by it. A file used in several ways appears once.
    pub fn input_hashes(&self) -> Vec<(PathBuf, [u8; 32])> {
        lock(&self.hashes)
            .iter()
            .map(|(p, r)| (p.clone(), r.hash))
            .collect()
    }

    /// Every file read so far with its record, sorted by canonical path.
    pub fn inputs(&self) -> Vec<(PathBuf, InputRecord)> {
        lock(&self.hashes)
            .iter()
            .map(|(p, r)| (p.clone(), *r))
            .collect()
    }

    /// How many files the cache has read and decoded (for tests and stats).
    pub fn decode_count(&self) -> usize {
        self.decodes.load(Ordering::Relaxed)
    }

    /// Reads the file at `path` (recorded under `key`: its stat, taken
    /// first, and its hash) and returns what `decode` makes of its bytes;
    /// the hash is computed on one core while `decode` runs on the other.
    fn read_with<T: Send>(
        &self,
        path: &Path,
        key: PathBuf,
        decode: impl FnOnce(&[u8]) -> T + Send,
    ) -> Result<T, AssetError> {
        let (size, mtime_ns) = stat(path).map_err(|e| AssetError::io(path, &e))?;
        let bytes = read_file(path)?;
        self.decodes.fetch_add(1, Ordering::Relaxed);
        let (hash, decoded) = rayon::join(|| crate::formats_checksum(&bytes), || decode(&bytes));
        lock(&self.hashes).insert(
            key,
            InputRecord {
                hash,
                size,
                mtime_ns,
            },
        );
        Ok(decoded)
    }
}

/// The cache key of a file: its canonical path (which also checks it exists).
fn canonical(path: &Path) -> Result<PathBuf, AssetError> {
    std::fs::canonicalize(path).map_err(|e| AssetError::io(path, &e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn io_errors_read_well() {
        let err = read_file(Path::new("tex/does-not-exist.png")).unwrap_err();
        assert_eq!(
            err.to_string(),
            "cannot open `tex/does-not-exist.png`: No such file or directory"
        );
        assert_eq!(err.path(), Path::new("tex/does-not-exist.png"));
        let big = AssetError::TooLarge {
            path: "x.png".into(),
            width: 20000,
            height: 100,
        };
        assert_eq!(
            big.to_string(),
            "image `x.png` is 20000 x 100, larger than the 16384 x 16384 limit"
        );
    }

    #[test]
    fn cache_loads_once_and_hashes_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let obj_path = dir.path().join("quad.obj");
        let obj_text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        std::fs::write(&obj_path, obj_text).unwrap();
        let png_path = dir.path().join("t.png");
        ::image::RgbaImage::from_pixel(2, 2, ::image::Rgba([128, 0, 255, 255]))
            .save(&png_path)
            .unwrap();

        let cache = AssetCache::new();
        let a = cache.obj(&obj_path).unwrap();
        // Another spelling of the same file hits the cache.
        let b = cache.obj(&dir.path().join(".").join("quad.obj")).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(triangle_count(&a), 2);

        let t1 = cache.texture(&png_path, Usage::Albedo).unwrap();
        let t2 = cache.texture(&png_path, Usage::Albedo).unwrap();
        assert!(Arc::ptr_eq(&t1, &t2));
        let t3 = cache.texture(&png_path, Usage::Data).unwrap();
        assert!(!Arc::ptr_eq(&t1, &t3));
        assert!((t1.texels[0][0] - srgb_to_linear(128)).abs() < 1e-7);
        assert!((t3.texels[0][0] - 128.0 / 255.0).abs() < 1e-7);
        assert_eq!(cache.decode_count(), 3);

        let hashes = cache.input_hashes();
        assert_eq!(hashes.len(), 2);
        assert!(hashes.windows(2).all(|w| w[0].0 < w[1].0));
        let obj_hash = hashes
            .iter()
            .find(|(p, _)| p.ends_with("quad.obj"))
            .map(|(_, h)| *h)
            .unwrap();
        assert_eq!(obj_hash, *blake3::hash(obj_text.as_bytes()).as_bytes());

        // Failures are reported with the caller's spelling of the path, and
        // a broken file is read once.
        let missing = cache.obj(Path::new("no/such.obj")).unwrap_err();
        assert!(matches!(missing, AssetError::Io { .. }), "{missing}");
        let bad = dir.path().join("bad.obj");
        std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
        let e1 = cache.obj(&bad).unwrap_err();
        let e2 = cache.obj(&bad).unwrap_err();
        assert_eq!(e1, e2);
        assert_eq!(cache.decode_count(), 4);
    }

    #[test]
    fn cache_is_shared_across_threads() {
        let dir = tempfile::tempdir().unwrap();
        let obj_path = dir.path().join("tri.obj");
        std::fs::write(&obj_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let cache = AssetCache::new();
        let meshes: Vec<Arc<ObjMesh>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4).map(|_| s.spawn(|| cache.obj(&obj_path))).collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap().unwrap())
                .collect()
        });
        assert!(meshes.windows(2).all(|w| Arc::ptr_eq(&w[0], &w[1])));
        assert_eq!(cache.decode_count(), 1);
    }
}
