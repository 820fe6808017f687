//! `kernel trace`: exit codes, the JSON line, the hits file, thread-count
//! independence, on blobs built here with `kernel::testutil::SceneBuilder`.

mod common;

use common::{kernel, s, stderr, stdout};
use formats::{BvhNode, Triangle};
use kernel::testutil::SceneBuilder;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Triangles 0 and 1: the square [-1, 1]^2 at z = 0 (0 below the diagonal
/// x = y, 1 above it); triangle 2: a larger one at z = -1.
fn triangles() -> Vec<Triangle> {
    let tri = |v: [[f32; 3]; 3]| Triangle { v };
    vec![
        tri([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]),
        tri([[-1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]),
        tri([[-3.0, -3.0, -1.0], [3.0, -3.0, -1.0], [0.0, 3.0, -1.0]]),
    ]
}

/// The scene as a blob in `dir`: linear, or with a hand-made binary BVH
/// (root over a leaf with triangles 0-1 and a leaf with triangle 2).
fn blob(dir: &Path, bvh: bool) -> PathBuf {
    let mut b = SceneBuilder::new();
    b.mesh(&triangles(), 0);
    if bvh {
        let node = |min: [f32; 3], max: [f32; 3], index: u32, count: u32| BvhNode {
            min,
            index,
            max,
            count,
        };
        b.given_bvh(vec![
            node([-3.0, -3.0, -1.0], [3.0, 3.0, 0.0], 2, 0),
            node([-1.0, -1.0, 0.0], [1.0, 1.0, 0.0], 0, 2),
            node([-3.0, -3.0, -1.0], [3.0, 3.0, -1.0], 2, 1),
        ]);
    }
    b.camera.eye = [0.0, 0.0, 3.0];
    b.camera.fov_y_deg = 50.0;
    (b.camera.width, b.camera.height) = (8, 8);
    b.source = "trace.xml".into();
    b.content_hash = [0xcd; 32];
    let path = dir.join(if bvh { "bvh.bin" } else { "linear.bin" });
    std::fs::write(&path, b.finish()).unwrap();
    path
}

fn rays_file(dir: &Path, name: &str, rays: &[[f32; 6]]) -> PathBuf {
    let bytes: Vec<u8> = rays
        .iter()
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The hits file as (t, triangle) pairs.
fn read_hits(path: &Path) -> Vec<(f32, u32)> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len() % 8, 0);
    bytes
        .chunks_exact(8)
        .map(|c| {
            (
                f32::from_le_bytes(c[..4].try_into().unwrap()),
                u32::from_le_bytes(c[4..].try_into().unwrap()),
            )
        })
        .collect()
}

/// Parses the one JSON line: `{"rays":N,"hits":H,"seconds":S,"mrays_per_s":R}`.
fn json(o: &Output) -> (u64, u64, f64, f64) {
    let out = stdout(o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 1, "stdout: {out:?}");
    let line = lines[0];
    let body = line
        .strip_prefix('{')
        .and_then(|l| l.strip_suffix('}'))
        .unwrap_or_else(|| panic!("not a JSON object: {line}"));
    let fields: Vec<(&str, &str)> = body
        .split(',')
        .map(|kv| kv.split_once(':').unwrap())
        .collect();
    let keys: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
    assert_eq!(
        keys,
        ["\"rays\"", "\"hits\"", "\"seconds\"", "\"mrays_per_s\""],
        "{line}"
    );
    let num = |i: usize| -> f64 {
        let v = fields[i].1;
        assert!(
            v.chars().all(|c| c.is_ascii_digit() || c == '.'),
            "not a plain number: {v} in {line}"
        );
        v.parse().unwrap()
    };
    assert!(fields[0].1.chars().all(|c| c.is_ascii_digit()));
    assert!(fields[1].1.chars().all(|c| c.is_ascii_digit()));
    (num(0) as u64, num(1) as u64, num(2), num(3))
}

const MISS: (f32, u32) = (f32::INFINITY, u32::MAX);

/// Rays aimed at known triangles, with the expected (t, triangle).
fn aimed() -> Vec<([f32; 6], (f32, u32))> {
    vec![
        // Down onto triangle 0 (x > y) from z = 2.
        ([0.5, -0.5, 2.0, 0.0, 0.0, -1.0], (2.0, 0)),
        // Onto triangle 1 with a direction of length 2: t = 1.
        ([-0.5, 0.5, 2.0, 0.0, 0.0, -2.0], (1.0, 1)),
        // Outside the square, onto triangle 2 at z = -1.
        ([2.0, -2.0, 2.0, 0.0, 0.0, -1.0], (3.0, 2)),
        // Up from below: triangle 2 first.
        ([0.2, -0.6, -3.0, 0.0, 0.0, 1.0], (2.0, 2)),
        // Away from everything.
        ([0.0, 0.0, 2.0, 0.0, 0.0, 1.0], MISS),
        // Beside everything.
        ([5.0, 5.0, 2.0, 0.0, 0.0, -1.0], MISS),
        // A zero direction hits nothing.
        ([0.0, 0.0, 2.0, 0.0, 0.0, 0.0], MISS),
        // A slanted ray: from (0, -0.5, 1) along (0.25, 0, -1) to (0.25, -0.5, 0), t = 1.
        ([0.0, -0.5, 1.0, 0.25, 0.0, -1.0], (1.0, 0)),
    ]
}

/// Deterministic scattered rays (an LCG), many of them hitting.
fn scattered(n: usize) -> Vec<[f32; 6]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            [
                next() * 4.0,
                next() * 4.0,
                next() * 3.0,
                next(),
                next(),
                next(),
            ]
        })
        .collect()
}

#[test]
fn out_matches_the_triangles_aimed_at() {
    let dir = tempfile::tempdir().unwrap();
    let cases = aimed();
    let rays: Vec<[f32; 6]> = cases.iter().map(|c| c.0).collect();
    let rays = rays_file(dir.path(), "rays.bin", &rays);
    let expected_hits = cases.iter().filter(|c| c.1 != MISS).count() as u64;
    // The blob's own intersector, and (for the BVH blob) what the
    // renderer traces with: without the tree where the CPU has the lanes.
    for (bvh, own) in [(false, false), (true, true), (true, false)] {
        let scene = blob(dir.path(), bvh);
        for threads in ["1", "2"] {
            let hits = dir.path().join(format!("hits-{bvh}-{own}-{threads}.bin"));
            let mut args = vec![
                "trace",
                s(&scene),
                "--rays",
                s(&rays),
                "--threads",
                threads,
                "--out",
                s(&hits),
            ];
            if own {
                args.push("--blob-intersector");
            }
            let o = kernel(&args);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            let (n, h, secs, rate) = json(&o);
            assert_eq!((n, h), (cases.len() as u64, expected_hits));
            assert!(secs >= 0.0 && rate >= 0.0);
            let got = read_hits(&hits);
            assert_eq!(got.len(), cases.len());
            for (i, ((_, want), got)) in cases.iter().zip(&got).enumerate() {
                if *want == MISS {
                    assert_eq!(*got, MISS, "ray {i}");
                } else {
                    assert_eq!(got.1, want.1, "ray {i}: triangle");
                    assert!(
                        (got.0 - want.0).abs() < 1e-5,
                        "ray {i}: t {} not {}",
                        got.0,
                        want.0
                    );
                }
            }
            // The timing line names the intersector and the time to the first hit.
            let e = stderr(&o);
            let names: &[&str] = match (bvh, own) {
                (false, _) => &["linear"],
                (true, true) => &["bvh"],
                (true, false) => &["bvh", "flat"],
            };
            assert!(
                names
                    .iter()
                    .any(|n| e.starts_with(&format!("kernel trace: {n} closest-hit"))),
                "{e}"
            );
            assert!(e.contains("validate") && e.contains("first ray"), "{e}");
        }
    }
}

#[test]
fn any_hit_writes_zero_for_a_hit() {
    let dir = tempfile::tempdir().unwrap();
    let cases = aimed();
    let rays: Vec<[f32; 6]> = cases.iter().map(|c| c.0).collect();
    let rays = rays_file(dir.path(), "rays.bin", &rays);
    for bvh in [false, true] {
        let scene = blob(dir.path(), bvh);
        let hits = dir.path().join("any.bin");
        let o = kernel(&[
            "trace",
            s(&scene),
            "--rays",
            s(&rays),
            "--any-hit",
            "--out",
            s(&hits),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let (n, h, _, _) = json(&o);
        let want: Vec<(f32, u32)> = cases
            .iter()
            .map(|c| if c.1 == MISS { MISS } else { (0.0, u32::MAX) })
            .collect();
        assert_eq!(n as usize, cases.len());
        assert_eq!(h as usize, want.iter().filter(|w| **w != MISS).count());
        assert_eq!(read_hits(&hits), want);
        assert!(stderr(&o).contains(" any-hit "), "{}", stderr(&o));
    }
}

#[test]
fn same_hits_whatever_the_thread_count_intersector_and_mode() {
    let dir = tempfile::tempdir().unwrap();
    let rays = rays_file(dir.path(), "rays.bin", &scattered(5000));
    let mut outputs = vec![];
    for bvh in [false, true] {
        let scene = blob(dir.path(), bvh);
        for any in [false, true] {
            for (threads, mode) in [
                ("1", ""),
                ("2", ""),
                ("3", ""),
                ("1", "--one-at-a-time"),
                ("2", "--coherent"),
            ] {
                let hits = dir.path().join("h.bin");
                let mut args = vec!["trace", s(&scene), "--rays", s(&rays), "-q"];
                args.extend(["--threads", threads, "--out", s(&hits)]);
                if any {
                    args.push("--any-hit");
                }
                if !mode.is_empty() {
                    args.push(mode);
                }
                let o = kernel(&args);
                assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
                assert!(o.stderr.is_empty(), "-q prints nothing: {}", stderr(&o));
                let (n, h, _, _) = json(&o);
                assert_eq!(n, 5000);
                outputs.push((any, h, std::fs::read(&hits).unwrap()));
            }
        }
    }
    for any in [false, true] {
        let group: Vec<_> = outputs.iter().filter(|o| o.0 == any).collect();
        assert!(group.iter().all(|o| o.1 == group[0].1 && o.2 == group[0].2));
        assert!(
            group[0].1 > 300,
            "only {} hits: the test is too weak",
            group[0].1
        );
    }
    // No temporary files left beside the output.
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn bad_rays_files_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), true);
    let bad = dir.path().join("bad.bin");
    std::fs::write(&bad, vec![0u8; 24 * 3 + 5]).unwrap();
    let hits = dir.path().join("hits.bin");
    let o = kernel(&["trace", s(&scene), "--rays", s(&bad), "--out", s(&hits)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.starts_with(&format!(
            "error: {}: 77 bytes is not a whole number of rays",
            bad.display()
        )),
        "{e}"
    );
    assert!(stdout(&o).is_empty());
    assert!(!hits.exists());
    let nan = rays_file(
        dir.path(),
        "nan.bin",
        &[[0.0; 6], [0.0, 0.0, f32::INFINITY, 0.0, 0.0, 1.0]],
    );
    let o = kernel(&["trace", s(&scene), "--rays", s(&nan)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("ray 1 has a non-finite component"),
        "{}",
        stderr(&o)
    );
    let missing = dir.path().join("missing.bin");
    let o = kernel(&["trace", s(&scene), "--rays", s(&missing)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("missing.bin: cannot read the rays"),
        "{}",
        stderr(&o)
    );
    // An empty file is zero rays.
    let empty = rays_file(dir.path(), "empty.bin", &[]);
    let o = kernel(&["trace", s(&scene), "--rays", s(&empty), "--out", s(&hits)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&o).0, 0);
    assert!(stderr(&o).contains("first ray n/a"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&hits).unwrap(), b"");
}

#[test]
fn bad_blobs_exit_1_and_usage_errors_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let rays = rays_file(dir.path(), "rays.bin", &[[0.0, 0.0, 2.0, 0.0, 0.0, -1.0]]);
    let missing = dir.path().join("missing.bin");
    let o = kernel(&["trace", s(&missing), "--rays", s(&rays)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with(&format!(
            "error: {}: cannot read the blob",
            missing.display()
        )),
        "{}",
        stderr(&o)
    );
    let junk = dir.path().join("junk.bin");
    std::fs::write(&junk, b"<scene></scene>\n").unwrap();
    let o = kernel(&["trace", s(&junk), "--rays", s(&rays)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a kiln blob"), "{}", stderr(&o));
    // A rays file is not a blob either.
    let o = kernel(&["trace", s(&rays), "--rays", s(&rays)]);
    assert_eq!(o.status.code(), Some(1));

    let scene = blob(dir.path(), false);
    for args in [
        vec!["trace", s(&scene)],
        vec!["trace", "--rays", s(&rays)],
        vec!["trace", s(&scene), "--rays", s(&rays), "--threads", "0"],
        vec!["trace", s(&scene), "--rays", s(&rays), "--bogus"],
    ] {
        let o = kernel(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).is_empty());
    }
    let nowhere = dir.path().join("no/such/dir/hits.bin");
    let o = kernel(&["trace", s(&scene), "--rays", s(&rays), "--out", s(&nowhere)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("output directory does not exist"),
        "{}",
        stderr(&o)
    );
    // Writing onto a directory fails at the rename: bad output, no temporary left.
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let o = kernel(&["trace", s(&scene), "--rays", s(&rays), "--out", s(&sub)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot write the hits"),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::read_dir(dir.path()).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .ends_with(".tmp")));

    let o = kernel(&["trace", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = stdout(&o);
    assert!(
        help.contains("--any-hit") && help.contains("24 bytes per ray"),
        "{help}"
    );
}
