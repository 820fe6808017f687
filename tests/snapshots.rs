//! Data-driven tests (as naga's): every scene in `scenes/` and every case in
//! `tests/in/ok/` compiles, and its IR (plus any warnings) is snapshotted;
//! every case in `tests/in/err/` fails, and its rendered diagnostics are
//! snapshotted.

use kiln_tests::{compile, stem, xml_files};

fn check_ok(dir: &str, prefix: &str) {
    let files = xml_files(dir);
    assert!(!files.is_empty(), "no scenes in {dir}");
    for f in files {
        let (diags, out) = compile(&f);
        let out = out.unwrap_or_else(|| panic!("{} should compile:\n{diags}", f.display()));
        let text = if diags.is_empty() {
            out.ir_text
        } else {
            format!("{}\n--- diagnostics ---\n{diags}", out.ir_text)
        };
        insta::assert_snapshot!(format!("{prefix}{}", stem(&f)), text);
    }
}

#[test]
fn example_scenes_compile() {
    check_ok("scenes", "scene-");
}

#[test]
fn ok_cases_compile() {
    check_ok("tests/in/ok", "ok-");
}

#[test]
fn err_cases_fail_with_located_messages() {
    let files = xml_files("tests/in/err");
    assert!(files.len() >= 25, "only {} error cases", files.len());
    for f in files {
        let (diags, out) = compile(&f);
        assert!(
            out.is_none(),
            "{} should fail, compiled instead:\n{diags}",
            f.display()
        );
        assert!(
            diags.contains("error"),
            "{}: no error in\n{diags}",
            f.display()
        );
        insta::assert_snapshot!(format!("err-{}", stem(&f)), diags);
    }
}
