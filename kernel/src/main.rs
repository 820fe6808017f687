//! The `kernel` command: render a compiled scene, or describe one.
//!
//! ```text
//! kernel SCENE.bin -o OUT.png [--seed N] [--threads N] [--spp N]
//! kernel SCENE.xml -o OUT.png [--no-cache] [--recompile]   (compiles through the cache)
//! kernel info SCENE.bin
//! kernel trace SCENE.bin --rays RAYS.bin [--any-hit] [--threads N] [--out HITS.bin]
//! kernel converge SCENE.bin [--reference REF.exr] [--max-spp N] [--csv OUT.csv] [--plot OUT.png]
//! kernel converge plot A.csv B.csv -o OUT.png
//! ```
//!
//! Exit codes: 0 success, 1 bad input (a missing, corrupt or unsupported
//! blob), 2 bad usage (arguments, output name), 101 a bug (a panic).

mod cache;

use clap::{Parser, Subcommand};
use kernel::film::Format;
use kernel::render::RenderOptions;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Renders scenes compiled by `scenec`.
#[derive(Parser, Debug)]
#[command(
    name = "kernel",
    version,
    about = "The kiln render kernel: renders a scene blob compiled by `scenec` (or a scene file, compiled once into a cache).",
    long_about = None,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    arg_required_else_help = true,
    after_help = "Examples:\n  scenec scene.xml -o scene.bin\n  kernel scene.bin -o out.png\n  kernel scene.xml -o out.png        (compiled once into the cache: $KILN_CACHE_DIR,\n                                     $XDG_CACHE_HOME/kiln or ~/.cache/kiln)\n  kernel scene.bin -o out.exr --seed 7 --threads 2\n  kernel info scene.bin\n  kernel trace scene.bin --rays rays.bin --threads 1\n\n\
                  Exit codes: 0 success, 1 bad input (missing, corrupt or unsupported blob), 2 bad usage."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,

    /// The compiled scene (a blob written by `scenec`), or a scene file
    /// (`.xml`), compiled through the cache directory.
    #[arg(value_name = "SCENE.bin|SCENE.xml", required = true)]
    scene: Option<PathBuf>,

    /// The image to write: `.png` (8-bit sRGB), `.exr` or `.pfm` (linear float).
    #[arg(short, long, value_name = "OUT", required = true)]
    output: Option<PathBuf>,

    /// Seed of the random sample streams (same seed, same image).
    #[arg(long, value_name = "N", default_value_t = 0)]
    seed: u64,

    /// Render threads [default: one per core]. The image does not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
    threads: Option<u32>,

    /// Samples per pixel, overriding the scene's (renderers that take samples).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=65536))]
    spp: Option<u32>,

    /// Print ray counts and other render statistics.
    #[arg(long)]
    stats: bool,

    /// No progress bar and no closing summary line.
    #[arg(short, long)]
    quiet: bool,

    /// With a `.xml` scene: compile in memory, neither reading nor writing
    /// the cache.
    #[arg(long)]
    no_cache: bool,

    /// With a `.xml` scene: compile even if the cached blob is up to date.
    #[arg(long)]
    recompile: bool,

    /// Render with this specialised code variant instead of the narrowest
    /// one that handles the scene's features (for benchmarks; a variant
    /// that cannot render the scene is replaced, with a warning).
    #[arg(long, value_name = "NAME", value_parser = variant_name)]
    variant: Option<kernel::variant::VariantId>,
    /// Path tracing: trace each ray to the end before the next instead of
    /// interleaving the rays of a batch of paths so that their memory
    /// waits overlap (for timing; the image is the same bit for bit).
    #[arg(long)]
    one_at_a_time: bool,
    /// Diffuse scenes: finish area-light samples and continuation rays one
    /// at a time instead of eight at once in AVX2 lanes (for timing; the
    /// image is the same bit for bit).
    #[arg(long)]
    scalar_diffuse: bool,
    /// Trace with the blob's own intersector (its BVH) even on scenes of at
    /// most 32 triangles, which are otherwise traced without their tree,
    /// every triangle tested in SIMD lanes (for timing; the image is the
    /// same bit for bit).
    #[arg(long)]
    blob_intersector: bool,
}

fn variant_name(s: &str) -> Result<kernel::variant::VariantId, String> {
    kernel::variant::by_name(s).ok_or_else(|| {
        let names: Vec<_> = kernel::variant::VariantId::ALL
            .iter()
            .map(|v| v.name())
            .collect();
        format!("unknown variant `{s}`; one of: {}", names.join(", "))
    })
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a summary of a compiled scene: version, features, sections,
    /// geometry, materials, lights, camera, renderer.
    Info {
        /// The compiled scene.
        #[arg(value_name = "SCENE.bin")]
        scene: PathBuf,
    },
    /// Trace a file of rays against the scene's intersector and time it.
    ///
    /// Prints one JSON line to stdout:
    /// {"rays":N,"hits":H,"seconds":S,"mrays_per_s":R}, where seconds is the
    /// tracing loop alone. Prints to stderr the time to map and validate the
    /// blob and trace the first ray.
    #[command(
        after_help = "Rays file: little-endian f32 records `ox oy oz dx dy dz`, 24 bytes per ray.\n\
                      Hits file: per ray, `t` (f32) then the triangle (u32). A miss is +inf and\n\
                      4294967295; with --any-hit a hit is t = 0 and triangle 4294967295 (the\n\
                      query tells only whether something is hit).\n\n\
                      Exit codes: 0 success, 1 bad input (blob or rays file), 2 bad usage."
    )]
    Trace {
        /// The compiled scene.
        #[arg(value_name = "SCENE.bin")]
        scene: PathBuf,
        /// The rays to trace (24 bytes each: ox oy oz dx dy dz, little-endian f32).
        #[arg(long, value_name = "RAYS.bin")]
        rays: PathBuf,
        /// Any-hit queries (stop at the first triangle found) instead of closest hit.
        #[arg(long)]
        any_hit: bool,
        /// Threads [default: one per core]; 1 traces on the main thread.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
        threads: Option<u32>,
        /// Write per ray `t` (f32) and triangle index (u32), atomically.
        #[arg(long, value_name = "HITS.bin")]
        out: Option<PathBuf>,
        /// No timing line on stderr.
        #[arg(short, long)]
        quiet: bool,
        /// Trace each ray to the end before starting the next (as a renderer's
        /// queries are), instead of interleaving eight rays per thread so
        /// that their memory waits overlap. Same hits, for timing.
        #[arg(long)]
        one_at_a_time: bool,
        /// Trace through the coherent batch queries (packets of eight rays
        /// in AVX2 lanes, meant for rays that start together and point the
        /// same way, as camera rays). Same hits, for timing.
        #[arg(long, conflicts_with = "one_at_a_time")]
        coherent: bool,
        /// Trace with the blob's own intersector (its BVH) even where the
        /// renderer would not (scenes of at most 32 triangles are traced
        /// without their tree, every triangle tested in SIMD lanes). Same
        /// hits, for timing.
        #[arg(long)]
        blob_intersector: bool,
    },
    /// Render at increasing samples per pixel and measure the error against
    /// a reference: a CSV of time and error per level, and a log-log plot.
    Converge(Box<kernel::converge::ConvergeArgs>),
}

fn fail(msg: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

fn info(scene: &Path) -> ExitCode {
    let file = match kernel::load::open(scene) {
        Ok(f) => f,
        Err(e) => return fail(e, 1),
    };
    match file.parse() {
        Ok(blob) => {
            print!("{}", kernel::info::summary(scene, &blob));
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 1),
    }
}

struct TraceArgs<'a> {
    scene: &'a Path,
    rays: &'a Path,
    any_hit: bool,
    threads: Option<u32>,
    out: Option<&'a Path>,
    quiet: bool,
    one_at_a_time: bool,
    coherent: bool,
    blob_intersector: bool,
}

fn trace(a: &TraceArgs) -> ExitCode {
    use kernel::trace::{FirstRay, Query};
    if let Some(dir) = a
        .out
        .and_then(Path::parent)
        .filter(|d| !d.as_os_str().is_empty())
    {
        if !dir.is_dir() {
            return fail(
                format_args!("{}: output directory does not exist", dir.display()),
                2,
            );
        }
    }
    let rays = match kernel::trace::read_rays(a.rays) {
        Ok(r) => r,
        Err(e) => return fail(e, 1),
    };
    let query = if a.any_hit {
        Query::Any
    } else {
        Query::Closest
    };
    let mut first = FirstRay::default();
    let start = Instant::now();
    let file = match kernel::load::open(a.scene) {
        Ok(f) => f,
        Err(e) => return fail(e, 1),
    };
    first.map = start.elapsed();
    let start = Instant::now();
    let blob = match file.parse() {
        Ok(b) => b,
        Err(e) => return fail(e, 1),
    };
    first.validate = start.elapsed();
    let start = Instant::now();
    let accel = if a.blob_intersector {
        kernel::geometry::Accel::new(&blob)
    } else {
        kernel::geometry::Accel::for_render(&blob)
    };
    if let Some(ray) = rays.first() {
        std::hint::black_box(kernel::trace::trace_one(&accel, ray, query));
        first.first_ray = Some(start.elapsed());
    }
    let threads = a.threads.map(|n| n as usize);
    let traced = if a.coherent {
        kernel::trace::trace(&kernel::geometry::Coherent(&accel), &rays, query, threads)
    } else {
        kernel::trace::trace_with(&accel, &rays, query, threads, !a.one_at_a_time)
    };
    let traced = match traced {
        Ok(t) => t,
        Err(e) => return fail(e, 1),
    };
    if let Some(out) = a.out {
        if let Err(e) = kernel::trace::write_hits(&traced.hits, out) {
            return fail(e, 1);
        }
    }
    println!("{}", traced.json());
    if !a.quiet {
        eprintln!(
            "kernel trace: {} {}{} over {} triangles on {} thread{}; {}",
            accel.name(),
            if a.any_hit { "any-hit" } else { "closest-hit" },
            if a.one_at_a_time {
                " (one at a time)"
            } else if a.coherent {
                " (coherent: packets)"
            } else {
                ""
            },
            blob.triangles.len(),
            traced.threads,
            if traced.threads == 1 { "" } else { "s" },
            first.describe()
        );
    }
    ExitCode::SUCCESS
}

fn render(cli: &Cli, scene: &Path, output: &Path) -> ExitCode {
    // Usage errors first, before any work.
    if let Err(e) = Format::from_path(output) {
        return fail(e, 2);
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            return fail(
                format_args!("{}: output directory does not exist", dir.display()),
                2,
            );
        }
    }
    let start = Instant::now();
    let is_xml = scene
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xml"));
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    // An XML scene through the cache, saying what was done.
    let prepare_xml = |force: bool| match cache::prepare(scene, cli.no_cache, force, color) {
        Ok((p, what)) => {
            if !cli.quiet {
                eprintln!("kernel: {}: {what}", scene.display());
            }
            Ok((p, what))
        }
        Err(cache::PrepareError::Compile) => Err(ExitCode::from(1)),
        Err(cache::PrepareError::Other(e)) => Err(fail(e, 1)),
    };
    let (prepared, source) = if is_xml {
        match prepare_xml(cli.recompile) {
            Ok(p) => p,
            Err(code) => return code,
        }
    } else {
        match kernel::load::open(scene) {
            Ok(file) => (
                cache::Prepared::Cached {
                    file,
                    trusted: false,
                },
                "a compiled blob".to_string(),
            ),
            Err(e) => return fail(e, 1),
        }
    };
    fn parse<'p>(
        p: &'p cache::Prepared,
        scene: &Path,
        is_xml: bool,
    ) -> Result<formats::Blob<'p>, kernel::load::LoadError> {
        match p {
            cache::Prepared::Cached { file, trusted } if *trusted => file.parse_trusted(),
            cache::Prepared::Cached { file, .. } => file.parse().inspect(|b| {
                if is_xml {
                    cache::validated(file, &b.header.content_hash);
                }
            }),
            cache::Prepared::InMemory { buf } => kernel::load::parse_bytes(scene, buf.as_bytes()),
        }
    }
    // A damaged cache entry is compiled again, not reported as bad input.
    let retry;
    let (blob, prepared, source) = match parse(&prepared, scene, is_xml) {
        Ok(b) => (b, &prepared, source),
        Err(e) if is_xml && !cli.no_cache => {
            eprintln!(
                "warning: the cached blob of `{}` cannot be used ({e}); compiling again",
                scene.display()
            );
            retry = match prepare_xml(true) {
                Ok(p) => p,
                Err(code) => return code,
            };
            match parse(&retry.0, scene, is_xml) {
                Ok(b) => (b, &retry.0, retry.1.clone()),
                Err(e) => return fail(e, 1),
            }
        }
        Err(e) => return fail(e, 1),
    };
    let trusted = matches!(prepared, cache::Prepared::Cached { trusted: true, .. });
    let ready = start.elapsed();
    let opts = RenderOptions {
        seed: cli.seed,
        threads: cli.threads.map(|n| n as usize),
        spp: cli.spp,
        progress: !cli.quiet && std::io::stderr().is_terminal(),
        variant: cli.variant,
        one_at_a_time: cli.one_at_a_time,
        scalar_diffuse: cli.scalar_diffuse,
        blob_intersector: cli.blob_intersector,
    };
    let out = match kernel::render::render(&blob, &opts) {
        Ok(o) => o,
        Err(e) => return fail(format_args!("{}: {e}", scene.display()), 1),
    };
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }
    if let Err(e) = kernel::film::write(&out.image, output) {
        let code = e.exit_code() as u8;
        return fail(e, code);
    }
    let secs = out.elapsed.as_secs_f64();
    if cli.stats {
        let s = &out.stats;
        eprintln!(
            "stats: scene            {source}{}",
            if trusted {
                ", validated before (trusted)"
            } else {
                ""
            }
        );
        eprintln!(
            "stats: ready in         {:.1} ms (open, compile if needed, validate)",
            ready.as_secs_f64() * 1e3
        );
        eprintln!(
            "stats: variant          {} (features: {})",
            out.variant,
            blob.features.names().join(", ")
        );
        eprintln!("stats: samples/pixel    {}", out.spp);
        eprintln!("stats: camera rays      {}", s.camera_rays);
        eprintln!("stats: bounce rays      {}", s.bounce_rays);
        let unshadowed = !blob.manifest.lights.is_empty()
            && !blob.features.contains(formats::FeatureSet::SHADOWS);
        eprintln!(
            "stats: shadow rays      {}{}",
            s.shadow_rays,
            if unshadowed {
                " (nothing in the scene can cast a shadow: none traced)"
            } else {
                ""
            }
        );
        eprintln!(
            "stats: non-finite fixed {} (samples replaced by black)",
            s.nonfinite_samples
        );
        eprintln!(
            "stats: guarded values   {} (light samples, path vertices dropped)",
            s.guarded
        );
        eprintln!(
            "stats: depth-capped     {} (paths stopped at 1024 hits)",
            s.depth_capped
        );
        eprintln!(
            "stats: render time      {secs:.3} s on {} threads",
            out.threads
        );
        eprintln!(
            "stats: total time       {:.3} s (load, render, write)",
            start.elapsed().as_secs_f64()
        );
    }
    if !cli.quiet {
        let mrays = if secs > 0.0 {
            out.stats.rays() as f64 / secs / 1e6
        } else {
            0.0
        };
        eprintln!(
            "kernel: {} {}x{} at {} spp ({}, {} threads) in {secs:.2} s, {:.2} Mrays/s -> {}",
            out.renderer,
            out.image.width,
            out.image.height,
            out.spp,
            out.intersector,
            out.threads,
            mrays,
            output.display()
        );
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match (&cli.command, &cli.scene, &cli.output) {
        (Some(Command::Info { scene }), _, _) => info(scene),
        (
            Some(Command::Trace {
                scene,
                rays,
                any_hit,
                threads,
                out,
                quiet,
                one_at_a_time,
                coherent,
                blob_intersector,
            }),
            _,
            _,
        ) => trace(&TraceArgs {
            scene,
            rays,
            any_hit: *any_hit,
            threads: *threads,
            out: out.as_deref(),
            quiet: *quiet,
            one_at_a_time: *one_at_a_time,
            coherent: *coherent,
            blob_intersector: *blob_intersector,
        }),
        (Some(Command::Converge(args)), _, _) => match kernel::converge::run(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail(&e, e.code),
        },
        (None, Some(scene), Some(output)) => render(&cli, scene, output),
        // clap enforces SCENE and -o without a subcommand.
        _ => fail(
            "expected `kernel SCENE.bin -o OUT`, `kernel info SCENE.bin` or `kernel trace SCENE.bin --rays RAYS.bin`",
            2,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn parses_render_and_info() {
        let c = Cli::try_parse_from([
            "kernel",
            "s.bin",
            "-o",
            "o.png",
            "--seed",
            "3",
            "--threads",
            "2",
        ])
        .unwrap();
        assert!(c.command.is_none());
        assert_eq!(c.scene.as_deref(), Some(Path::new("s.bin")));
        assert_eq!((c.seed, c.threads), (3, Some(2)));
        let c = Cli::try_parse_from(["kernel", "info", "s.bin"]).unwrap();
        assert!(matches!(c.command, Some(Command::Info { .. })));
        assert!(Cli::try_parse_from(["kernel", "s.bin"]).is_err());
        assert!(Cli::try_parse_from(["kernel", "info"]).is_err());
        let c = Cli::try_parse_from([
            "kernel",
            "trace",
            "s.bin",
            "--rays",
            "r.bin",
            "--any-hit",
            "--threads",
            "1",
        ])
        .unwrap();
        assert!(matches!(
            c.command,
            Some(Command::Trace {
                any_hit: true,
                threads: Some(1),
                out: None,
                ..
            })
        ));
        assert!(Cli::try_parse_from(["kernel", "trace", "s.bin"]).is_err());
        assert!(Cli::try_parse_from(["kernel", "s.bin", "-o", "o.png", "--threads", "0"]).is_err());
    }
}
