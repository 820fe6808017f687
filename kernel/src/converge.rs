//! `kernel converge`: what accuracy costs in time.
//!
//! Renders one scene at increasing samples per pixel (each level a separate
//! render with its own timing and the same seed), compares every image with
//! a reference and writes a CSV with the columns [`CSV_HEADER`]:
//!
//! - `seconds`: the wall time of the render proper ([`RenderOutput::elapsed`]:
//!   not loading the blob, building the scene or writing files);
//! - `rmse`: the root of the mean over pixels and channels of `(x - ref)^2`;
//! - `relmse`: the relative MSE of the denoising literature, the mean over
//!   pixels and channels of `(x - ref)^2 / (ref^2 + 1e-2)`.
//!
//! The plot is the error against time, log-log, one series per
//! (label, renderer) of the CSV, with a slope -1/2 guide line (the RMSE of an
//! unbiased Monte Carlo estimate falls as `spp^-1/2`). `kernel converge plot`
//! draws any number of CSVs on one plot and prints a summary of each series
//! with its least-squares log-log slope against spp.
//!
//! The reference is an EXR or PFM image (the only images the kernel ever
//! reads), or, without `--reference`, a render of the same scene at
//! `--reference-spp` samples saved as EXR next to the CSV.
//!
//! [`RenderOutput::elapsed`]: crate::render::RenderOutput::elapsed

use crate::film::Image;
use crate::render::{RenderOptions, RenderOutput};
use formats::Renderer;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The CSV's first line.
pub const CSV_HEADER: &str = "renderer,label,spp,seconds,rmse,relmse";

/// The `epsilon` of the relative MSE: `(x - ref)^2 / (ref^2 + RELMSE_EPS)`.
pub const RELMSE_EPS: f64 = 1e-2;

/// The embedded font of the plots (DejaVu Sans, see `kernel/assets/`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const AFTER_HELP: &str = "\
Errors, per level, against the reference:
  rmse    sqrt(mean over pixels and channels of (x - ref)^2)
  relmse  mean over pixels and channels of (x - ref)^2 / (ref^2 + 1e-2)
          (the relative MSE of the denoising literature)
  seconds the render proper: not loading, scene setup or writing

CSV columns: renderer,label,spp,seconds,rmse,relmse (one row per level).
Without --csv the CSV goes to stdout.

Reference: --reference reads an EXR or PFM image (the kernel reads images for
converge references only); it must have the scene's width and height. Without
it, the scene is first rendered at --reference-spp with its own renderer and
another seed (--reference-seed, default S + 1, so its noise is independent of
the levels': the measured MSE is the level's plus the reference's), and saved
as EXR next to the CSV (OUT.csv -> OUT.reference.exr), else next to the plot,
else next to the scene (SCENE.reference.exr), or at --save-reference.
A biased renderer (raycasting, recursiveRaytracing) measured against its own
reference shows only its noise: pass a pathtracing reference to see its bias.
raycasting takes one sample per pixel, so it gives one level.

Several renderers or settings on one plot: run each with the same --csv and
--append (rows of the same label and renderer are replaced, others kept), or
write one CSV each and draw them together with `kernel converge plot`.

Examples:
  kernel converge box.bin --max-spp 64 --csv box.csv --plot box.png
  kernel converge box-rt.bin --reference box.reference.exr --csv box.csv --append --label rt
  kernel converge plot box.csv glossy.csv -o both.png

Exit codes: 0 success, 1 bad input (blob, reference, CSV), 2 bad usage.";

/// `kernel converge`: render at increasing spp and measure the error.
#[derive(clap::Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = AFTER_HELP
)]
pub struct ConvergeArgs {
    #[command(subcommand)]
    pub command: Option<ConvergeCommand>,

    /// The compiled scene.
    #[arg(value_name = "SCENE.bin", required = true)]
    pub scene: Option<PathBuf>,

    /// The reference image (.exr or .pfm, linear) [default: render one].
    #[arg(long, value_name = "REF.exr|REF.pfm")]
    pub reference: Option<PathBuf>,

    /// Samples per pixel of each level, comma-separated (e.g. 1,4,16).
    #[arg(long, value_name = "LIST", value_delimiter = ',', conflicts_with = "max_spp",
          value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub spp: Option<Vec<u32>>,

    /// Levels 1, 2, 4, ... up to N (N itself included).
    #[arg(long, value_name = "N", default_value_t = 256,
          value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub max_spp: u32,

    /// Samples per pixel of the reference made without --reference
    /// [default: 16 x the largest level].
    #[arg(long, value_name = "N", conflicts_with = "reference",
          value_parser = clap::value_parser!(u32).range(1..=1048576))]
    pub reference_spp: Option<u32>,

    /// Seed of the reference made without --reference [default: S + 1, so
    /// that it is independent of the levels].
    #[arg(long, value_name = "S", conflicts_with = "reference")]
    pub reference_seed: Option<u64>,

    /// Where to save the reference made without --reference (.exr).
    #[arg(long, value_name = "REF.exr", conflicts_with = "reference")]
    pub save_reference: Option<PathBuf>,

    /// Seed of every render (the same for all levels).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,

    /// Render threads [default: one per core].
    #[arg(long, value_name = "T", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub threads: Option<u32>,

    /// The CSV to write [default: stdout].
    #[arg(long, value_name = "OUT.csv")]
    pub csv: Option<PathBuf>,

    /// Keep the rows already in --csv (other labels or renderers).
    #[arg(long, requires = "csv")]
    pub append: bool,

    /// Draw error against time (every series of the CSV) into this PNG.
    #[arg(long, value_name = "OUT.png")]
    pub plot: Option<PathBuf>,

    /// The series name in the CSV and the legend [default: the scene's file stem].
    #[arg(long, value_name = "NAME")]
    pub label: Option<String>,

    /// No per-level lines on stderr (warnings and errors still).
    #[arg(short, long)]
    pub quiet: bool,

    /// Render with the blob's own intersector (its BVH) even on scenes of
    /// at most 32 triangles, which are otherwise traced without their tree
    /// (the same images; for timing).
    #[arg(long)]
    pub blob_intersector: bool,
}

#[derive(clap::Subcommand, Debug)]
pub enum ConvergeCommand {
    /// Draw the series of one or more converge CSVs on one plot and print a
    /// Markdown summary of each series (levels, last error, log-log slopes
    /// fitted by least squares) to stdout.
    #[command(
        after_help = "Slopes: least squares of ln(error) against ln(spp) (and ln(seconds)) over a\n\
                      series' levels; -1/2 for the RMSE (-1 for the relative MSE) of an unbiased\n\
                      renderer. A series of one level has no slope.\n\n\
                      Exit codes: 0 success, 1 bad input (a CSV), 2 bad usage."
    )]
    Plot(PlotArgs),
}

/// `kernel converge plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// CSVs written by `kernel converge`.
    #[arg(value_name = "CSV", required = true, num_args = 1..)]
    pub csv: Vec<PathBuf>,
    /// The PNG to draw [default: only print the summary].
    #[arg(short, long, value_name = "OUT.png")]
    pub output: Option<PathBuf>,
    /// The x axis: render time or samples per pixel.
    #[arg(long, value_enum, default_value_t = XAxis::Seconds)]
    pub x: XAxis,
    /// The error on the y axis.
    #[arg(long, value_enum, default_value_t = Metric::Rmse)]
    pub metric: Metric,
    /// The plot's title.
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,
}

/// The x axis of a plot.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum XAxis {
    Seconds,
    Spp,
}

/// The error drawn.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Rmse,
    Relmse,
}

/// Why `kernel converge` failed: the message and the exit code.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    /// 1 bad input, 2 bad usage.
    pub code: u8,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Failure {}

fn input(message: impl std::fmt::Display) -> Failure {
    Failure {
        message: message.to_string(),
        code: 1,
    }
}

fn usage(message: impl std::fmt::Display) -> Failure {
    Failure {
        message: message.to_string(),
        code: 2,
    }
}

/// One level of one series.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub renderer: String,
    pub label: String,
    pub spp: u32,
    pub seconds: f64,
    pub rmse: f64,
    pub relmse: f64,
}

/// The errors of an image against a reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors {
    pub rmse: f64,
    pub relmse: f64,
}

/// RMSE and relative MSE of `image` against `reference` (same size).
pub fn compare(image: &Image, reference: &Image) -> Result<Errors, String> {
    if (image.width, image.height) != (reference.width, reference.height) {
        return Err(format!(
            "the reference is {}x{} but the image is {}x{}",
            reference.width, reference.height, image.width, image.height
        ));
    }
    let (mut se, mut rel) = (0.0f64, 0.0f64);
    for (p, r) in image.pixels.iter().zip(&reference.pixels) {
        for c in 0..3 {
            let (x, y) = (p[c] as f64, r[c] as f64);
            let d2 = (x - y) * (x - y);
            se += d2;
            rel += d2 / (y * y + RELMSE_EPS);
        }
    }
    let n = (3 * image.pixels.len()).max(1) as f64;
    Ok(Errors {
        rmse: (se / n).sqrt(),
        relmse: rel / n,
    })
}

/// Reads a reference image: `.exr` (through the `image` crate) or `.pfm`
/// (colour `PF` or grey `Pf`, either byte order). Non-finite values are an
/// error.
pub fn read_reference(path: &Path) -> Result<Image, Failure> {
    let image = match extension(path).as_deref() {
        Some("pfm") => {
            let bytes = std::fs::read(path)
                .map_err(|e| input(format_args!("{}: cannot read: {e}", path.display())))?;
            read_pfm(&bytes).map_err(|e| input(format_args!("{}: {e}", path.display())))?
        }
        Some("exr") => {
            let img = image::ImageReader::open(path)
                .map_err(|e| input(format_args!("{}: cannot read: {e}", path.display())))?
                .with_guessed_format()
                .map_err(|e| input(format_args!("{}: cannot read: {e}", path.display())))?
                .decode()
                .map_err(|e| input(format_args!("{}: not a readable EXR: {e}", path.display())))?
                .to_rgb32f();
            let (width, height) = img.dimensions();
            Image {
                width,
                height,
                pixels: img.pixels().map(|p| p.0).collect(),
            }
        }
        _ => {
            return Err(usage(format_args!(
                "{}: unknown reference format (use .exr or .pfm)",
                path.display()
            )))
        }
    };
    if image.pixels.iter().flatten().any(|v| !v.is_finite()) {
        return Err(input(format_args!(
            "{}: the reference has NaN or infinite values",
            path.display()
        )));
    }
    Ok(image)
}

/// Decodes a portable float map: `PF` (RGB) or `Pf` (grey), width, height,
/// scale (negative: little-endian), one whitespace byte, then rows from the
/// bottom up.
pub fn read_pfm(bytes: &[u8]) -> Result<Image, String> {
    let mut pos = 0;
    let mut token = || -> Result<String, String> {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos || pos - start > 32 {
            return Err("not a PFM file (bad header)".into());
        }
        Ok(String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let channels = match token()?.as_str() {
        "PF" => 3,
        "Pf" => 1,
        _ => return Err("not a PFM file (it must start with PF or Pf)".into()),
    };
    let dim = |t: String| -> Result<u32, String> {
        t.parse::<u32>()
            .ok()
            .filter(|&d| d > 0 && d <= 1 << 16)
            .ok_or_else(|| format!("not a PFM file (bad dimension {t:?})"))
    };
    let width = dim(token()?)?;
    let height = dim(token()?)?;
    let scale_token = token()?;
    let scale: f32 = scale_token
        .parse()
        .ok()
        .filter(|s: &f32| s.is_finite() && *s != 0.0)
        .ok_or_else(|| format!("not a PFM file (bad scale {scale_token:?})"))?;
    // Exactly one whitespace byte ends the header.
    if pos >= bytes.len() || !bytes[pos].is_ascii_whitespace() {
        return Err("truncated PFM file (no data)".into());
    }
    pos += 1;
    let n = width as usize * height as usize * channels;
    let data = &bytes[pos..];
    if data.len() != 4 * n {
        return Err(format!(
            "PFM data is {} bytes, {width}x{height}x{channels} floats need {}",
            data.len(),
            4 * n
        ));
    }
    let value = |i: usize| {
        let b: [u8; 4] = data[4 * i..4 * i + 4].try_into().unwrap();
        if scale < 0.0 {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let mut image = Image::new(width, height);
    for row in 0..height {
        let y = height - 1 - row;
        for x in 0..width {
            let i = (row as usize * width as usize + x as usize) * channels;
            let v = if channels == 3 {
                [value(i), value(i + 1), value(i + 2)]
            } else {
                [value(i); 3]
            };
            image.set(x, y, v);
        }
    }
    Ok(image)
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// The levels: the `--spp` list sorted without duplicates, or 1, 2, 4, ...
/// up to `max` with `max` itself last.
pub fn levels(list: Option<&[u32]>, max: u32) -> Vec<u32> {
    let mut v: Vec<u32> = match list {
        Some(l) => l.to_vec(),
        None => std::iter::successors(Some(1u32), |&s| s.checked_mul(2))
            .take_while(|&s| s < max)
            .chain([max])
            .collect(),
    };
    v.sort_unstable();
    v.dedup();
    v
}

/// Formats rows as CSV, header first.
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{:.6},{:e},{:e}",
            r.renderer, r.label, r.spp, r.seconds, r.rmse, r.relmse
        );
    }
    s
}

/// Parses a CSV written by [`to_csv`]; `name` is for messages.
pub fn parse_csv(text: &str, name: &str) -> Result<Vec<Row>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim_end() == CSV_HEADER => {}
        _ => {
            return Err(format!(
                "{name}: not a converge CSV (the first line must be `{CSV_HEADER}`)"
            ))
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let line = line.trim_end();
        if line.is_empty() {
            continue;
        }
        let bad = |what: &str| format!("{name}:{}: {what}", i + 1);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 6 {
            return Err(bad("expected 6 comma-separated fields"));
        }
        let num = |s: &str, what: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v >= 0.0)
                .ok_or_else(|| bad(&format!("bad {what} {s:?}")))
        };
        rows.push(Row {
            renderer: f[0].to_string(),
            label: f[1].to_string(),
            spp: f[2]
                .parse()
                .map_err(|_| bad(&format!("bad spp {:?}", f[2])))?,
            seconds: num(f[3], "seconds")?,
            rmse: num(f[4], "rmse")?,
            relmse: num(f[5], "relmse")?,
        });
    }
    Ok(rows)
}

fn read_csv(path: &Path) -> Result<Vec<Row>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| input(format_args!("{}: cannot read: {e}", path.display())))?;
    parse_csv(&text, &path.display().to_string()).map_err(input)
}

/// A series: the rows of one (label, renderer), in CSV order.
pub struct Series<'a> {
    pub label: &'a str,
    pub renderer: &'a str,
    pub rows: Vec<&'a Row>,
}

impl Series<'_> {
    /// The legend's name.
    pub fn name(&self) -> String {
        if self.label == self.renderer {
            self.label.to_string()
        } else {
            format!("{} ({})", self.label, self.renderer)
        }
    }
}

/// The series of `rows`, in order of first appearance.
pub fn series(rows: &[Row]) -> Vec<Series<'_>> {
    let mut out: Vec<Series> = Vec::new();
    for r in rows {
        match out
            .iter_mut()
            .find(|s| s.label == r.label && s.renderer == r.renderer)
        {
            Some(s) => s.rows.push(r),
            None => out.push(Series {
                label: &r.label,
                renderer: &r.renderer,
                rows: vec![r],
            }),
        }
    }
    out
}

/// The least-squares slope of `ln y` against `ln x` over the points with
/// both positive; `None` with fewer than two distinct `x`.
pub fn loglog_slope(points: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|&(x, y)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return None;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 1e-12).then(|| sxy / sxx)
}

fn slope_text(s: Option<f64>) -> String {
    s.map_or_else(|| "—".to_string(), |s| format!("{s:.2}"))
}

/// A Markdown table summarising each series: levels, the last level's time
/// and errors, and the log-log slopes.
pub fn summary(rows: &[Row]) -> String {
    let mut s = String::from(
        "| series | renderer | levels | spp | seconds (last) | RMSE (last) | relMSE (last) \
         | slope RMSE/spp | slope relMSE/spp | slope RMSE/time |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for se in series(rows) {
        let first = se.rows[0];
        let last = se.rows[se.rows.len() - 1];
        let spp = if first.spp == last.spp {
            first.spp.to_string()
        } else {
            format!("{}–{}", first.spp, last.spp)
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.3} | {:.4e} | {:.4e} | {} | {} | {} |",
            se.label,
            se.renderer,
            se.rows.len(),
            spp,
            last.seconds,
            last.rmse,
            last.relmse,
            slope_text(loglog_slope(se.rows.iter().map(|r| (r.spp as f64, r.rmse)))),
            slope_text(loglog_slope(
                se.rows.iter().map(|r| (r.spp as f64, r.relmse))
            )),
            slope_text(loglog_slope(se.rows.iter().map(|r| (r.seconds, r.rmse)))),
        );
    }
    s
}

fn check_output(path: &Path, ext: &str, what: &str) -> Result<(), Failure> {
    if extension(path).as_deref() != Some(ext) {
        return Err(usage(format_args!(
            "{}: the {what} must be a .{ext} file",
            path.display()
        )));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            return Err(usage(format_args!(
                "{}: output directory does not exist",
                dir.display()
            )));
        }
    }
    if path.is_dir() {
        return Err(usage(format_args!("{}: is a directory", path.display())));
    }
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<(), Failure> {
    let io = |e: std::io::Error| input(format_args!("{}: cannot write: {e}", path.display()));
    crate::film::write_atomically(path, &io, |f| f.write_all(text.as_bytes()).map_err(io))
}

/// Where the reference made without `--reference` goes.
fn reference_path(a: &ConvergeArgs, scene: &Path) -> PathBuf {
    if let Some(p) = &a.save_reference {
        return p.clone();
    }
    let beside = a.csv.as_ref().or(a.plot.as_ref()).map_or(scene, |p| p);
    beside.with_extension("reference.exr")
}

/// Runs `kernel converge` (or `kernel converge plot`).
pub fn run(a: &ConvergeArgs) -> Result<(), Failure> {
    if let Some(ConvergeCommand::Plot(p)) = &a.command {
        return run_plot(p);
    }
    let Some(scene) = a.scene.as_deref() else {
        return Err(usage("expected `kernel converge SCENE.bin ...`"));
    };
    // Usage errors first, before any work.
    if let Some(csv) = &a.csv {
        check_output(csv, "csv", "CSV")?;
    }
    if let Some(plot) = &a.plot {
        check_output(plot, "png", "plot")?;
    }
    if let Some(label) = &a.label {
        if label.is_empty() || label.contains([',', '\n', '\r', '"']) {
            return Err(usage(format_args!(
                "--label {label:?}: a label must be non-empty, without commas, quotes or newlines"
            )));
        }
    }
    if let Some(r) = &a.reference {
        if !matches!(extension(r).as_deref(), Some("exr" | "pfm")) {
            return Err(usage(format_args!(
                "{}: unknown reference format (use .exr or .pfm)",
                r.display()
            )));
        }
    }
    let save_ref = a.reference.is_none().then(|| reference_path(a, scene));
    if let Some(p) = &save_ref {
        check_output(p, "exr", "saved reference")?;
    }
    let mut levels = levels(a.spp.as_deref(), a.max_spp);

    // Then the inputs: blob, reference, the CSV appended to.
    let file = crate::load::open(scene).map_err(input)?;
    let blob = file.parse().map_err(input)?;
    let (w, h) = (blob.manifest.camera.width, blob.manifest.camera.height);
    let reference = match &a.reference {
        Some(r) => {
            let img = read_reference(r)?;
            if (img.width, img.height) != (w, h) {
                return Err(input(format_args!(
                    "{}: the reference is {}x{} but {} renders {w}x{h}",
                    r.display(),
                    img.width,
                    img.height,
                    scene.display()
                )));
            }
            Some(img)
        }
        None => None,
    };
    let mut kept = match &a.csv {
        Some(csv) if a.append && csv.exists() => read_csv(csv)?,
        _ => Vec::new(),
    };
    let renderer = crate::render::renderer_name(&blob.manifest.renderer);
    let label = a.label.clone().unwrap_or_else(|| {
        scene.file_stem().map_or("scene".into(), |s| {
            s.to_string_lossy().replace([',', '"'], "_")
        })
    });
    if matches!(blob.manifest.renderer, Renderer::Raycasting) && levels != [1] {
        eprintln!(
            "warning: raycasting takes one sample per pixel (it ignores --spp): one level, 1 spp"
        );
        levels = vec![1];
    }
    let max_level = *levels.last().unwrap_or(&1);
    let opts = |spp: u32, seed: u64| RenderOptions {
        seed,
        threads: a.threads.map(|n| n as usize),
        spp: Some(spp),
        progress: false,
        blob_intersector: a.blob_intersector,
        ..RenderOptions::default()
    };
    let render = |spp: u32, seed: u64| -> Result<RenderOutput, Failure> {
        let out = crate::render::render(&blob, &opts(spp, seed))
            .map_err(|e| input(format_args!("{}: {e}", scene.display())))?;
        for w in &out.warnings {
            if !w.starts_with("--spp is ignored") {
                eprintln!("warning: {w}");
            }
        }
        Ok(out)
    };

    let (reference, made) = match reference {
        Some(r) => (r, false),
        None => {
            let spp = a
                .reference_spp
                .unwrap_or_else(|| max_level.saturating_mul(16).min(1 << 20));
            if spp <= max_level {
                eprintln!(
                    "warning: the reference ({spp} spp) takes no more samples than the largest level ({max_level} spp)"
                );
            }
            if !matches!(blob.manifest.renderer, Renderer::Pathtracing { .. }) {
                eprintln!(
                    "warning: the reference is {renderer}'s own image: the error shows its noise, not its bias (pass --reference from a pathtracing render)"
                );
            }
            let seed = a.reference_seed.unwrap_or(a.seed.wrapping_add(1));
            let out = render(spp, seed)?;
            if !a.quiet {
                eprintln!(
                    "converge: reference {renderer} at {} spp (seed {seed}) in {:.3} s",
                    out.spp,
                    out.elapsed.as_secs_f64()
                );
            }
            (out.image, true)
        }
    };

    let mut rows = Vec::new();
    for &spp in &levels {
        let out = render(spp, a.seed)?;
        let e = compare(&out.image, &reference).map_err(input)?;
        let row = Row {
            renderer: renderer.to_string(),
            label: label.clone(),
            spp: out.spp,
            seconds: out.elapsed.as_secs_f64(),
            rmse: e.rmse,
            relmse: e.relmse,
        };
        if !a.quiet {
            eprintln!(
                "converge: {renderer} {:>5} spp in {:>8.3} s: RMSE {:.4e}, relMSE {:.4e}",
                row.spp, row.seconds, row.rmse, row.relmse
            );
        }
        rows.push(row);
    }
    if !a.quiet {
        if let Some(s) = loglog_slope(rows.iter().map(|r| (r.spp as f64, r.rmse))) {
            eprintln!(
                "converge: log-log slope of RMSE against spp {s:.3} (least squares over {} levels; -0.5 for unbiased Monte Carlo)",
                rows.len()
            );
        }
    }

    // Every output at the end, each atomically.
    let before = kept.len();
    kept.retain(|r| !(r.label == label && r.renderer == renderer));
    if kept.len() != before && !a.quiet {
        eprintln!(
            "converge: replaced {} earlier rows of {label} ({renderer})",
            before - kept.len()
        );
    }
    kept.extend(rows);
    let all = kept;
    if made {
        let path = save_ref.as_deref().expect("a reference path");
        crate::film::write(&reference, path).map_err(|e| Failure {
            message: e.to_string(),
            code: e.exit_code() as u8,
        })?;
        eprintln!("converge: wrote the reference to {}", path.display());
    }
    let csv = to_csv(&all);
    match &a.csv {
        Some(p) => {
            write_text(p, &csv)?;
            if !a.quiet {
                eprintln!("converge: wrote {}", p.display());
            }
        }
        None => print!("{csv}"),
    }
    if let Some(p) = &a.plot {
        plot(&all, p, XAxis::Seconds, Metric::Rmse, None)?;
        if !a.quiet {
            eprintln!("converge: wrote {}", p.display());
        }
    }
    Ok(())
}

fn run_plot(p: &PlotArgs) -> Result<(), Failure> {
    if let Some(out) = &p.output {
        check_output(out, "png", "plot")?;
    }
    let mut rows = Vec::new();
    for csv in &p.csv {
        rows.extend(read_csv(csv)?);
    }
    if rows.is_empty() {
        return Err(input("the CSVs have no rows"));
    }
    if let Some(out) = &p.output {
        plot(&rows, out, p.x, p.metric, p.title.as_deref())?;
    }
    print!("{}", summary(&rows));
    Ok(())
}

const COLORS: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (148, 103, 189),
    (255, 127, 14),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
];

/// A tick label: plain decimals from 0.01 to 10000, else scientific.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        String::new()
    } else if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// Ticks of a log axis over `[lo, hi]` (log10 values): labelled ones at 1,
/// 2 and 5 times a power of ten (only the powers over more than three
/// decades), unlabelled grid lines at the other integers times a power.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    let labelled: &[u32] = if hi - lo > 3.0 { &[1] } else { &[1, 2, 5] };
    for e in lo.floor() as i32..=hi.ceil() as i32 {
        for m in 1..10u32 {
            let v = e as f64 + (m as f64).log10();
            if v < lo || v > hi {
                continue;
            }
            if labelled.contains(&m) {
                bold.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (bold, light)
}

/// The corner of the chart with the fewest points (log10 space) near it, for the legend.
fn legend_corner(
    pts: &[(f64, f64)],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> plotters::chart::SeriesLabelPosition {
    use plotters::chart::SeriesLabelPosition as P;
    let (wx, wy) = (0.45 * (x1 - x0), 0.4 * (y1 - y0));
    let count = |right: bool, upper: bool| {
        pts.iter()
            .filter(|&&(x, y)| {
                (if right { x > x1 - wx } else { x < x0 + wx })
                    && (if upper { y > y1 - wy } else { y < y0 + wy })
            })
            .count()
    };
    [
        (P::UpperRight, count(true, true)),
        (P::LowerLeft, count(false, false)),
        (P::UpperLeft, count(false, true)),
        (P::LowerRight, count(true, false)),
    ]
    .into_iter()
    .min_by_key(|c| c.1)
    .map_or(P::UpperRight, |c| c.0)
}

/// Draws the series of `rows` into a PNG at `path` (atomically): `metric`
/// against `x`, log-log, with a guide line of the slope an unbiased
/// estimate has (-1/2 for RMSE, -1 for relative MSE). Rows with a zero
/// time or error cannot be drawn on log axes and are left off (a warning).
pub fn plot(
    rows: &[Row],
    path: &Path,
    x: XAxis,
    metric: Metric,
    title: Option<&str>,
) -> Result<(), Failure> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    static FONT_ONCE: std::sync::Once = std::sync::Once::new();
    FONT_ONCE.call_once(|| {
        // The font is embedded and valid; a failure would only lose text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let xv = |r: &Row| match x {
        XAxis::Seconds => r.seconds,
        XAxis::Spp => r.spp as f64,
    };
    let yv = |r: &Row| match metric {
        Metric::Rmse => r.rmse,
        Metric::Relmse => r.relmse,
    };
    // Everything is drawn in log10 space.
    let point = |r: &Row| {
        let (px, py) = (xv(r), yv(r));
        (px > 0.0 && py > 0.0).then(|| (px.log10(), py.log10()))
    };
    let all = series(rows);
    let skipped = rows.iter().filter(|r| point(r).is_none()).count();
    if skipped > 0 {
        eprintln!(
            "warning: {skipped} rows with a zero time or error are left off the log-log plot"
        );
    }
    let pts: Vec<(f64, f64)> = rows.iter().filter_map(point).collect();
    if pts.is_empty() {
        return Err(input(
            "nothing to plot: no row has a positive time and error",
        ));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(px, py) in &pts {
        (x0, x1, y0, y1) = (x0.min(px), x1.max(px), y0.min(py), y1.max(py));
    }
    // Pad: at least a decade in all, and 8% on each side.
    let pad = |l: f64, h: f64| {
        let extra = ((1.0 - (h - l)) / 2.0).max(0.0) + 0.08 * (h - l).max(0.5);
        (l - extra, h + extra)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let x_desc = match x {
        XAxis::Seconds => "render time (s)",
        XAxis::Spp => "samples per pixel",
    };
    let (y_desc, slope, slope_name) = match metric {
        Metric::Rmse => ("RMSE", -0.5, "slope -1/2"),
        Metric::Relmse => ("relative MSE", -1.0, "slope -1"),
    };
    let title = title.map_or_else(
        || match x {
            XAxis::Seconds => format!("{y_desc} against render time"),
            XAxis::Spp => format!("{y_desc} against samples per pixel"),
        },
        str::to_string,
    );

    const W: u32 = 900;
    const H: u32 = 600;
    let mut buf = vec![255u8; (W * H * 3) as usize];
    let draw = |buf: &mut [u8]| -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<_>| e.to_string();
        let root = BitMapBackend::with_buffer(buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let (xb, xl) = log_ticks(x0, x1);
        let (yb, yl) = log_ticks(y0, y1);
        let mut chart = ChartBuilder::on(&root)
            .caption(&title, ("sans-serif", 22))
            .margin(16)
            .margin_right(24)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        // plotters' own mesh and labels are for linear values: draw the axes
        // and their names with it, the log grid and tick labels by hand.
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(0)
            .x_desc(x_desc)
            .y_desc(y_desc)
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(e)?;
        for (ticks, colour) in [
            (&xl, RGBColor(238, 238, 238)),
            (&xb, RGBColor(205, 205, 205)),
        ] {
            for &v in ticks {
                chart
                    .draw_series(LineSeries::new([(v, y0), (v, y1)], colour))
                    .map_err(e)?;
            }
        }
        for (ticks, colour) in [
            (&yl, RGBColor(238, 238, 238)),
            (&yb, RGBColor(205, 205, 205)),
        ] {
            for &v in ticks {
                chart
                    .draw_series(LineSeries::new([(x0, v), (x1, v)], colour))
                    .map_err(e)?;
            }
        }
        let font = ("sans-serif", 15).into_font();
        let below = TextStyle::from(font.clone()).pos(Pos::new(HPos::Center, VPos::Top));
        let left = TextStyle::from(font).pos(Pos::new(HPos::Right, VPos::Center));
        for &v in &xb {
            let (px, py) = chart.backend_coord(&(v, y0));
            root.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK))
                .map_err(e)?;
            root.draw(&Text::new(tick(10f64.powf(v)), (px, py + 8), below.clone()))
                .map_err(e)?;
        }
        for &v in &yb {
            let (px, py) = chart.backend_coord(&(x0, v));
            root.draw(&PathElement::new(vec![(px - 5, py), (px, py)], BLACK))
                .map_err(e)?;
            root.draw(&Text::new(tick(10f64.powf(v)), (px - 8, py), left.clone()))
                .map_err(e)?;
        }
        // The guide: through the first point of the longest series (the first
        // of the longest if several), clipped
        // to the chart.
        let anchor = all
            .iter()
            .rev() // max_by_key keeps the last maximum: the first series here
            .max_by_key(|s| s.rows.iter().filter(|r| point(r).is_some()).count())
            .and_then(|s| s.rows.iter().find_map(|r| point(r)));
        if let Some((ax, ay)) = anchor {
            let at = |lx: f64| (lx, ay + slope * (lx - ax));
            // y falls with x: y1 at the left end, y0 at the right.
            let from = x0.max(ax + (y1 - ay) / slope);
            let to = x1.min(ax + (y0 - ay) / slope);
            if from < to {
                let grey = RGBColor(110, 110, 110);
                chart
                    .draw_series(DashedLineSeries::new(
                        [at(from), at(to)],
                        8,
                        6,
                        grey.stroke_width(2),
                    ))
                    .map_err(e)?
                    .label(slope_name)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], grey.stroke_width(2))
                    });
            }
        }
        for (i, s) in all.iter().enumerate() {
            let (r, g, b) = COLORS[i % COLORS.len()];
            let color = RGBColor(r, g, b);
            let pts: Vec<(f64, f64)> = s.rows.iter().filter_map(|r| point(r)).collect();
            if pts.is_empty() {
                continue;
            }
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(e)?
                .label(s.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(e)?;
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .position(legend_corner(&pts, (x0, x1), (y0, y1)))
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    };
    draw(&mut buf).map_err(|why| input(format_args!("{}: cannot draw: {why}", path.display())))?;
    let io = |e: std::io::Error| input(format_args!("{}: cannot write: {e}", path.display()));
    crate::film::write_atomically(path, &io, |f| {
        use image::ImageEncoder;
        let mut out = std::io::BufWriter::new(f);
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(&buf, W, H, image::ExtendedColorType::Rgb8)
            .map_err(|e| input(format_args!("{}: cannot encode: {e}", path.display())))?;
        out.flush().map_err(io)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> Image {
        let mut im = Image::new(w, h);
        for y in 0..h {
            for x in 0..w {
                im.set(x, y, f(x, y));
            }
        }
        im
    }

    #[test]
    fn errors_follow_their_definitions() {
        let r = image(2, 1, |x, _| [x as f32, 0.0, 1.0]);
        let e = compare(&r, &r).unwrap();
        assert_eq!((e.rmse, e.relmse), (0.0, 0.0));
        let x = image(2, 1, |x, _| [x as f32 + 0.5, 0.0, 1.0]);
        let e = compare(&x, &r).unwrap();
        // Two of six values off by 0.5.
        assert!((e.rmse - (2.0 * 0.25 / 6.0f64).sqrt()).abs() < 1e-12);
        let want = (0.25 / (0.0 + 1e-2) + 0.25 / (1.0 + 1e-2)) / 6.0;
        assert!((e.relmse - want).abs() < 1e-9, "{}", e.relmse);
        assert!(compare(&x, &image(1, 2, |_, _| [0.0; 3])).is_err());
    }

    #[test]
    fn pfm_reads_what_film_writes_and_both_byte_orders() {
        let dir = tempfile::tempdir().unwrap();
        let im = image(3, 2, |x, y| [x as f32, y as f32 * 0.5, 0.25 + x as f32]);
        let p = dir.path().join("a.pfm");
        crate::film::write(&im, &p).unwrap();
        assert_eq!(read_reference(&p).unwrap(), im);
        let e = dir.path().join("a.exr");
        crate::film::write(&im, &e).unwrap();
        assert_eq!(read_reference(&e).unwrap(), im);
        // Big-endian grey, 2 x 1, bottom row first (one row here).
        let mut be = b"Pf\n2 1\n1.0\n".to_vec();
        be.extend(1.5f32.to_be_bytes());
        be.extend(2.0f32.to_be_bytes());
        let g = read_pfm(&be).unwrap();
        assert_eq!(g.pixels, vec![[1.5; 3], [2.0; 3]]);
        assert!(read_pfm(b"P6\n1 1\n255\n").is_err());
        assert!(read_pfm(b"PF\n2 2\n-1.0\n\0\0").is_err());
        assert!(read_pfm(b"PF\n0 2\n-1.0\n").is_err());
    }

    #[test]
    fn levels_and_slopes() {
        assert_eq!(levels(None, 256), [1, 2, 4, 8, 16, 32, 64, 128, 256]);
        assert_eq!(levels(None, 1), [1]);
        assert_eq!(levels(None, 12), [1, 2, 4, 8, 12]);
        assert_eq!(levels(Some(&[16, 1, 4, 4]), 256), [1, 4, 16]);
        let s = loglog_slope([1.0, 4.0, 16.0].map(|x: f64| (x, 3.0 * x.powf(-0.5)))).unwrap();
        assert!((s + 0.5).abs() < 1e-12);
        assert_eq!(loglog_slope([(2.0, 1.0)]), None);
        assert_eq!(loglog_slope([(2.0, 1.0), (2.0, 3.0)]), None);
    }

    #[test]
    fn csv_round_trips() {
        let rows = vec![
            Row {
                renderer: "pathtracing".into(),
                label: "box".into(),
                spp: 4,
                seconds: 0.125,
                rmse: 0.0123,
                relmse: 4.5e-5,
            },
            Row {
                renderer: "raycasting".into(),
                label: "box".into(),
                spp: 1,
                seconds: 0.001,
                rmse: 0.5,
                relmse: 0.0,
            },
        ];
        let text = to_csv(&rows);
        assert!(text.starts_with("renderer,label,spp,seconds,rmse,relmse\n"));
        assert_eq!(parse_csv(&text, "t").unwrap(), rows);
        assert!(parse_csv("a,b\n", "t").is_err());
        assert!(parse_csv(&format!("{CSV_HEADER}\npt,x,1,0.1,nan,0\n"), "t").is_err());
        assert_eq!(series(&rows).len(), 2);
        let s = summary(&rows);
        assert!(s.contains("| box | pathtracing | 1 | 4 |"), "{s}");
    }

    #[test]
    fn ticks() {
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(0.001), "1e-3");
        assert_eq!(tick(0.0126), "0.013");
        let (bold, light) = log_ticks(-1.5, 0.1);
        let b: Vec<String> = bold.iter().map(|v| tick(10f64.powf(*v))).collect();
        assert_eq!(b, ["0.05", "0.1", "0.2", "0.5", "1"]);
        assert_eq!(light.len(), 5 + 6); // 0.04, 0.06..0.09; 0.3, 0.4, 0.6..0.9
        assert_eq!(log_ticks(-3.5, 1.0).0.len(), 5); // 1e-3 .. 10
    }
}
