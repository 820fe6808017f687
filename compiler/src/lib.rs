//! `scenec`: the kiln scene compiler.
//!
//! ```text
//! scene.xml → parse → resolve → assets → bake → accel → analyse → emit → scene.bin
//! ```
//! - [`parse`]: quick-xml to an element tree with byte spans.
//! - [`resolve`]: ids, refs, defaults, type checks → [`ir::Ir`] (arenas + handles).
//! - [`assets`]: OBJ files and images, each read once.
//! - [`bake`]: the scene graph flattened into world-space triangles.
//! - [`accel`]: the binned-SAH BVH (intersector `bvh` only); triangles are
//!   stored in its leaf order.
//! - [`analyse`]: the feature set.
//! - [`emit`]: manifest and sections, written through `formats::BlobWriter`.
//!
//! All stages report into one [`diag::Diagnostics`]; [`compile`] returns
//! them with the output (if there were no errors), never panicking on
//! input and never writing a partial file (see [`write_atomic`]).

pub mod accel;
pub mod accel_wide;
pub mod analyse;
pub mod assets;
pub mod bake;
pub mod camera;
pub mod diag;
pub mod emit;
pub mod fresh;
pub mod ir;
pub mod irprint;
pub mod parse;
pub mod polygon;
pub mod resolve;
pub mod values;

use crate::assets::{AssetCache, ObjMesh};
use crate::bake::MatKey;
use crate::diag::{Diagnostic, Diagnostics, Sources, Span};
use crate::ir::*;
use formats::{Aabb, BlobWriter, CompileStats, FeatureSet, Intersector, Manifest, SectionKind};
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// blake3 of an input file's bytes (multi-threaded for large files).
pub(crate) fn formats_checksum(bytes: &[u8]) -> [u8; 32] {
    formats::checksum(bytes)
}

/// The compiler's version, part of every blob's content hash.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// A hash of the sources this compiler was built from (`build.rs`), part
/// of every blob's content hash too: a blob written by another build of
/// the same version is compiled again, not taken as up to date.
pub const SOURCE_HASH: &str = env!("KILN_SOURCE_HASH");

/// What a successful compile produced.
pub struct Output {
    pub blob: Vec<u8>,
    pub ir_text: String,
    pub features: FeatureSet,
    pub content_hash: [u8; 32],
    pub triangles: u64,
}

/// The result of one compile: diagnostics always, output if no errors.
pub struct Compile {
    pub sources: Sources,
    pub diags: Diagnostics,
    pub output: Option<Output>,
    pub timings: Vec<(&'static str, Duration)>,
}

impl Compile {
    /// All diagnostics rendered, then a count line.
    pub fn render_diagnostics(&self, color: bool) -> String {
        self.diags.render(&self.sources, color)
    }
}

/// Compiler options beyond the scene file (part of the content hash).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// BVH build effort (`--bvh-build`).
    pub bvh: accel::BuildEffort,
}

impl Options {
    /// The options as the content hash covers them.
    pub fn key(&self) -> String {
        format!("bvh-build={}", self.bvh.name())
    }
}

/// Compiles the scene file at `path` with the default options.
pub fn compile(path: &Path) -> Compile {
    compile_with(path, &Options::default())
}

/// Compiles the scene file at `path`.
pub fn compile_with(path: &Path, options: &Options) -> Compile {
    let mut c = Compile {
        sources: Sources::default(),
        diags: Diagnostics::default(),
        output: None,
        timings: Vec::new(),
    };
    let t = Instant::now();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            c.diags.push(
                Diagnostic::error(format!(
                    "cannot read `{}`: {}",
                    path.display(),
                    io_reason(&e)
                ))
                .help("check the path of the scene file"),
            );
            return c;
        }
    };
    c.timings.push(("read", t.elapsed()));
    let text = match std::str::from_utf8(&bytes) {
        Ok(s) => s.strip_prefix('\u{feff}').unwrap_or(s).to_string(),
        Err(e) => {
            let file = c.sources.add(
                path.display().to_string(),
                String::from_utf8_lossy(&bytes).into_owned(),
            );
            let at = e.valid_up_to();
            c.diags.push(
                Diagnostic::error("the scene file is not valid UTF-8")
                    .at(
                        Span::new(file, at..(at + 1).min(bytes.len())),
                        "invalid byte here",
                    )
                    .help("save the file as UTF-8"),
            );
            return c;
        }
    };
    let file = c.sources.add(path.display().to_string(), text);
    let text = c.sources.text(file).to_string();
    let output = compile_source(
        &text,
        file,
        &bytes,
        path,
        options,
        &mut c.diags,
        &mut c.timings,
    );
    if !c.diags.has_errors() {
        c.output = output;
    }
    c
}

fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

fn timed<T>(
    timings: &mut Vec<(&'static str, Duration)>,
    name: &'static str,
    f: impl FnOnce() -> T,
) -> T {
    let t = Instant::now();
    let r = f();
    timings.push((name, t.elapsed()));
    r
}

fn compile_source(
    text: &str,
    file: diag::FileId,
    raw: &[u8],
    path: &Path,
    options: &Options,
    diags: &mut Diagnostics,
    timings: &mut Vec<(&'static str, Duration)>,
) -> Option<Output> {
    let base_dir = &path.parent().map(Path::to_path_buf).unwrap_or_default();
    let root = timed(timings, "parse", || parse::parse(text, file, diags))?;
    let ir = timed(timings, "resolve", || {
        resolve::resolve(&root, base_dir, diags)
    });
    drop(root);

    // Assets: every OBJ in the graph and every texture of a material that
    // some geometry uses, loaded in parallel, each file once.
    let cache = AssetCache::new();
    let (objs, images) = timed(timings, "assets", || load_assets(&ir, &cache, diags));
    if diags.has_errors() {
        return None;
    }

    let needs_uv = |k: MatKey| match k {
        MatKey::Bound(h) => material_uses_texture(&ir, &ir.materials[h].items),
        _ => false,
    };
    let mat_name = |k: MatKey| match k {
        MatKey::Bound(h) => ir.materials[h]
            .id
            .as_ref()
            .map_or("(anonymous)".to_string(), |i| format!("`{i}`")),
        MatKey::Default => "default".into(),
        MatKey::Null => "none".into(),
    };
    let inputs = bake::BakeInputs {
        objs: &objs,
        needs_uv: &needs_uv,
        mat_name: &mat_name,
    };
    let mut baked = timed(timings, "bake", || bake::bake(&ir, &inputs, diags));
    if diags.has_errors() {
        return None;
    }
    let intersector = ir.intersector();
    let bvh = (intersector == Intersector::Bvh).then(|| {
        timed(timings, "accel", || {
            accel::build_with(&baked.triangles, options.bvh)
        })
    });

    let mut emitted = timed(timings, "emit", || emit::emit(&ir, &baked, &images, diags));
    if diags.has_errors() {
        return None;
    }
    // Camera, solved for `auto` from the world bounds.
    let bounds = baked.bounds();
    let mut cam = ir.camera.clone();
    if cam.auto {
        match bounds {
            Some(b) => cam.eye = camera::auto_eye(&cam, b),
            None => diags.push(
                Diagnostic::warning("`auto` camera in a scene without geometry keeps its eye")
                    .at(cam.span.unwrap_or_default(), "nothing to fit"),
            ),
        }
    }
    let (w, right, up) = camera::basis(&cam);
    let f3 = |v: glam::DVec3| v.as_vec3().to_array();
    let camera = formats::Camera {
        eye: f3(cam.eye),
        forward: f3(w),
        right: f3(right),
        up: f3(up),
        fov_y_deg: cam.fov as f32,
        width: cam.width,
        height: cam.height,
    };
    let features = timed(timings, "analyse", || {
        analyse::features(&analyse::Scene {
            materials: &emitted.materials,
            lights: &emitted.lights,
            triangles: &baked.triangles,
            shading: &baked.shading,
            emitter_tris: &emitted.emitter_tris,
            camera: &camera,
            intersector,
        })
    });
    let mut manifest = Manifest {
        source: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        compiler_version: VERSION.to_string(),
        camera,
        renderer: ir.renderer(),
        intersector,
        materials: emitted.materials,
        textures: emitted.textures,
        lights: emitted.lights,
        bounds: bounds.map_or(
            Aabb {
                min: [0.0; 3],
                max: [0.0; 3],
            },
            |(lo, hi)| Aabb {
                min: f3(lo),
                max: f3(hi),
            },
        ),
        inputs: Vec::new(),
        stats: CompileStats {
            triangles: baked.triangles.len() as u64,
            degenerate_dropped: baked.degenerate,
            instances: baked.instances.len() as u64,
            warnings: diags.warning_count() as u64,
        },
    };

    // The IR text lists instances by their triangle ranges in bake order
    // (and maps material keys through the emitted indices), so it is
    // printed before the triangles move into leaf order.
    let mat_of = |k: MatKey| {
        baked
            .keys
            .iter()
            .zip(&emitted.tri_info)
            .find(|((key, _), _)| *key == k)
            .map_or(u32::MAX, |(_, t)| t.material)
    };
    let ir_text = irprint::print(
        &manifest,
        &baked,
        &features,
        &mat_of,
        bvh.as_ref().map(|b| &b.stats),
    );

    // Leaf order: a leaf's triangles are consecutive, so the kernel needs no
    // indirection. Emit ran in bake order (material and emitter numbering do
    // not depend on the tree); its per-triangle records follow here.
    if let Some(bvh) = &bvh {
        let t = Instant::now();
        baked.triangles = bvh.permute(&baked.triangles);
        baked.shading = bvh.permute(&baked.shading);
        baked.keys = bvh.permute(&baked.keys);
        emitted.tri_info = bvh.permute(&emitted.tri_info);
        if !emitted.emitter_tris.is_empty() {
            let new_index = bvh.inverse();
            for e in &mut emitted.emitter_tris {
                e.triangle = new_index[e.triangle as usize];
            }
        }
        if let Some((_, d)) = timings.iter_mut().find(|(name, _)| *name == "accel") {
            *d += t.elapsed();
        }
    }

    // The kernel traverses an 8-wide BVH with quantised boxes (two cache
    // lines a node; 25-30% faster than the quantised 4-wide one on the 1M
    // grid, docs/performance.md), the only BVH section written. Should a
    // node not quantise (it cannot for the trees `accel` builds: leaves of
    // at most `MAX_LEAF` triangles, finite boxes), the exact `f32` 4-wide
    // tree is written instead.
    let t = Instant::now();
    let eight = bvh
        .as_ref()
        .map_or_else(|| Some(Vec::new()), |b| accel_wide::collapse8(&b.nodes));
    let wide = match (&eight, &bvh) {
        (None, Some(b)) => accel_wide::collapse4(&b.nodes),
        _ => Vec::new(),
    };
    let eight = eight.unwrap_or_default();
    if let Some((_, d)) = timings.iter_mut().find(|(name, _)| *name == "accel") {
        *d += t.elapsed();
    }

    let t = Instant::now();
    // Paths relative to the scene's folder, so the hash does not depend on
    // where the checkout lives.
    let base = std::fs::canonicalize(base_dir).unwrap_or_else(|_| base_dir.to_path_buf());
    let inputs: Vec<formats::InputFile> = cache
        .inputs()
        .into_iter()
        .map(|(p, r)| formats::InputFile {
            path: p
                .strip_prefix(&base)
                .unwrap_or(&p)
                .to_string_lossy()
                .into_owned(),
            size: r.size,
            mtime_ns: r.mtime_ns,
            hash: r.hash,
        })
        .collect();
    let content_hash = fresh::content_hash(raw, &inputs, &options.key());
    manifest.inputs = inputs;
    let mut w = BlobWriter::new();
    w.manifest(&manifest)
        .pod(SectionKind::Triangles, &baked.triangles)
        .pod(SectionKind::Shading, &baked.shading)
        .pod(SectionKind::TriInfo, &emitted.tri_info);
    if !wide.is_empty() {
        w.pod(SectionKind::Bvh4Nodes, &wide);
    }
    if !eight.is_empty() {
        w.pod(SectionKind::Bvh8QNodes, &eight);
    }
    if !emitted.emitter_tris.is_empty() {
        w.pod(SectionKind::EmitterTris, &emitted.emitter_tris);
    }
    if !emitted.texels.is_empty() {
        w.pod(SectionKind::Texels, &emitted.texels);
    }
    let blob = w.finish(features, content_hash);
    timings.push(("write", t.elapsed()));

    Some(Output {
        blob,
        ir_text,
        features,
        content_hash,
        triangles: baked.triangles.len() as u64,
    })
}

/// Whether any lobe of these items reads a texture (so faces need uvs).
fn material_uses_texture(ir: &Ir, items: &[BsdfIr]) -> bool {
    items.iter().any(|it| match it {
        BsdfIr::Diffuse(h) => matches!(ir.diffuse[*h].albedo, ColorIr::Texture(_)),
        BsdfIr::Phong(h) => {
            matches!(ir.phong[*h].albedo, ColorIr::Texture(_))
                || matches!(ir.phong[*h].sharpness, ScalarIr::Texture { .. })
        }
        BsdfIr::Material(h) => material_uses_texture(ir, &ir.materials[*h].items),
        BsdfIr::Frame { .. } => true,
    })
}

fn collect_textures(
    ir: &Ir,
    items: &[BsdfIr],
    out: &mut Vec<Handle<TextureIr>>,
    seen: &mut HashSet<Handle<MaterialIr>>,
) {
    for it in items {
        match it {
            BsdfIr::Diffuse(h) => {
                if let ColorIr::Texture(t) = ir.diffuse[*h].albedo {
                    out.push(t);
                }
            }
            BsdfIr::Phong(h) => {
                if let ColorIr::Texture(t) = ir.phong[*h].albedo {
                    out.push(t);
                }
                if let ScalarIr::Texture { texture, .. } = ir.phong[*h].sharpness {
                    out.push(texture);
                }
            }
            BsdfIr::Material(h) => {
                if seen.insert(*h) {
                    collect_textures(ir, &ir.materials[*h].items, out, seen);
                }
            }
            BsdfIr::Frame { frame, items, .. } => {
                out.push(match frame {
                    FrameIr::NormalMap { texture } | FrameIr::BumpMap { texture, .. } => *texture,
                });
                collect_textures(ir, items, out, seen);
            }
        }
    }
}

type Loaded = (HashMap<Handle<Node>, Arc<ObjMesh>>, emit::Images);

fn load_assets(ir: &Ir, cache: &AssetCache, diags: &mut Diagnostics) -> Loaded {
    // Walk the graph from the roots and area lights: which meshes and
    // materials are used.
    let mut used_nodes = HashSet::new();
    let mut used_mats = HashSet::new();
    let mut stack: Vec<Handle<Node>> = ir.roots.clone();
    for l in &ir.lights {
        if let LightIr::Area {
            geometry, material, ..
        } = l
        {
            stack.extend(geometry);
            used_mats.extend(material);
        }
    }
    while let Some(h) = stack.pop() {
        if used_nodes.insert(h) {
            let n = &ir.nodes[h];
            used_mats.extend(n.material);
            stack.extend(&n.children);
        }
    }
    let mut tex = Vec::new();
    let mut seen = HashSet::new();
    let mut mats: Vec<_> = used_mats.into_iter().collect();
    mats.sort();
    for m in mats {
        if seen.insert(m) {
            collect_textures(ir, &ir.materials[m].items, &mut tex, &mut seen);
        }
    }
    // `seen` now holds every material used, nested ones included. (Not
    // with errors: a definition with an error is often why it is unused.)
    let mut warned = HashSet::new();
    let defs: &[_] = if diags.has_errors() {
        &[]
    } else {
        &ir.material_defs
    };
    for &d in defs {
        if !seen.contains(&d) && warned.insert(d) {
            let m = &ir.materials[d];
            let name = m.id.as_deref().unwrap_or("(anonymous)");
            diags.push(
                Diagnostic::warning(format!(
                    "material `{name}` is defined but never used; it is not written to the blob"
                ))
                .at(m.span, "unused")
                .help("bind it with `<material ref=\"...\"/>` in a `sceneGraphNode` or `triangleMesh`, or remove it"),
            );
        }
    }
    let mut nodes: Vec<_> = used_nodes.into_iter().collect();
    nodes.sort();
    let obj_jobs: Vec<(Handle<Node>, &ObjRef)> = nodes
        .iter()
        .filter_map(|&h| match &ir.nodes[h].kind {
            NodeKind::Mesh { obj: Some(o), .. } => Some((h, o)),
            _ => None,
        })
        .collect();
    tex.sort();
    tex.dedup();
    let (obj_results, tex_results) = rayon::join(
        || {
            obj_jobs
                .par_iter()
                .map(|(h, o)| (*h, o, cache.obj(&o.path)))
                .collect::<Vec<_>>()
        },
        || {
            tex.par_iter()
                .map(|&t| {
                    let ti = &ir.textures[t];
                    let usage = emit::usage_of(ti.color_space);
                    (t, usage, cache.texture(&ti.path, usage))
                })
                .collect::<Vec<_>>()
        },
    );
    let mut objs = HashMap::new();
    let mut reported: HashSet<PathBuf> = HashSet::new();
    for (h, o, r) in obj_results {
        match r {
            Ok(m) => {
                objs.insert(h, m);
            }
            Err(e) => {
                if reported.insert(o.path.clone()) {
                    diags.push(asset_error(
                        &e,
                        o.span,
                        "the OBJ file of this `triangleMesh`",
                    ));
                }
            }
        }
    }
    let mut images = HashMap::new();
    for (t, usage, r) in tex_results {
        let ti = &ir.textures[t];
        match r {
            Ok(img) => {
                images.insert((ti.path.clone(), usage), img);
            }
            Err(e) => {
                if reported.insert(ti.path.clone()) {
                    diags.push(asset_error(&e, ti.file_span, "the image of this `texture`"));
                }
            }
        }
    }
    (objs, images)
}

fn asset_error(e: &assets::AssetError, span: Span, what: &str) -> Diagnostic {
    let help = match e {
        assets::AssetError::Io { .. } => {
            "paths are relative to the scene file's folder; check the name and that the file exists"
        }
        assets::AssetError::TooLarge { .. } => "downscale the image to at most 16384 x 16384",
        assets::AssetError::Image { .. } => "use a PNG, JPEG, EXR or HDR image",
        assets::AssetError::Obj { .. } => "fix the OBJ file, or export it again",
    };
    Diagnostic::error(format!("{e}"))
        .at(span, what.to_string())
        .help(help)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename, so `path` is either the old file or the complete new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(&dir)?;
    // Temporary files are created 0600; the blob is an ordinary output.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    // No fsync: the rename makes the write atomic for readers; like other
    // compilers we do not pay for durability across a power loss.
    tmp.write_all(bytes)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
