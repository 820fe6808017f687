//! The renderers (SEMANTICS §9) and the tiled driver they share.
//!
//! [`render`] picks the renderer the manifest names. Pixels are rendered in
//! 16 x 16 tiles spread over rayon; each pixel sample draws from its own
//! random stream seeded by (seed, pixel, sample), and per-tile counters are
//! summed in tile order, so the image and the statistics are the same bit
//! for bit whatever the number of threads. No value that is NaN or infinite
//! reaches the film: such samples are replaced by black and counted.
//!
//! Implemented: `raycasting` ([`raycasting`]). `recursiveRaytracing` and
//! `pathtracing` give [`RenderError::NotImplemented`].

pub mod raycasting;

use crate::film::Image;
use crate::scene::Scene;
use crate::shading::MaterialError;
use formats::{Blob, Renderer};
use glam::Vec3;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// How to render, beyond what the blob says.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Seed of every random stream.
    pub seed: u64,
    /// Worker threads (default: rayon's global pool, one per core).
    pub threads: Option<usize>,
    /// Overrides the renderer's samples per pixel (renderers that have one).
    pub spp: Option<u32>,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

/// Counts of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    pub camera_rays: u64,
    pub shadow_rays: u64,
    /// Samples that were NaN or infinite and were replaced by black.
    pub nonfinite_samples: u64,
}

impl RenderStats {
    pub fn rays(&self) -> u64 {
        self.camera_rays + self.shadow_rays
    }

    fn add(&mut self, o: &RenderStats) {
        self.camera_rays += o.camera_rays;
        self.shadow_rays += o.shadow_rays;
        self.nonfinite_samples += o.nonfinite_samples;
    }
}

/// A finished render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub image: Image,
    pub stats: RenderStats,
    /// Wall time of the render proper (not loading or writing).
    pub elapsed: Duration,
    pub threads: usize,
    /// `raycasting`, ...
    pub renderer: &'static str,
    /// `linear` or `bvh`.
    pub intersector: &'static str,
    /// Things the user should know (printed once each).
    pub warnings: Vec<String>,
}

/// Why a render could not start.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("renderer `{0}` is not implemented in this kernel yet")]
    NotImplemented(&'static str),
    #[error(transparent)]
    Material(#[from] MaterialError),
    #[error("cannot start {threads} render threads: {why}")]
    Threads { threads: usize, why: String },
}

/// The scene-format name of a renderer.
pub fn renderer_name(r: &Renderer) -> &'static str {
    match r {
        Renderer::Raycasting => "raycasting",
        Renderer::RecursiveRaytracing { .. } => "recursiveRaytracing",
        Renderer::Pathtracing { .. } => "pathtracing",
    }
}

/// Renders the blob with the renderer its manifest names.
pub fn render(blob: &Blob, opts: &RenderOptions) -> Result<RenderOutput, RenderError> {
    let renderer = renderer_name(&blob.manifest.renderer);
    let mut warnings = Vec::new();
    match blob.manifest.renderer {
        Renderer::Raycasting => {
            if opts.spp.is_some_and(|s| s != 1) {
                warnings.push("--spp is ignored by the raycasting renderer (one ray through each pixel centre)".into());
            }
        }
        Renderer::RecursiveRaytracing { .. } | Renderer::Pathtracing { .. } => {
            return Err(RenderError::NotImplemented(renderer));
        }
    }
    let scene = Scene::new(blob)?;
    let run = || {
        let start = Instant::now();
        let (image, stats) = render_tiles(&scene, opts, raycasting::Raycaster::new(&scene, opts.seed));
        (image, stats, start.elapsed(), rayon::current_num_threads())
    };
    let (image, stats, elapsed, threads) = match opts.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| RenderError::Threads { threads: n, why: e.to_string() })?
            .install(run),
        None => run(),
    };
    if stats.nonfinite_samples > 0 {
        warnings.push(format!(
            "{} non-finite samples (NaN or infinite) were replaced by black",
            stats.nonfinite_samples
        ));
    }
    Ok(RenderOutput { image, stats, elapsed, threads, renderer, intersector: scene.accel.name(), warnings })
}

/// A renderer as the tile driver sees it: radiance for one pixel.
pub trait PixelRenderer: Sync {
    /// Per-thread scratch space, reused from pixel to pixel.
    type Scratch: Default;
    /// The pixel's value (any value; the driver guards non-finite ones).
    fn pixel(&self, x: u32, y: u32, scratch: &mut Self::Scratch, stats: &mut RenderStats) -> Vec3;
}

const TILE: u32 = 16;

/// Renders every pixel in tiles over the current rayon pool.
pub fn render_tiles<R: PixelRenderer>(scene: &Scene, opts: &RenderOptions, renderer: R) -> (Image, RenderStats) {
    let (w, h) = (scene.camera.width(), scene.camera.height());
    let tiles: Vec<(u32, u32)> =
        (0..h.div_ceil(TILE)).flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx * TILE, ty * TILE))).collect();
    let bar = if opts.progress {
        indicatif::ProgressBar::new(tiles.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% tiles, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let done: Vec<(Vec<Vec3>, RenderStats)> = tiles
        .par_iter()
        .map_init(R::Scratch::default, |scratch, &(x0, y0)| {
            let mut stats = RenderStats::default();
            let mut px = Vec::with_capacity((TILE * TILE) as usize);
            for y in y0..(y0 + TILE).min(h) {
                for x in x0..(x0 + TILE).min(w) {
                    let v = renderer.pixel(x, y, scratch, &mut stats);
                    px.push(if v.is_finite() {
                        v
                    } else {
                        stats.nonfinite_samples += 1;
                        Vec3::ZERO
                    });
                }
            }
            bar.inc(1);
            (px, stats)
        })
        .collect();
    bar.finish_and_clear();
    let mut image = Image::new(w, h);
    let mut stats = RenderStats::default();
    for (&(x0, y0), (px, s)) in tiles.iter().zip(&done) {
        stats.add(s);
        let tw = (x0 + TILE).min(w) - x0;
        for (k, v) in px.iter().enumerate() {
            let (x, y) = (x0 + k as u32 % tw, y0 + k as u32 / tw);
            image.set(x, y, v.to_array());
        }
    }
    (image, stats)
}
