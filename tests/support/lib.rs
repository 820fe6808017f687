//! Helpers shared by the end-to-end tests in `tests/`.

pub mod mesh;

use std::path::{Path, PathBuf};

/// The XML files of a folder of the repository, sorted.
pub fn xml_files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {dir}: {e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    v.sort();
    v
}

/// The file's stem, for snapshot names.
pub fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

/// Compiles a scene; returns the rendered diagnostics (no colour) and the
/// output if there were no errors.
pub fn compile(path: &Path) -> (String, Option<scenec::Output>) {
    let c = scenec::compile(path);
    (c.render_diagnostics(false), c.output)
}

/// Compiles a scene given as text (written to a temporary folder, with
/// optional extra files beside it).
pub fn compile_text(xml: &str, extra: &[(&str, &[u8])]) -> (String, Option<scenec::Output>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.xml");
    std::fs::write(&path, xml).unwrap();
    for (name, bytes) in extra {
        let p = dir.path().join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(p, bytes).unwrap();
    }
    let c = scenec::compile(&path);
    let diags = c
        .render_diagnostics(false)
        .replace(&path.display().to_string(), "scene.xml");
    (diags, c.output)
}

/// Compiles text that must succeed; returns the IR text and the blob.
pub fn compile_ok(xml: &str) -> (String, scenec::Output) {
    let (d, out) = compile_text(xml, &[]);
    let out = out.unwrap_or_else(|| panic!("expected the scene to compile:\n{d}"));
    (d, out)
}

/// Compiles text that must fail; returns the rendered diagnostics.
pub fn compile_err(xml: &str) -> String {
    let (d, out) = compile_text(xml, &[]);
    assert!(
        out.is_none(),
        "expected an error, got none; diagnostics:\n{d}"
    );
    d
}
