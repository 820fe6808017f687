//! The `scenec` command line: exit codes, atomic output, help.

use std::process::Command;

fn scenec() -> Command {
    Command::new(env!("CARGO_BIN_EXE_scenec"))
}

#[test]
fn a_failed_compile_writes_nothing_and_keeps_the_old_output() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.xml");
    std::fs::write(&scene, "<scene><camera fov=\"nan\"/></scene>").unwrap();
    let out = dir.path().join("bad.bin");
    std::fs::write(&out, b"old").unwrap();
    let r = scenec().arg(&scene).arg("-o").arg(&out).output().unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        2,
        "no temporary file left"
    );
}

#[test]
fn exit_codes_are_0_1_2() {
    let dir = tempfile::tempdir().unwrap();
    let ok = dir.path().join("ok.xml");
    std::fs::write(&ok, "<scene/>").unwrap();
    let r = scenec().arg(&ok).output().unwrap();
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(
        dir.path().join("ok.bin").exists(),
        "default output is the scene name with .bin"
    );
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(dir.path().join("ok.bin"))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o644, "the blob is readable like any output");
    }
    let r = scenec()
        .arg(dir.path().join("missing.xml"))
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("cannot read"));
    let r = scenec().arg("--no-such-flag").output().unwrap();
    assert_eq!(r.status.code(), Some(2));
    let r = scenec().arg("--help").output().unwrap();
    assert_eq!(r.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&r.stdout).contains("--emit"));
}

#[test]
fn emit_ir_prints_the_ir_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.xml");
    std::fs::write(
        &s,
        "<scene><renderer type=\"pathtracing\" samplesPerPixel=\"4\"/></scene>",
    )
    .unwrap();
    let r = scenec().arg(&s).args(["--emit", "ir"]).output().unwrap();
    assert_eq!(r.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&r.stdout).contains("renderer: pathtracing samplesPerPixel=4"));
    assert!(!dir.path().join("s.bin").exists());
    let r = scenec()
        .arg(&s)
        .arg("--timings")
        .arg("-o")
        .arg(dir.path().join("x.bin"))
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&r.stderr).contains("resolve"));
}

/// Compile once: an up-to-date output is left alone; a changed XML or a
/// changed input file (not a touched one) compiles again; `--force` always
/// compiles; a blob of another format version is never reused.
#[test]
fn up_to_date_outputs_are_not_compiled_again() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.xml");
    let obj = dir.path().join("m.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(
        &scene,
        r#"<scene><triangleMesh filename="m.obj"/><light type="point" position="0 0 1" power="1"/></scene>"#,
    )
    .unwrap();
    let out = dir.path().join("s.bin");
    let run = |extra: &[&str]| {
        let r = scenec()
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(0));
        String::from_utf8_lossy(&r.stderr).into_owned()
    };
    let compiled = |msg: &str| msg.contains("wrote ");
    assert!(compiled(&run(&[])), "first compile");
    let again = run(&[]);
    assert!(
        !compiled(&again) && again.contains("is up to date"),
        "{again}"
    );
    assert!(again.contains("the 1 file it reads"), "{again}");
    assert!(compiled(&run(&["--force"])));
    // A touched file with the same bytes: still up to date.
    let t = std::time::SystemTime::now() + std::time::Duration::from_secs(5);
    std::fs::File::options()
        .write(true)
        .open(&obj)
        .unwrap()
        .set_modified(t)
        .unwrap();
    assert!(run(&[]).contains("is up to date"));
    // Changed bytes of the same size: compiled again.
    std::fs::write(&obj, "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(compiled(&run(&[])));
    assert!(run(&[]).contains("is up to date"));
    // A changed scene: compiled again.
    let xml = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, xml.replace("power=\"1\"", "power=\"2\"")).unwrap();
    assert!(compiled(&run(&[])));
    // Another format version in the header: compiled again.
    let mut bytes = std::fs::read(&out).unwrap();
    bytes[8] ^= 0x7f;
    std::fs::write(&out, &bytes).unwrap();
    assert!(compiled(&run(&[])));
    // Other options: compiled again (the options are part of the hash).
    assert!(compiled(&run(&["--bvh-build", "fast"])));
    assert!(run(&["--bvh-build", "fast"]).contains("is up to date"));
    assert!(compiled(&run(&[])));
    // --emit always compiles (it prints the IR).
    let r = scenec()
        .arg(&scene)
        .args(["--emit", "ir"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&r.stdout).contains("features:"));
}
