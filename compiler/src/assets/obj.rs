//! Wavefront OBJ meshes, loaded with `tobj` (SEMANTICS.md §4).
//!
//! Faces are triangulated (`tobj` fans quads and polygons), normals and
//! texture coordinates keep their own indices, and `.mtl` materials are
//! ignored: no material library is ever opened. All models of the file are
//! flattened into one [`ObjMesh`], in file order.
//!
//! Before `tobj` sees the text, one pass over it checks every face index the
//! way `tobj` will read it: an index of 0, one past the end of its array, or
//! a relative one pointing before the start is an error naming the line and
//! face (`tobj` would only say "out of bounds", and on crafted indices its
//! arithmetic overflows and can panic). The same pass records which faces
//! have texture coordinates and normals: `tobj` invents indices for a face
//! without them when others have them, here such a face gets `None`. A face
//! where only some vertices have them is an error, as for inline geometry.
//! Points and lines are skipped. After `tobj`, every index of the result is
//! checked against its array and every value for finiteness, so an
//! [`ObjMesh`] can be indexed without checks. The file must be UTF-8 (as
//! `tobj` requires); a byte-order mark is skipped.

use std::io::Cursor;
use std::path::Path;

use super::{read_file, AssetError};

/// One triangle of an OBJ mesh: indices into [`ObjMesh`]'s arrays. `n` and
/// `t` are `None` when the face has no normals (flat shading) or no texture
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjTri {
    pub p: [u32; 3],
    pub n: Option<[u32; 3]>,
    pub t: Option<[u32; 3]>,
}

/// The triangles of an OBJ file, with separate position, normal and texture
/// coordinate arrays. Every index of `faces` is valid for its array.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub texcoords: Vec<[f32; 2]>,
    pub faces: Vec<ObjTri>,
}

/// The number of triangles of a mesh.
pub fn triangle_count(mesh: &ObjMesh) -> usize {
    mesh.faces.len()
}

/// Loads the OBJ file at `path`.
pub fn load_obj(path: &Path) -> Result<ObjMesh, AssetError> {
    let bytes = read_file(path)?;
    parse_obj(&bytes, path)
}

/// Parses OBJ text already read from `path` (the path is only used in
/// messages).
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<ObjMesh, AssetError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = line_of_offset(bytes, e.valid_up_to());
        AssetError::obj(
            path,
            format!("line {line}: the file is not valid UTF-8 text"),
        )
    })?;
    // A byte-order mark would otherwise hide the first line's keyword.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // The index check and tobj run side by side. tobj can panic on indices
    // the check rejects, so it runs under `catch_unwind`, silenced; the
    // check's located message is the one reported.
    let (scan, parsed) = rayon::join(
        || scan_faces(text, path),
        || {
            quiet_catch_unwind(|| {
                let mut reader = Cursor::new(text.as_bytes());
                // The material loader is never asked to open anything:
                // materials are ignored, so a missing .mtl is not an error.
                tobj::load_obj_buf(&mut reader, &options, |_| {
                    Ok((Vec::new(), Default::default()))
                })
            })
        },
    );
    let scan = scan?;
    let (models, _materials) = match parsed {
        Ok(r) => r.map_err(|e| AssetError::obj(path, describe_tobj_error(text, e)))?,
        Err(_) => return Err(AssetError::obj(path, "the OBJ reader failed on this file")),
    };

    flatten(models, &scan.flags, path)
}

thread_local! {
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Runs `f`, turning a panic into `Err` without printing it (the panic hook
/// stays silent on this thread while `f` runs; elsewhere it is unchanged).
fn quiet_catch_unwind<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                previous(info)
            }
        }));
    });
    QUIET.with(|q| q.set(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(false));
    r
}

/// Per-triangle flags recorded by [`scan_faces`].
const HAS_T: u8 = 1;
const HAS_N: u8 = 2;

struct Scan {
    /// One entry per output triangle, in file order: `HAS_T | HAS_N` bits.
    flags: Vec<u8>,
}

/// The largest positive index of one kind seen since the last model boundary,
/// with where it was seen.
#[derive(Clone, Copy, Default)]
struct MaxIndex {
    index: usize,
    line: usize,
    face: usize,
    seen: bool,
}

const KINDS: [&str; 3] = ["position", "texture coordinate", "normal"];

/// Checks the indices of every face line the way `tobj` reads them and
/// records which triangles have texture coordinates and normals.
///
/// `tobj` resolves a relative index against the count of its kind read so
/// far, and checks a positive one when it closes a model (at `o`, `g` after
/// faces, and at the end of the file) against the counts then: so does this.
fn scan_faces(text: &str, path: &Path) -> Result<Scan, AssetError> {
    let mut counts = [0usize; 3];
    let mut pending = [MaxIndex::default(); 3];
    let mut faces_in_model = false;
    let mut face_no = 0usize;
    let mut flags = Vec::new();

    let check_pending = |pending: &mut [MaxIndex; 3], counts: &[usize; 3]| {
        for (kind, max) in pending.iter_mut().enumerate() {
            if max.seen && max.index >= counts[kind] {
                return Err(AssetError::obj(
                    path,
                    format!(
                        "line {}, face {}: {} index {} is out of range (the file defines {} {}s)",
                        max.line,
                        max.face,
                        KINDS[kind],
                        max.index + 1,
                        counts[kind],
                        KINDS[kind],
                    ),
                ));
            }
            *max = MaxIndex::default();
        }
        Ok(())
    };

    for (line_idx, line) in Lines(text.as_bytes()).enumerate() {
        let line_no = line_idx + 1;
        // Words as `tobj` splits them (`str::split_whitespace`): bytewise on
        // ASCII lines, which is all real files, and by `char` otherwise.
        let mut ascii_words;
        let mut unicode_words;
        let words: &mut dyn Iterator<Item = &[u8]> = if line.is_ascii() {
            ascii_words = AsciiWords(line);
            &mut ascii_words
        } else {
            // The text is UTF-8 and '\n' never occurs inside a character.
            unicode_words = std::str::from_utf8(line)
                .unwrap_or_default()
                .split_whitespace()
                .map(str::as_bytes);
            &mut unicode_words
        };
        match words.next() {
            Some(b"v") => counts[0] += 1,
            Some(b"vt") => counts[1] += 1,
            Some(b"vn") => counts[2] += 1,
            Some(b"o") | Some(b"g") if faces_in_model => {
                check_pending(&mut pending, &counts)?;
                faces_in_model = false;
            }
            Some(b"f") | Some(b"l") => {
                face_no += 1;
                let mut vertices = 0usize;
                // Per kind: how many of the face's vertices have an index.
                let mut have = [0usize; 3];
                for word in words {
                    vertices += 1;
                    let found = scan_vertex(word, &counts, &mut pending, line_no, face_no)
                        .map_err(|e| {
                            let word = String::from_utf8_lossy(word);
                            let msg = match e {
                                VertexError::Syntax => {
                                    format!("cannot read `{word}` as a face vertex")
                                }
                                VertexError::TooManyParts => {
                                    format!("`{word}` has more than three `/`-separated indices")
                                }
                                VertexError::NoPosition => {
                                    format!("vertex `{word}` has no position index")
                                }
                                VertexError::Zero(kind) => format!(
                                    "{} index 0 is invalid (OBJ indices start at 1)",
                                    KINDS[kind]
                                ),
                                VertexError::BeforeStart(kind, back) => format!(
                                    "relative {} index -{back} points before the first {} \
                                     (only {} defined so far)",
                                    KINDS[kind], KINDS[kind], counts[kind]
                                ),
                            };
                            AssetError::obj(path, format!("line {line_no}, face {face_no}: {msg}"))
                        })?;
                    for (kind, h) in have.iter_mut().enumerate() {
                        *h += usize::from(found >> kind & 1);
                    }
                }
                if vertices < 3 {
                    // A point or a line: skipped, as `tobj` is told to.
                    continue;
                }
                let mut f = 0;
                for (kind, bit, what) in [(1, HAS_T, "texture coordinates"), (2, HAS_N, "normals")]
                {
                    if have[kind] == vertices {
                        f |= bit;
                    } else if have[kind] != 0 {
                        return Err(AssetError::obj(
                            path,
                            format!(
                                "line {line_no}, face {face_no}: {} of its {vertices} vertices \
                                 have {what}; either all or none must",
                                have[kind]
                            ),
                        ));
                    }
                }
                faces_in_model = true;
                flags.resize(flags.len() + (vertices - 2), f);
            }
            _ => {}
        }
    }
    check_pending(&mut pending, &counts)?;
    Ok(Scan { flags })
}

/// What is wrong with one face vertex.
enum VertexError {
    Syntax,
    TooManyParts,
    NoPosition,
    Zero(usize),
    BeforeStart(usize, usize),
}

/// Checks one face vertex (`v`, `v/t`, `v//n` or `v/t/n`) as `tobj` reads it
/// and returns which kinds it has an index for (bit k for kind k). Positive
/// indices are recorded in `pending`, relative ones checked against `counts`.
fn scan_vertex(
    word: &[u8],
    counts: &[usize; 3],
    pending: &mut [MaxIndex; 3],
    line: usize,
    face: usize,
) -> Result<u8, VertexError> {
    let mut found = 0u8;
    let mut kind = 0usize;
    let mut rest = word;
    loop {
        let end = rest.iter().position(|&b| b == b'/').unwrap_or(rest.len());
        let (part, tail) = rest.split_at(end);
        if !part.is_empty() {
            let k = kind;
            match parse_index(part).ok_or(VertexError::Syntax)? {
                Index::Absolute(index) => {
                    let max = &mut pending[k];
                    if !max.seen || index > max.index {
                        *max = MaxIndex {
                            index,
                            line,
                            face,
                            seen: true,
                        };
                    }
                }
                Index::Relative(back) => {
                    if counts[k] < back {
                        return Err(VertexError::BeforeStart(k, back));
                    }
                }
                Index::Zero => return Err(VertexError::Zero(k)),
            }
            found |= 1 << k;
        }
        match tail.split_first() {
            None => break,
            Some((_, after)) => {
                kind += 1;
                if kind == 3 {
                    // tobj allows a fourth, empty part.
                    if after.is_empty() {
                        break;
                    }
                    return Err(VertexError::TooManyParts);
                }
                rest = after;
            }
        }
    }
    if found & 1 == 0 {
        return Err(VertexError::NoPosition);
    }
    Ok(found)
}

/// The words of an ASCII line, split at ASCII white space.
struct AsciiWords<'a>(&'a [u8]);

impl<'a> Iterator for AsciiWords<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        let s = self.0;
        let start = s.iter().position(|&b| !is_ascii_white_space(b))?;
        let s = s.get(start..).unwrap_or_default();
        let len = s
            .iter()
            .position(|&b| is_ascii_white_space(b))
            .unwrap_or(s.len());
        let (word, rest) = s.split_at(len);
        self.0 = rest;
        Some(word)
    }
}

/// The lines of a text, split at `\n` (a `\r` before it stays, and is
/// whitespace), found eight bytes at a time.
struct Lines<'a>(&'a [u8]);

impl<'a> Iterator for Lines<'a> {
    type Item = &'a [u8];

    fn next(&mut self) -> Option<&'a [u8]> {
        if self.0.is_empty() {
            return None;
        }
        let text = self.0;
        match find_newline(text) {
            Some(at) => {
                self.0 = text.get(at + 1..).unwrap_or_default();
                text.get(..at)
            }
            None => {
                self.0 = &[];
                Some(text)
            }
        }
    }
}

/// The position of the first `\n` in `s`.
fn find_newline(s: &[u8]) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    const NL: u64 = ONES * b'\n' as u64;
    let mut chunks = s.chunks_exact(8);
    let mut skipped = 0;
    for chunk in chunks.by_ref() {
        let mut word = [0u8; 8];
        word.copy_from_slice(chunk);
        let x = u64::from_le_bytes(word) ^ NL;
        // Some byte of x is zero.
        if x.wrapping_sub(ONES) & !x & HIGH != 0 {
            break;
        }
        skipped += 8;
    }
    s.get(skipped..)?
        .iter()
        .position(|&b| b == b'\n')
        .map(|at| at + skipped)
}

/// `char::is_whitespace` restricted to ASCII (which, unlike
/// `u8::is_ascii_whitespace`, includes the vertical tab).
fn is_ascii_white_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t'..=b'\r')
}

/// A face index as written.
enum Index {
    /// A positive index, made 0-based.
    Absolute(usize),
    /// A negative index: this many back from the end so far.
    Relative(usize),
    /// The invalid index 0.
    Zero,
}

/// Reads an index with the syntax of `isize::from_str` (optional sign, then
/// ASCII digits, in range), without its per-call overhead.
fn parse_index(s: &[u8]) -> Option<Index> {
    let (negative, digits) = match s.split_first() {
        Some((b'-', rest)) => (true, rest),
        Some((b'+', rest)) => (false, rest),
        _ => (false, s),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: u64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = value.checked_mul(10)?.checked_add(u64::from(d - b'0'))?;
    }
    // The range of isize (tobj parses as isize).
    let limit = isize::MAX.unsigned_abs() as u64 + u64::from(negative);
    if value > limit {
        return None;
    }
    let value = usize::try_from(value).ok()?;
    Some(match (value, negative) {
        (0, _) => Index::Zero,
        (v, false) => Index::Absolute(v - 1),
        (v, true) => Index::Relative(v),
    })
}

/// Concatenates `tobj`'s models into one mesh, checking every index and value.
fn flatten(models: Vec<tobj::Model>, flags: &[u8], path: &Path) -> Result<ObjMesh, AssetError> {
    let (mut np, mut nn, mut nt, mut ntri) = (0usize, 0usize, 0usize, 0usize);
    for m in &models {
        np += m.mesh.positions.len() / 3;
        nn += m.mesh.normals.len() / 3;
        nt += m.mesh.texcoords.len() / 2;
        ntri += m.mesh.indices.len() / 3;
    }
    if ntri != flags.len() {
        return Err(AssetError::obj(
            path,
            format!(
                "the OBJ reader produced {ntri} triangles where {} were expected \
                 (unsupported face syntax?)",
                flags.len()
            ),
        ));
    }
    if np.max(nn).max(nt) > u32::MAX as usize {
        return Err(AssetError::obj(path, "too many vertices (more than 2^32)"));
    }

    let mut mesh = ObjMesh {
        positions: Vec::with_capacity(np),
        normals: Vec::with_capacity(nn),
        texcoords: Vec::with_capacity(nt),
        faces: Vec::with_capacity(ntri),
    };
    let mut tri = 0usize;
    for model in &models {
        let m = &model.mesh;
        let base = [
            mesh.positions.len(),
            mesh.texcoords.len(),
            mesh.normals.len(),
        ];
        mesh.positions
            .extend(m.positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        mesh.texcoords
            .extend(m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]));
        mesh.normals
            .extend(m.normals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        let len = [
            mesh.positions.len() - base[0],
            mesh.texcoords.len() - base[1],
            mesh.normals.len() - base[2],
        ];
        if m.indices.len() % 3 != 0 {
            return Err(AssetError::obj(
                path,
                "the OBJ reader produced a partial triangle",
            ));
        }

        // Every index of the model is checked here, once, so that building
        // the faces below only adds offsets.
        let count = m.indices.len() / 3;
        let model_flags = flags.get(tri..tri + count).unwrap_or_default();
        check_indices(&m.indices, len[0], 0, tri, path)?;
        let used = |bit: u8| model_flags.iter().any(|f| f & bit != 0);
        for (ix, kind, bit) in [
            (&m.texcoord_indices, 1, HAS_T),
            (&m.normal_indices, 2, HAS_N),
        ] {
            if used(bit) {
                if ix.len() != m.indices.len() {
                    return Err(AssetError::obj(
                        path,
                        format!(
                            "the OBJ reader's output lacks {} indices for object `{}`",
                            KINDS[kind], model.name
                        ),
                    ));
                }
                check_indices(ix, len[kind], kind, tri, path)?;
            }
        }
        // Fits: the total counts were checked against u32::MAX.
        let off = base.map(|b| b as u32);
        let triple = |ix: &[u32], k: usize, off: u32| {
            ix.get(3 * k..3 * k + 3)
                .map(|t| [t[0] + off, t[1] + off, t[2] + off])
        };
        mesh.faces
            .extend(
                m.indices
                    .chunks_exact(3)
                    .zip(model_flags)
                    .enumerate()
                    .map(|(k, (p, &f))| ObjTri {
                        p: [p[0] + off[0], p[1] + off[0], p[2] + off[0]],
                        t: if f & HAS_T != 0 {
                            triple(&m.texcoord_indices, k, off[1])
                        } else {
                            None
                        },
                        n: if f & HAS_N != 0 {
                            triple(&m.normal_indices, k, off[2])
                        } else {
                            None
                        },
                    }),
            );
        tri += count;
    }

    check_finite(&mesh.positions, "position", path)?;
    check_finite(&mesh.normals, "normal", path)?;
    check_finite(&mesh.texcoords, "texture coordinate", path)?;
    Ok(mesh)
}

/// Checks that every index in `ix` (model-local, of `kind`) is below `len`;
/// `first_tri` is the number of triangles before this model, for the message.
fn check_indices(
    ix: &[u32],
    len: usize,
    kind: usize,
    first_tri: usize,
    path: &Path,
) -> Result<(), AssetError> {
    match ix.iter().position(|&i| i as usize >= len) {
        None => Ok(()),
        Some(at) => Err(AssetError::obj(
            path,
            format!(
                "triangle {}: {} index {} is out of range (the OBJ reader produced {len})",
                first_tri + at / 3 + 1,
                KINDS[kind],
                u64::from(ix[at]) + 1,
            ),
        )),
    }
}

fn check_finite<const N: usize>(
    values: &[[f32; N]],
    what: &str,
    path: &Path,
) -> Result<(), AssetError> {
    match values.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
        None => Ok(()),
        Some(i) => Err(AssetError::obj(
            path,
            format!(
                "{what} {} of the mesh is not finite (NaN or infinity)",
                i + 1
            ),
        )),
    }
}

/// The 1-based line holding byte `offset`.
fn line_of_offset(bytes: &[u8], offset: usize) -> usize {
    1 + bytes
        .get(..offset)
        .unwrap_or(bytes)
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// `tobj`'s error, with the line it comes from found by re-checking the text
/// the way `tobj` does (only on the error path).
fn describe_tobj_error(text: &str, err: tobj::LoadError) -> String {
    use tobj::LoadError as E;
    let keyword = match err {
        E::PositionParseError | E::ScalingByZeroError | E::ColorParseError => "v",
        E::TexcoordParseError => "vt",
        E::NormalParseError => "vn",
        E::MaterialParseError => "usemtl",
        _ => return format!("{err}"),
    };
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some(keyword) {
            continue;
        }
        let bad = match keyword {
            "v" => !vertex_line_ok(words),
            "vt" => !floats_ok(words, 2),
            "vn" => !floats_ok(words, 3),
            _ => line
                .split_once(' ')
                .is_none_or(|(_, rest)| rest.trim().is_empty()),
        };
        if bad {
            return format!("line {}: {err}: `{}`", i + 1, line.trim());
        }
    }
    format!("{err}")
}

/// Whether the first `n` words parse as floats.
fn floats_ok<'a>(mut words: impl Iterator<Item = &'a str>, n: usize) -> bool {
    (0..n).all(|_| words.next().is_some_and(|w| w.parse::<f32>().is_ok()))
}

/// Whether a `v` line's words (after `v`) are accepted by `tobj`: x y z,
/// optionally followed by w (non-zero) or by r g b.
fn vertex_line_ok<'a>(mut words: impl Iterator<Item = &'a str>) -> bool {
    if !floats_ok(&mut words, 3) {
        return false;
    }
    let rest: Vec<&str> = words.take(4).collect();
    match rest.as_slice() {
        [] => true,
        [w] => w.parse::<f32>().is_ok_and(|w| w != 0.0),
        [_, _, _] => true,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn load_text(text: &str) -> Result<ObjMesh, AssetError> {
        parse_obj(text.as_bytes(), Path::new("test.obj"))
    }

    fn err_text(text: &str) -> String {
        load_text(text).unwrap_err().to_string()
    }

    #[test]
    fn quads_with_normals_and_texcoords() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            &dir,
            "quad.obj",
            "# a unit quad\nmtllib missing.mtl\no quad\nusemtl nothing\n\
             v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
             vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
             vn 0 0 1\n\
             f 1/1/1 2/2/1 3/3/1 4/4/1\n",
        );
        let m = load_obj(&p).unwrap();
        assert_eq!(triangle_count(&m), 2);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.texcoords.len(), 4);
        assert_eq!(m.normals.len(), 1);
        // tobj fans the quad: (1 2 3) (1 3 4).
        let corners = |t: &ObjTri| t.p.map(|i| m.positions[i as usize]);
        assert_eq!(
            corners(&m.faces[0]),
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
        );
        assert_eq!(
            corners(&m.faces[1]),
            [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
        );
        for f in &m.faces {
            let t = f.t.unwrap();
            let n = f.n.unwrap();
            for k in 0..3 {
                let pos = m.positions[f.p[k] as usize];
                // Texture coordinates equal x, y here.
                assert_eq!(m.texcoords[t[k] as usize], [pos[0], pos[1]]);
                assert_eq!(m.normals[n[k] as usize], [0.0, 0.0, 1.0]);
            }
        }
    }

    #[test]
    fn without_normals_or_texcoords() {
        let m = load_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.faces.len(), 2);
        assert!(m.faces.iter().all(|f| f.n.is_none() && f.t.is_none()));
        assert!(m.normals.is_empty() && m.texcoords.is_empty());

        // Normals only (v//vn), and a pentagon fanned into three triangles.
        let m = load_text(
            "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1 5//1\n",
        )
        .unwrap();
        assert_eq!(m.faces.len(), 3);
        assert!(m.faces.iter().all(|f| f.n.is_some() && f.t.is_none()));

        // Texcoords only (v/vt).
        let m = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
            .unwrap();
        assert!(m.faces[0].t.is_some() && m.faces[0].n.is_none());
    }

    #[test]
    fn faces_with_and_without_normals_in_one_file() {
        // tobj would invent normal indices for the second face; it stays flat.
        let m = load_text(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\n\
             f 1//1 2//1 3//1\nf 2 4 3\n",
        )
        .unwrap();
        assert!(m.faces[0].n.is_some());
        assert_eq!(m.faces[1].n, None);
    }

    #[test]
    fn several_models_are_flattened() {
        let m = load_text(
            "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n\
             o b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf -3 -2 -1\n\
             g c\nf 1 2 6\n",
        )
        .unwrap();
        assert_eq!(m.faces.len(), 3);
        let z = |f: &ObjTri| f.p.map(|i| m.positions[i as usize][2]);
        assert_eq!(z(&m.faces[0]), [0.0; 3]);
        assert_eq!(z(&m.faces[1]), [1.0; 3]);
        assert_eq!(z(&m.faces[2]), [0.0, 0.0, 1.0]);
        assert!(m.faces[0].n.is_some());
        assert!(m.faces[1].n.is_none() && m.faces[2].n.is_none());
        for f in &m.faces {
            assert!(f.p.iter().all(|&i| (i as usize) < m.positions.len()));
        }
    }

    #[test]
    fn empty_and_faceless_files() {
        assert_eq!(load_text("").unwrap(), ObjMesh::default());
        let m = load_text("# nothing\nv 1 2 3\nvn 0 0 1\n").unwrap();
        assert_eq!(triangle_count(&m), 0);
        // Points and lines are skipped.
        let m = load_text("v 0 0 0\nv 1 0 0\nf 1\nl 1 2\n").unwrap();
        assert_eq!(triangle_count(&m), 0);
    }

    #[test]
    fn crlf_bom_and_unicode_white_space() {
        let m = load_text("\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n").unwrap();
        assert_eq!(m.faces.len(), 1);
        // tobj splits words at any Unicode white space, and so must the check.
        let m = load_text(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\u{a0}f\u{2003}1 2\u{3000}3 4\nf\x0b1 2 3\n",
        )
        .unwrap();
        assert_eq!(m.faces.len(), 3);
    }

    #[test]
    fn missing_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nope.obj");
        let e = load_obj(&p).unwrap_err();
        assert!(matches!(e, AssetError::Io { .. }));
        let msg = e.to_string();
        assert!(msg.starts_with("cannot open `"), "{msg}");
        assert!(msg.contains("nope.obj"), "{msg}");
        assert!(msg.ends_with("No such file or directory"), "{msg}");
    }

    #[test]
    fn out_of_range_indices_name_the_face() {
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n# c\nf 1 2 3\nf 1 2 9\n");
        assert_eq!(
            e,
            "OBJ file `test.obj`: line 6, face 2: position index 9 is out of range \
             (the file defines 3 positions)"
        );
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
        assert!(
            e.contains("line 5, face 1: normal index 2 is out of range"),
            "{e}"
        );
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n");
        assert!(
            e.contains("texture coordinate index 1 is out of range"),
            "{e}"
        );
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
        assert!(
            e.contains("line 4, face 1: relative position index -4"),
            "{e}"
        );
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
        assert!(e.contains("index 0 is invalid"), "{e}");
        // Indices whose arithmetic would overflow inside tobj.
        let e =
            err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//6148914691236517206 2//1 3//1\n");
        assert!(e.contains("normal index"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-9223372036854775807 2/1 3/1\n");
        assert!(e.contains("relative texture coordinate index"), "{e}");
        // A forward reference past the end of its model (tobj checks there).
        let e = err_text("v 0 0 0\nv 1 0 0\nf 1 2 3\no next\nv 0 1 0\nf 1 2 3\n");
        assert!(e.contains("line 3, face 1: position index 3"), "{e}");
    }

    #[test]
    fn malformed_files() {
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 0 zero\nf 1 2 3\n");
        assert_eq!(
            e,
            "OBJ file `test.obj`: line 3: position parse error: `v 0 0 zero`"
        );
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 1\nf 1 2 3\n");
        assert!(e.contains("line 4: normal parse error"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt x y\n");
        assert!(e.contains("line 4: texcoord parse error"), "{e}");
        let e = err_text("v 0 0 0 0\n");
        assert!(e.contains("line 1: scaling (w) by zero"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
        assert!(e.contains("line 4, face 1: cannot read `x`"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n");
        assert!(e.contains("more than three"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf /1 2 3\n");
        assert!(e.contains("has no position index"), "{e}");
        let e = err_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2 3//1\n");
        assert!(e.contains("2 of its 3 vertices have normals"), "{e}");
        let e = err_text("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(e.contains("position 1 of the mesh is not finite"), "{e}");
        let e = load_text("v 0 0 0\nusemtl\n").unwrap_err().to_string();
        assert!(e.contains("line 2: material parse error"), "{e}");
        let bytes = b"v 0 0 0\nv 1 0 \xff\n";
        let e = parse_obj(bytes, Path::new("bin.obj"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2: the file is not valid UTF-8"), "{e}");
    }

    proptest::proptest! {
        #[test]
        fn random_text_never_panics(text in "[vtnfolg/ 0-9+.e\\-\n\r\t]{0,300}") {
            let _ = load_text(&text);
        }

        #[test]
        fn random_faces_never_panic(
            faces in proptest::collection::vec(
                proptest::collection::vec(
                    (-6i64..9, proptest::option::of(-6i64..9), proptest::option::of(-6i64..9)),
                    0..6,
                ),
                0..8,
            ),
        ) {
            let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n");
            for f in &faces {
                text.push('f');
                for (v, t, n) in f {
                    text.push_str(&format!(" {v}"));
                    match (t, n) {
                        (None, None) => {}
                        (Some(t), None) => text.push_str(&format!("/{t}")),
                        (None, Some(n)) => text.push_str(&format!("//{n}")),
                        (Some(t), Some(n)) => text.push_str(&format!("/{t}/{n}")),
                    }
                }
                text.push('\n');
            }
            if let Ok(m) = load_text(&text) {
                for f in &m.faces {
                    proptest::prop_assert!(f.p.iter().all(|&i| (i as usize) < m.positions.len()));
                    if let Some(t) = f.t {
                        proptest::prop_assert!(t.iter().all(|&i| (i as usize) < m.texcoords.len()));
                    }
                    if let Some(n) = f.n {
                        proptest::prop_assert!(n.iter().all(|&i| (i as usize) < m.normals.len()));
                    }
                }
            }
        }
    }

    #[test]
    fn garbage_never_panics() {
        let samples = [
            "f",
            "f 1",
            "f -1 -1 -1",
            "v",
            "v 1 2",
            "vn",
            "vt",
            "f 1/ 2/ 3/",
            "f ///",
            "v 1 2 3 4 5",
            "v 1 2 3 4 5 6 7",
            "o",
            "g",
            "usemtl",
            "mtllib",
            "f 1 2 3 4 5 6 7",
            "v 1 2 3\nf 1 1 1",
            "vt 1\nf 1/1 1/1 1/1",
            "\u{0}\u{1}",
            "f 99999999999999999999 1 2",
        ];
        for s in samples {
            let _ = load_text(s);
            let _ = load_text(&format!(
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n{s}\n"
            ));
        }
    }
}
