//! The `kernel` command line: exit codes, messages, outputs.

mod common;

use common::{kernel, stderr};
use formats::{Light, Renderer, Triangle};
use kernel::testutil::SceneBuilder;
use std::path::{Path, PathBuf};

/// A quad under a point light, as a blob file in `dir`: the square
/// [-1, 1]^2 at z = 0 (grey diffuse), a point light of power 50 at the eye
/// (0, 0, 3), a 50 degree camera on 24 x 16 pixels, content hash ab...ab.
fn blob(dir: &Path, renderer: Renderer) -> PathBuf {
    let mut b = SceneBuilder::new();
    let tri = |v: [[f32; 3]; 3]| Triangle { v };
    b.mesh(
        &[
            tri([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]),
            tri([[-1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]),
        ],
        0,
    );
    b.light(Light::Point {
        position: [0.0, 0.0, 3.0],
        power: [50.0; 3],
        attenuation: [0.0, 0.0, 1.0],
    });
    b.camera.eye = [0.0, 0.0, 3.0];
    b.camera.fov_y_deg = 50.0;
    (b.camera.width, b.camera.height) = (24, 16);
    b.renderer = renderer;
    b.source = "quad.xml".into();
    b.content_hash = [0xab; 32];
    let path = dir.join("quad.bin");
    std::fs::write(&path, b.finish()).unwrap();
    path
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn help_and_usage_errors() {
    let o = kernel(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = String::from_utf8_lossy(&o.stdout);
    for want in [
        "SCENE.bin",
        "--output",
        "--seed",
        "--threads",
        "--spp",
        "info",
        "Exit codes",
    ] {
        assert!(help.contains(want), "--help lacks {want}:\n{help}");
    }
    assert_eq!(kernel(&[]).status.code(), Some(2));
    assert_eq!(kernel(&["scene.bin"]).status.code(), Some(2));
    assert_eq!(kernel(&["info"]).status.code(), Some(2));
    assert_eq!(
        kernel(&["s.bin", "-o", "o.png", "--threads", "0"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        kernel(&["s.bin", "-o", "o.png", "--bogus"]).status.code(),
        Some(2)
    );
}

#[test]
fn bad_inputs_exit_1_with_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.png");
    let missing = dir.path().join("missing.bin");
    let o = kernel(&[s(&missing), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.starts_with(&format!(
            "error: {}: cannot read the blob",
            missing.display()
        )),
        "{e}"
    );
    let junk = dir.path().join("junk.bin");
    std::fs::write(&junk, b"<scene></scene>\n").unwrap();
    let o = kernel(&[s(&junk), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("junk.bin: not a kiln blob"),
        "{}",
        stderr(&o)
    );
    let o = kernel(&["info", s(&junk)]);
    assert_eq!(o.status.code(), Some(1));
    // Truncated.
    let good = std::fs::read(blob(dir.path(), Renderer::Raycasting)).unwrap();
    let cut = dir.path().join("cut.bin");
    std::fs::write(&cut, &good[..good.len() / 2]).unwrap();
    let o = kernel(&[s(&cut), "-o", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("truncated"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn renders_png_exr_pfm_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), Renderer::Raycasting);
    for ext in ["png", "exr", "pfm"] {
        let out = dir.path().join(format!("o.{ext}"));
        let o = kernel(&[s(&scene), "-o", s(&out)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(out.is_file());
        let e = stderr(&o);
        assert!(e.contains("24x16") && e.contains("Mrays/s"), "{e}");
    }
    let o = kernel(&[
        s(&scene),
        "-o",
        s(&dir.path().join("q.png")),
        "--quiet",
        "--stats",
    ]);
    assert!(
        stderr(&o).contains("camera rays      384"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn output_name_problems_are_usage_errors_found_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), Renderer::Raycasting);
    let o = kernel(&[s(&scene), "-o", s(&dir.path().join("o.jpg"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown output format"));
    let o = kernel(&[s(&scene), "-o", s(&dir.path().join("nope/o.png"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("output directory does not exist"));
}

#[test]
fn same_image_whatever_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), Renderer::Raycasting);
    let a = dir.path().join("a.pfm");
    let b = dir.path().join("b.pfm");
    assert!(
        kernel(&[s(&scene), "-o", s(&a), "--threads", "1", "--seed", "9"])
            .status
            .success()
    );
    assert!(
        kernel(&[s(&scene), "-o", s(&b), "--threads", "2", "--seed", "9"])
            .status
            .success()
    );
    assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
}

#[test]
fn info_summarises_the_blob() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), Renderer::Raycasting);
    let o = kernel(&["info", s(&scene)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let version = format!("version {}", formats::VERSION);
    for want in [
        &version,
        "abababab",
        "diffuse, point-light",
        "triangles    2",
        "renderer     raycasting",
        "24x16",
    ] {
        assert!(text.contains(want), "info lacks {want}:\n{text}");
    }
}

#[test]
fn path_tracing_gives_the_same_bytes_at_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    for renderer in [
        Renderer::Pathtracing {
            samples_per_pixel: 4,
            direct_only: false,
        },
        Renderer::Pathtracing {
            samples_per_pixel: 4,
            direct_only: true,
        },
        Renderer::RecursiveRaytracing {
            max_depth: 3,
            samples_per_pixel: 2,
        },
    ] {
        let scene = blob(dir.path(), renderer);
        let mut images = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.path().join(format!("o{threads}.pfm"));
            let o = kernel(&[
                s(&scene),
                "-o",
                s(&out),
                "--threads",
                threads,
                "--spp",
                "3",
                "--seed",
                "9",
                "--stats",
            ]);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            assert!(stderr(&o).contains("camera rays"), "{}", stderr(&o));
            images.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(images[0], images[1], "{renderer:?}");
    }
}
