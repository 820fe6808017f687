//! Renders a blob with its specialised variant and with the fully general
//! one, interleaved, and prints the median render times and their ratio.
//!
//! ```text
//! cargo run --release -p kernel --example variants -- SCENE.bin [RUNS] [SPP or -] [THREADS]
//! ```

use kernel::render::{render, RenderOptions};
use kernel::variant::{pick, VariantId};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: variants SCENE.bin [RUNS] [SPP] [THREADS]")?;
    let runs: usize = args.get(2).map_or(Ok(5), |s| s.parse())?;
    let spp: Option<u32> = args
        .get(3)
        .filter(|s| *s != "-")
        .map(|s| s.parse())
        .transpose()?;
    let threads: Option<usize> = args.get(4).map(|s| s.parse()).transpose()?;
    let file = kernel::load::open(path.as_ref())?;
    let blob = file.parse()?;
    let special = pick(blob.features);
    let mut times: Vec<(VariantId, Vec<f64>)> =
        vec![(special, vec![]), (VariantId::General, vec![])];
    let mut images = Vec::new();
    for _ in 0..runs {
        for (v, t) in times.iter_mut() {
            let out = render(
                &blob,
                &RenderOptions {
                    spp,
                    threads,
                    variant: Some(*v),
                    ..Default::default()
                },
            )?;
            t.push(out.elapsed.as_secs_f64());
            images.push(out.image);
        }
    }
    let median = |t: &mut Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    let s = median(&mut times[0].1);
    let g = median(&mut times[1].1);
    // Rounding differs (a diffuse lobe's weight is `albedo` exactly in the
    // specialised code), which can flip a Russian roulette decision and
    // change a path: compare the image means, not pixels.
    let mean = |im: &kernel::film::Image| {
        im.pixels
            .iter()
            .map(|p| (p[0] + p[1] + p[2]) as f64)
            .sum::<f64>()
            / im.pixels.len() as f64
    };
    let max_diff = (mean(&images[0]) / mean(&images[1]) - 1.0).abs();
    println!(
        "{path}: features {:?}; {} {s:.3} s, general {g:.3} s: {:.2}x (median of {runs}); image means differ by {max_diff:.2e}",
        blob.features,
        special.name(),
        g / s
    );
    Ok(())
}
