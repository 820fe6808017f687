//! `kernel converge`: the CSV, the reference, the plot, the errors.

mod common;

use common::{kernel, s, stderr};
use std::path::{Path, PathBuf};

/// A grey floor lit by an area light above it, seen from above at an angle:
/// soft light, no fireflies, so the error falls steadily with spp.
fn scene_xml(renderer: &str, width: u32, height: u32) -> String {
    format!(
        r#"<scene>
  <camera eye="0 2 3" view="0 -2 -3" fov="45" width="{width}" height="{height}"/>
  {renderer}
  <light type="area" power="40">
    <triangleMesh>
      <polygon><vertex v="-0.5 2 -0.5"/> <vertex v="0.5 2 -0.5"/> <vertex v="0.5 2 0.5"/> <vertex v="-0.5 2 0.5"/></polygon>
    </triangleMesh>
  </light>
  <triangleMesh>
    <material><diffuse><albedo value="0.6 0.5 0.4"/></diffuse></material>
    <polygon><vertex v="-2 0 -2"/> <vertex v="-2 0 2"/> <vertex v="2 0 2"/> <vertex v="2 0 -2"/></polygon>
  </triangleMesh>
  <triangleMesh>
    <material><diffuse><albedo value="0.2 0.6 0.3"/></diffuse></material>
    <polygon><vertex v="-0.4 0.5 0"/> <vertex v="0.4 0.5 0"/> <vertex v="0.4 0.5 0.8"/> <vertex v="-0.4 0.5 0.8"/></polygon>
  </triangleMesh>
</scene>
"#
    )
}

const PATHTRACING: &str = r#"<renderer type="pathtracing" samplesPerPixel="4"/>"#;

/// Compiles `xml` into `dir/NAME.bin` with `scenec::compile`.
fn blob(dir: &Path, name: &str, xml: &str) -> PathBuf {
    let src = dir.join(format!("{name}.xml"));
    std::fs::write(&src, xml).unwrap();
    let c = scenec::compile(&src);
    let diags = c.render_diagnostics(false);
    let out = c
        .output
        .unwrap_or_else(|| panic!("scene must compile:\n{diags}"));
    let path = dir.join(format!("{name}.bin"));
    std::fs::write(&path, &out.blob).unwrap();
    path
}

struct Csv {
    header: String,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().to_string();
        let rows = lines
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect();
        Csv { header, rows }
    }

    fn column(&self, i: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[i].parse().unwrap()).collect()
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    let img = image::load_from_memory(&bytes).unwrap();
    assert_eq!((img.width(), img.height()), (900, 600));
    // Not a blank canvas: some pixels are neither white nor grey.
    let rgb = img.to_rgb8();
    assert!(rgb.pixels().any(|p| {
        let [r, g, b] = p.0;
        r.abs_diff(g) > 40 || g.abs_diff(b) > 40
    }));
}

#[test]
fn csv_rows_columns_made_reference_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), "floor", &scene_xml(PATHTRACING, 12, 8));
    let csv = dir.path().join("floor.csv");
    let plot = dir.path().join("floor.png");
    let o = kernel(&[
        "converge",
        s(&scene),
        "--spp",
        "4,1,2",
        "--reference-spp",
        "64",
        "--csv",
        s(&csv),
        "--plot",
        s(&plot),
        "--label",
        "floor-test",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = Csv::read(&csv);
    assert_eq!(c.header, "renderer,label,spp,seconds,rmse,relmse");
    assert_eq!(c.rows.len(), 3);
    for (row, spp) in c.rows.iter().zip(["1", "2", "4"]) {
        assert_eq!(row.len(), 6, "{row:?}");
        assert_eq!(row[0], "pathtracing");
        assert_eq!(row[1], "floor-test");
        assert_eq!(row[2], spp);
    }
    for col in 3..6 {
        assert!(c.column(col).iter().all(|v| v.is_finite() && *v > 0.0));
    }
    // The reference made internally is saved next to the CSV, and said so.
    let reference = dir.path().join("floor.reference.exr");
    assert!(
        stderr(&o).contains(&format!("wrote the reference to {}", reference.display())),
        "{}",
        stderr(&o)
    );
    let r = image::open(&reference).unwrap();
    assert_eq!((r.width(), r.height()), (12, 8));
    assert_png(&plot);
    assert_eq!(
        names(dir.path()),
        [
            "floor.bin",
            "floor.csv",
            "floor.png",
            "floor.reference.exr",
            "floor.xml"
        ]
    );
}

#[test]
fn error_falls_as_spp_grows() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), "floor", &scene_xml(PATHTRACING, 16, 12));
    let csv = dir.path().join("e.csv");
    let o = kernel(&[
        "converge",
        s(&scene),
        "--max-spp",
        "64",
        "--reference-spp",
        "2048",
        "--csv",
        s(&csv),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = Csv::read(&csv);
    let spp = c.column(2);
    assert_eq!(spp, [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0]);
    let (rmse, relmse) = (c.column(4), c.column(5));
    // Monte Carlo error ~ spp^-1/2: a factor 8 from 1 to 64 spp, at least 3 here.
    assert!(rmse[6] < rmse[0] / 3.0, "{rmse:?}");
    assert!(relmse[6] < relmse[0] / 9.0, "{relmse:?}");
    assert!(rmse[6] < rmse[3] && rmse[3] < rmse[0], "{rmse:?}");
    // The summary fits the slope.
    let o = kernel(&["converge", "plot", s(&csv)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8(o.stdout).unwrap();
    let line = table.lines().find(|l| l.starts_with("| floor |")).unwrap();
    let slope: f64 = line.split('|').nth(8).unwrap().trim().parse().unwrap();
    assert!((-0.9..-0.35).contains(&slope), "{table}");
}

#[test]
fn a_pfm_reference_of_the_same_render_gives_zero_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), "floor", &scene_xml(PATHTRACING, 10, 6));
    let reference = dir.path().join("ref.pfm");
    let o = kernel(&[
        s(&scene),
        "-o",
        s(&reference),
        "--spp",
        "4",
        "--seed",
        "5",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Same seed and spp: the same image bit for bit; CSV on stdout.
    let o = kernel(&[
        "converge",
        s(&scene),
        "--reference",
        s(&reference),
        "--spp",
        "1,4",
        "--seed",
        "5",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout.clone()).unwrap();
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert!(rows[0][4].parse::<f64>().unwrap() > 0.0);
    assert_eq!(rows[1][4].parse::<f64>().unwrap(), 0.0, "{out}");
    assert_eq!(rows[1][5].parse::<f64>().unwrap(), 0.0, "{out}");
    assert!(!stderr(&o).contains("wrote the reference"));
}

#[test]
fn a_reference_of_another_size_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), "floor", &scene_xml(PATHTRACING, 10, 6));
    let other = blob(dir.path(), "other", &scene_xml(PATHTRACING, 6, 10));
    let reference = dir.path().join("ref.exr");
    let o = kernel(&[s(&other), "-o", s(&reference), "--spp", "1", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = names(dir.path());
    let csv = dir.path().join("out.csv");
    let plot = dir.path().join("out.png");
    let o = kernel(&[
        "converge",
        s(&scene),
        "--reference",
        s(&reference),
        "--max-spp",
        "2",
        "--csv",
        s(&csv),
        "--plot",
        s(&plot),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.starts_with("error: "), "{e}");
    assert!(e.contains("the reference is 6x10 but"), "{e}");
    assert!(e.contains("renders 10x6"), "{e}");
    assert_eq!(names(dir.path()), before);
    // A missing or corrupt reference is bad input too.
    let bad = dir.path().join("bad.pfm");
    std::fs::write(&bad, b"PF\n10 6\n-1.0\n\0\0\0\0").unwrap();
    for r in [dir.path().join("missing.exr"), bad] {
        let o = kernel(&[
            "converge",
            s(&scene),
            "--reference",
            s(&r),
            "--csv",
            s(&csv),
        ]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).starts_with("error: "));
        assert!(!csv.exists());
    }
}

#[test]
fn append_and_plot_several_series() {
    let dir = tempfile::tempdir().unwrap();
    let pt = blob(dir.path(), "pt", &scene_xml(PATHTRACING, 8, 8));
    let rt = blob(
        dir.path(),
        "rt",
        &scene_xml(
            r#"<renderer type="recursiveRaytracing" maxDepth="2"/>"#,
            8,
            8,
        ),
    );
    let rc = blob(
        dir.path(),
        "rc",
        &scene_xml(r#"<renderer type="raycasting"/>"#, 8, 8),
    );
    let csv = dir.path().join("all.csv");
    let reference = dir.path().join("all.reference.exr");
    let run = |scene: &Path, extra: &[&str]| {
        let mut args = vec!["converge", s(scene), "--max-spp", "4", "--csv", s(&csv)];
        args.extend_from_slice(extra);
        let o = kernel(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    run(&pt, &["--reference-spp", "32"]);
    assert!(reference.exists());
    let r = s(&reference);
    run(&rt, &["--reference", r, "--append"]);
    let o = run(&rc, &["--reference", r, "--append"]);
    assert!(stderr(&o).contains("raycasting takes one sample per pixel"));
    // Again: the rows of (rt, recursiveRaytracing) are replaced, not doubled.
    run(&rt, &["--reference", r, "--append", "-q"]);
    let c = Csv::read(&csv);
    let series: Vec<(String, String)> = c
        .rows
        .iter()
        .map(|r| (r[0].clone(), r[1].clone()))
        .collect();
    let count = |renderer: &str| series.iter().filter(|s| s.0 == renderer).count();
    assert_eq!(count("pathtracing"), 3); // 1, 2, 4
    assert_eq!(count("recursiveRaytracing"), 3);
    assert_eq!(count("raycasting"), 1);
    assert_eq!(series.len(), 7);

    // Two CSVs on one plot, and the summary on stdout.
    let other = dir.path().join("other.csv");
    let o = kernel(&[
        "converge",
        s(&pt),
        "--spp",
        "1,8",
        "--reference",
        r,
        "--label",
        "pt-again",
        "--csv",
        s(&other),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plot = dir.path().join("both.png");
    let o = kernel(&[
        "converge",
        "plot",
        s(&csv),
        s(&other),
        "-o",
        s(&plot),
        "--x",
        "spp",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_png(&plot);
    let table = String::from_utf8(o.stdout).unwrap();
    assert_eq!(table.lines().count(), 2 + 4, "{table}");
    assert!(
        table.contains("| pt-again | pathtracing | 2 | 1–8 |"),
        "{table}"
    );
    assert!(table.contains("| rc | raycasting | 1 | 1 |"), "{table}");
}

#[test]
fn usage_errors_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let scene = blob(dir.path(), "floor", &scene_xml(PATHTRACING, 4, 4));
    let csv = dir.path().join("a.csv");
    let cases: Vec<Vec<String>> = vec![
        vec!["--plot".into(), s(&dir.path().join("p.jpg")).into()],
        vec!["--csv".into(), s(&dir.path().join("a.txt")).into()],
        vec!["--csv".into(), s(&dir.path().join("no/such/a.csv")).into()],
        vec!["--append".into()],
        vec!["--reference".into(), s(&dir.path().join("r.png")).into()],
        vec!["--spp".into(), "0".into()],
        vec!["--spp".into(), "4".into(), "--max-spp".into(), "8".into()],
        vec![
            "--label".into(),
            "a,b".into(),
            "--csv".into(),
            s(&csv).into(),
        ],
    ];
    for extra in cases {
        let mut args = vec!["converge", s(&scene)];
        args.extend(extra.iter().map(String::as_str));
        let o = kernel(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("error"), "{extra:?}: {}", stderr(&o));
    }
    assert_eq!(names(dir.path()), ["floor.bin", "floor.xml"]);
    // A CSV that is not one: bad input.
    std::fs::write(&csv, "hello\n").unwrap();
    let o = kernel(&["converge", "plot", s(&csv)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let o = kernel(&[
        "converge",
        s(&scene),
        "--spp",
        "1",
        "--csv",
        s(&csv),
        "--append",
        "--reference-spp",
        "2",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "hello\n");
    // --help documents the metrics and the design.
    let o = kernel(&["converge", "--help"]);
    let help = String::from_utf8(o.stdout).unwrap();
    for want in [
        "relmse",
        "(ref^2 + 1e-2)",
        "--append",
        "kernel converge plot",
    ] {
        assert!(help.contains(want), "{want}: {help}");
    }
}
