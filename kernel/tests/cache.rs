//! `kernel scene.xml`: compile once into the cache directory, render many.

mod common;

use common::{kernel_in, stderr};
use std::path::Path;
use std::process::Command;

const SCENE: &str = r#"<scene>
  <camera eye="0 0 3" view="0 0 -1" width="12" height="8"/>
  <triangleMesh filename="m.obj"><material><diffuse/></material></triangleMesh>
  <light type="point" position="0 0 2" power="20"/>
</scene>"#;
const OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n";

fn entries(cache: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(cache)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn an_xml_scene_is_compiled_once_and_rendered_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let (xml, obj) = (dir.path().join("s.xml"), dir.path().join("m.obj"));
    std::fs::write(&xml, SCENE).unwrap();
    std::fs::write(&obj, OBJ).unwrap();
    let (s, png) = (xml.to_str().unwrap(), dir.path().join("o.png"));
    let p = png.to_str().unwrap();
    let render = |extra: &[&str]| {
        let mut args = vec![s, "-o", p, "--stats"];
        args.extend(extra);
        let o = kernel_in(&cache, &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        (stderr(&o), std::fs::read(&png).unwrap())
    };
    let (first, image) = render(&[]);
    assert!(first.contains("compiled into the cache"), "{first}");
    let names = entries(&cache);
    assert_eq!(names.len(), 2, "one blob and its stamp: {names:?}");
    assert!(names[0].ends_with(".bin") && names[1].ends_with(".bin.ok"));
    let (second, again) = render(&[]);
    assert!(
        second.contains("up to date in the cache (1 input file)"),
        "{second}"
    );
    assert!(second.contains("(trusted)"), "{second}");
    assert_eq!(image, again, "same blob, same seed, same image");
    // A changed input file: compiled again; --recompile always compiles.
    std::fs::write(&obj, "v -1 -1 0\nv 2 -1 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(render(&[]).0.contains("compiled into the cache"));
    assert!(render(&["--recompile"])
        .0
        .contains("compiled into the cache"));
    assert_eq!(entries(&cache).len(), 2);
    // --no-cache neither reads nor writes it.
    let other = dir.path().join("other-cache");
    let o = kernel_in(&other, &[s, "-o", p, "--no-cache"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("compiled in memory (--no-cache)"));
    assert!(!other.exists());
}

#[test]
fn a_damaged_cache_entry_is_compiled_again() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let xml = dir.path().join("s.xml");
    std::fs::write(&xml, SCENE).unwrap();
    std::fs::write(dir.path().join("m.obj"), OBJ).unwrap();
    let (s, p) = (xml.to_str().unwrap(), dir.path().join("o.pfm"));
    let args = [s, "-o", p.to_str().unwrap()];
    assert_eq!(kernel_in(&cache, &args).status.code(), Some(0));
    let bin = cache.join(
        entries(&cache)
            .into_iter()
            .find(|n| n.ends_with(".bin"))
            .unwrap(),
    );
    let mut bytes = std::fs::read(&bin).unwrap();
    let n = bytes.len();
    bytes[n - 1] ^= 0x55; // in the last section: its checksum no longer matches
    std::fs::write(&bin, &bytes).unwrap();
    let o = kernel_in(&cache, &args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot be used"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("compiled into the cache"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn scene_errors_exit_1_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let xml = dir.path().join("bad.xml");
    std::fs::write(&xml, r#"<scene><camera fov="400"/></scene>"#).unwrap();
    let out = dir.path().join("o.png");
    let o = kernel_in(
        &cache,
        &[xml.to_str().unwrap(), "-o", out.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("bad.xml:1:"), "{}", stderr(&o));
    assert!(!out.exists());
    assert!(entries(&cache).iter().all(|n| !n.ends_with(".bin")));
}

/// Two processes compiling the same scene at once both succeed and leave
/// one valid blob (each writes a temporary file and renames it).
#[test]
fn concurrent_compiles_of_one_scene_both_succeed() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let xml = dir.path().join("s.xml");
    std::fs::write(&xml, SCENE).unwrap();
    std::fs::write(dir.path().join("m.obj"), OBJ).unwrap();
    for round in 0..3 {
        let children: Vec<_> = (0..2)
            .map(|k| {
                let out = dir.path().join(format!("o{round}{k}.png"));
                Command::new(env!("CARGO_BIN_EXE_kernel"))
                    .env("KILN_CACHE_DIR", &cache)
                    .args([
                        xml.to_str().unwrap(),
                        "-o",
                        out.to_str().unwrap(),
                        "--recompile",
                    ])
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
        let names = entries(&cache);
        assert_eq!(names.len(), 2, "no temporary files left: {names:?}");
        let bin = cache.join(&names[0]);
        let bytes = std::fs::read(bin).unwrap();
        let buf = formats::AlignedBuf::new(&bytes);
        formats::Blob::parse(buf.as_bytes()).expect("one valid blob");
    }
}
