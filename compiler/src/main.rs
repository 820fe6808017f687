//! The `scenec` command line.

use clap::{Parser, ValueEnum};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// kiln scene compiler: validates an XML scene, resolves refs, bakes
/// transforms, loads OBJ meshes and textures, and writes a render-ready blob
/// for `kernel`.
#[derive(Parser)]
#[command(
    name = "scenec",
    version,
    after_help = "Examples:\n  scenec scenes/cornell-box.xml -o cornell.bin\n  scenec scene.xml --emit ir\n  scenec scene.xml --timings\n\nAn output that is up to date (the blob's content hash equals that of the\nscene, the files it reads and this compiler) is left alone; --force compiles.\n\nExit codes: 0 success, 1 the scene has errors, 2 bad usage."
)]
struct Cli {
    /// The scene file (XML).
    scene: PathBuf,
    /// Where to write the blob [default: the scene's name with `.bin`].
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Print an intermediate form instead of (or, with -o, besides) writing.
    #[arg(long, value_name = "WHAT")]
    emit: Option<Emit>,
    /// Print the time each compiler phase took.
    #[arg(long)]
    timings: bool,
    /// Compile even if the output is up to date with the scene and every
    /// file it reads.
    #[arg(long)]
    force: bool,
    /// BVH build effort: `median` (object-median splits, fastest build),
    /// `fast` (8-bin SAH) or `sah` (32-bin SAH with exact sweeps, the best
    /// trees). Trades compile time against trace time (docs/accuracy.md).
    #[arg(long, value_name = "EFFORT", default_value = "sah", value_parser = ["median", "fast", "sah"])]
    bvh_build: String,
    /// Colour diagnostics.
    #[arg(long, value_name = "WHEN", default_value = "auto")]
    color: Color,
}

#[derive(Clone, Copy, ValueEnum)]
enum Emit {
    /// The compiled scene in readable text.
    Ir,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Color {
    Auto,
    Always,
    Never,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let color = match cli.color {
        Color::Always => true,
        Color::Never => false,
        Color::Auto => std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none(),
    };
    let path = cli
        .output
        .clone()
        .unwrap_or_else(|| cli.scene.with_extension("bin"));
    // Compile once: an output whose content hash matches the inputs as
    // they are now is kept (without --emit, which needs the compile).
    let options = scenec::Options {
        bvh: scenec::accel::BuildEffort::ALL
            .iter()
            .find(|(_, n)| *n == cli.bvh_build)
            .map_or(Default::default(), |(e, _)| *e),
    };
    if !cli.force && cli.emit.is_none() {
        if let scenec::fresh::Freshness::UpToDate { inputs, .. } =
            scenec::fresh::check(&cli.scene, &path, &options)
        {
            eprintln!(
                "scenec: `{}` is up to date with `{}` and the {inputs} file{} it reads; nothing to do (--force compiles anyway)",
                path.display(),
                cli.scene.display(),
                if inputs == 1 { "" } else { "s" }
            );
            return ExitCode::SUCCESS;
        }
    }
    let c = scenec::compile_with(&cli.scene, &options);
    eprint!("{}", c.render_diagnostics(color));
    let mut timings = c.timings;
    let report = |timings: &[(&str, Duration)]| {
        if cli.timings {
            print_timings(timings);
        }
    };
    let Some(out) = c.output else {
        report(&timings);
        return ExitCode::from(1);
    };
    if let Some(Emit::Ir) = cli.emit {
        print!("{}", out.ir_text);
        if cli.output.is_none() {
            report(&timings);
            return ExitCode::SUCCESS;
        }
    }
    let t = Instant::now();
    let written = scenec::write_atomic(&path, &out.blob);
    timings.push(("save", t.elapsed()));
    report(&timings);
    if let Err(e) = written {
        eprintln!("error: cannot write `{}`: {e}", path.display());
        return ExitCode::from(1);
    }
    eprintln!(
        "wrote {} ({} triangles, {:.1} KiB, features: {})",
        path.display(),
        out.triangles,
        out.blob.len() as f64 / 1024.0,
        out.features.names().join(", ")
    );
    ExitCode::SUCCESS
}

fn print_timings(timings: &[(&str, Duration)]) {
    let total: Duration = timings.iter().map(|(_, d)| *d).sum();
    eprintln!("timings:");
    for (name, d) in timings {
        eprintln!("  {name:<8} {:>10.3} ms", d.as_secs_f64() * 1e3);
    }
    eprintln!("  {:<8} {:>10.3} ms", "total", total.as_secs_f64() * 1e3);
}
