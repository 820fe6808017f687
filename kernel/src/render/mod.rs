//! The renderers (SEMANTICS §9) and the tiled driver they share.
//!
//! [`render`] picks the renderer the manifest names. Pixels are rendered in
//! 16 x 16 tiles, which the threads of the rayon pool take one at a time
//! from a shared counter; each pixel sample draws from its own
//! random stream seeded by (seed, pixel, sample), and per-tile counters are
//! summed in tile order, so the image and the statistics are the same bit
//! for bit whatever the number of threads. No value that is NaN or infinite
//! reaches the film: such samples are replaced by black and counted.
//!
//! The three renderers are one path integrator, [`path`], configured per
//! renderer (`raycasting`: one hit through each pixel centre).

#[cfg(target_arch = "x86_64")]
mod continuation;
pub mod path;

use crate::film::Image;
use crate::scene::Scene;
use crate::shading::MaterialError;
use crate::variant::VariantId;
use formats::{Blob, Renderer};
use glam::Vec3;
use std::sync::atomic::{AtomicUsize, Ordering};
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
    /// Forces a render variant (default: the narrowest that handles the
    /// scene's features, [`crate::variant::pick`]).
    pub variant: Option<VariantId>,
    /// Path tracing traces each ray to the end before the next, instead of
    /// a wavefront's rays together (same image; for timing).
    pub one_at_a_time: bool,
    /// Diffuse variants finish their area-light samples and continuation
    /// rays one at a time instead of eight at once in AVX2 lanes (same
    /// image; for tests and timing).
    pub scalar_diffuse: bool,
    /// Trace with the blob's own intersector (its BVH) even on scenes the
    /// renderer would trace without it ([`crate::geometry::Accel::for_render`];
    /// same image; for tests and timing).
    pub blob_intersector: bool,
}

/// Counts of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    pub camera_rays: u64,
    pub shadow_rays: u64,
    /// Rays continuing a path from a surface (BSDF-sampled).
    pub bounce_rays: u64,
    /// Samples that were NaN or infinite and were replaced by black.
    pub nonfinite_samples: u64,
    /// Light samples and path vertices dropped inside the integrator
    /// because a value was NaN or infinite.
    pub guarded: u64,
    /// Paths stopped by the 1024-hit safety cap of `pathtracing`.
    pub depth_capped: u64,
}

impl RenderStats {
    pub fn rays(&self) -> u64 {
        self.camera_rays + self.shadow_rays + self.bounce_rays
    }

    fn add(&mut self, o: &RenderStats) {
        self.camera_rays += o.camera_rays;
        self.shadow_rays += o.shadow_rays;
        self.bounce_rays += o.bounce_rays;
        self.nonfinite_samples += o.nonfinite_samples;
        self.guarded += o.guarded;
        self.depth_capped += o.depth_capped;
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
    /// Samples per pixel taken.
    pub spp: u32,
    /// `raycasting`, ...
    pub renderer: &'static str,
    /// `linear` or `bvh`.
    pub intersector: &'static str,
    /// The specialised code that rendered it ([`crate::variant`]).
    pub variant: &'static str,
    /// Things the user should know (printed once each).
    pub warnings: Vec<String>,
}

/// Why a render could not start.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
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
    let path_config = match blob.manifest.renderer {
        Renderer::Raycasting => {
            if opts.spp.is_some_and(|s| s != 1) {
                warnings.push("--spp is ignored by the raycasting renderer (one ray through each pixel centre)".into());
            }
            path::PathConfig::raycasting()
        }
        Renderer::RecursiveRaytracing {
            max_depth,
            samples_per_pixel,
        } => path::PathConfig::recursive(max_depth, opts.spp.unwrap_or(samples_per_pixel)),
        Renderer::Pathtracing {
            samples_per_pixel,
            direct_only,
        } => path::PathConfig::pathtracing(opts.spp.unwrap_or(samples_per_pixel), direct_only),
    };
    let scene = if opts.blob_intersector {
        Scene::with_accel(blob, crate::geometry::Accel::new(blob))?
    } else {
        Scene::new(blob)?
    };
    let variant = match opts.variant {
        Some(v) if v.handles().contains(blob.features) => v,
        Some(v) => {
            warnings.push(format!(
                "variant `{}` cannot render this scene's features; using `{}`",
                v.name(),
                crate::variant::pick(blob.features).name()
            ));
            crate::variant::pick(blob.features)
        }
        None => crate::variant::pick(blob.features),
    };
    let run = || {
        let start = Instant::now();
        let (image, stats) = crate::with_variant!(variant, V => render_tiles(
            &scene,
            opts,
            path::PathTracer::<V>::new(&scene, opts.seed, path_config)
                .one_at_a_time(opts.one_at_a_time)
                .scalar_diffuse(opts.scalar_diffuse),
        ));
        (image, stats, start.elapsed(), rayon::current_num_threads())
    };
    let (image, stats, elapsed, threads) = match opts.threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| RenderError::Threads {
                threads: n,
                why: e.to_string(),
            })?
            .install(run),
        None => run(),
    };
    if stats.depth_capped > 0 {
        warnings.push(format!(
            "{} paths reached the safety cap of {} surface hits and were stopped there",
            stats.depth_capped,
            path::SAFETY_CAP
        ));
    }
    if stats.guarded > 0 {
        warnings.push(format!(
            "{} light samples or path vertices were NaN or infinite and were dropped",
            stats.guarded
        ));
    }
    if stats.nonfinite_samples > 0 {
        warnings.push(format!(
            "{} non-finite samples (NaN or infinite) were replaced by black",
            stats.nonfinite_samples
        ));
    }
    Ok(RenderOutput {
        image,
        stats,
        elapsed,
        threads,
        spp: path_config.spp,
        renderer,
        intersector: scene.accel.name(),
        variant: variant.name(),
        warnings,
    })
}

/// A renderer as the tile driver sees it: the values of a tile's pixels at
/// once (so that their rays can be traced together).
pub trait PixelRenderer: Sync {
    /// Per-thread scratch space, reused from tile to tile.
    type Scratch: Default;
    /// The values of pixels `xs` of rows `ys`, appended to `out` row by
    /// row (any values; the driver guards non-finite ones).
    fn tile(
        &self,
        ys: std::ops::Range<u32>,
        xs: std::ops::Range<u32>,
        scratch: &mut Self::Scratch,
        stats: &mut RenderStats,
        out: &mut Vec<Vec3>,
    );
}

const TILE: u32 = 16;

/// Renders every pixel in tiles over the current rayon pool.
pub fn render_tiles<R: PixelRenderer>(
    scene: &Scene,
    opts: &RenderOptions,
    renderer: R,
) -> (Image, RenderStats) {
    let (w, h) = (scene.camera.width(), scene.camera.height());
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE))
        .flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx * TILE, ty * TILE)))
        .collect();
    let bar = if opts.progress {
        indicatif::ProgressBar::new(tiles.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {percent}% tiles, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    // Every thread of the pool takes the next tile from one counter until
    // none is left, so a thread never waits while another has tiles to
    // do: the render ends at most one tile after the first thread runs
    // out. (Halves split by `par_iter` were not stolen from at the end: on
    // the Cornell box one thread idled for 3-14% of the render.) Each
    // thread keeps one scratch for all its tiles.
    let next = AtomicUsize::new(0);
    let per_thread: Vec<Vec<(usize, Vec<Vec3>, RenderStats)>> = rayon::broadcast(|_| {
        let mut scratch = R::Scratch::default();
        let mut mine = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(&(x0, y0)) = tiles.get(i) else {
                break;
            };
            let mut stats = RenderStats::default();
            let mut px = Vec::with_capacity((TILE * TILE) as usize);
            let (ys, xs) = (y0..(y0 + TILE).min(h), x0..(x0 + TILE).min(w));
            renderer.tile(ys, xs, &mut scratch, &mut stats, &mut px);
            for v in &mut px {
                if !v.is_finite() {
                    stats.nonfinite_samples += 1;
                    *v = Vec3::ZERO;
                }
            }
            bar.inc(1);
            mine.push((i, px, stats));
        }
        mine
    });
    // Back in tile order, whichever thread rendered each (the counter
    // gave every index to exactly one thread).
    let mut done: Vec<(usize, Vec<Vec3>, RenderStats)> = per_thread.into_iter().flatten().collect();
    done.sort_unstable_by_key(|&(i, ..)| i);
    assert_eq!(done.len(), tiles.len(), "every tile is taken by one thread");
    bar.finish_and_clear();
    let mut image = Image::new(w, h);
    let mut stats = RenderStats::default();
    for (&(x0, y0), (_, px, s)) in tiles.iter().zip(&done) {
        stats.add(s);
        let tw = (x0 + TILE).min(w) - x0;
        for (k, v) in px.iter().enumerate() {
            let (x, y) = (x0 + k as u32 % tw, y0 + k as u32 / tw);
            image.set(x, y, v.to_array());
        }
    }
    (image, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{quad_with_point_light, SceneBuilder};
    use formats::{
        AlignedBuf, BsdfNode, ColorSource, ColorSpace, Filter, Light, Material, Texel, TextureDesc,
    };
    use std::f32::consts::PI;

    fn render_bytes(bytes: &[u8], opts: &RenderOptions) -> Result<RenderOutput, RenderError> {
        let buf = AlignedBuf::new(bytes);
        let blob = Blob::parse(buf.as_bytes()).unwrap();
        render(&blob, opts)
    }

    fn assert_finite(im: &Image) {
        assert!(im
            .pixels
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0));
    }

    /// One quad with a point light at the eye: every pixel that sees the quad
    /// is albedo / pi * I cos / d^2 at its hit point.
    #[test]
    fn quad_under_a_point_light_matches_the_closed_form() {
        let b = quad_with_point_light();
        let out = render_bytes(&b.finish(), &RenderOptions::default()).unwrap();
        let im = &out.image;
        assert_eq!((im.width, im.height), (33, 33));
        assert_finite(im);
        assert_eq!(out.stats.nonfinite_samples, 0);
        let intensity = 100.0 / (4.0 * PI);
        let centre = im.get(16, 16);
        let want = 0.5 / PI * intensity / 25.0;
        assert!(
            (centre[0] - want).abs() < 1e-6 * want.max(1.0),
            "{centre:?} vs {want}"
        );
        assert_eq!(centre[0], centre[1]);
        // Every other pixel, from its own camera ray.
        let cam = crate::camera::PinholeCamera::new(&b.camera);
        let mut lit = 0;
        for y in 0..33 {
            for x in 0..33 {
                let r = cam.pixel_centre_ray(x, y);
                let t = -r.o.z / r.d.z;
                let p = r.at(t);
                let v = im.get(x, y)[0];
                if p.x.abs() < 1.99 && p.y.abs() < 1.99 {
                    let d2 = (Vec3::new(0.0, 0.0, 5.0) - p).length_squared();
                    let cos = 5.0 / d2.sqrt();
                    let want = 0.5 / PI * intensity * cos / d2;
                    assert!(
                        (v - want).abs() < 1e-5 * want,
                        "pixel ({x},{y}): {v} vs {want}"
                    );
                    lit += 1;
                } else if p.x.abs() > 2.01 || p.y.abs() > 2.01 {
                    assert_eq!(v, 0.0, "pixel ({x},{y}) sees nothing");
                }
            }
        }
        assert!(lit > 300);
        assert_eq!(out.stats.camera_rays, 33 * 33);
        assert_eq!(out.stats.shadow_rays, lit_count(im));
    }

    fn lit_count(im: &Image) -> u64 {
        im.pixels.iter().filter(|p| p[0] > 0.0).count() as u64
    }

    /// A scene with every light type, a textured phong + diffuse sum and an
    /// area light, rendered with a BVH.
    fn busy_scene(bvh: bool) -> SceneBuilder {
        let mut b = SceneBuilder::new();
        b.bvh = bvh;
        b.textures.push(TextureDesc {
            name: "checker".into(),
            width: 2,
            height: 2,
            filter: Filter::Nearest,
            repeat: true,
            color_space: ColorSpace::Srgb,
            first_texel: 0,
        });
        for v in [0.9, 0.1, 0.1, 0.9] {
            b.texels.push(Texel {
                rgba: [v, v, v, 1.0],
            });
        }
        let m = b.material(Material {
            name: "mix".into(),
            nodes: vec![
                BsdfNode::Diffuse {
                    albedo: ColorSource::Texture { texture: 0 },
                },
                BsdfNode::Phong {
                    albedo: ColorSource::Const([0.3; 3]),
                    sharpness: formats::ScalarSource::Const(20.0),
                },
                BsdfNode::Sum(vec![0, 1]),
                BsdfNode::BumpMap {
                    texture: 0,
                    scale: 0.01,
                    channel: 0,
                    inner: 2,
                },
            ],
            root: 3,
        });
        b.quad_z(0.0, 3.0, m);
        b.quad_z(0.5, 0.4, 0);
        b.area_light_quad_facing_down(3.0, 0.5, 4.0);
        b.light(Light::Point {
            position: [1.0, 1.0, 2.0],
            power: [30.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        });
        b.light(Light::Spot {
            position: [-1.0, 0.0, 3.0],
            direction: [0.0, 0.0, -1.0],
            power: [40.0, 20.0, 10.0],
            cutoff_deg: 30.0,
            sharpness: 4.0,
            attenuation: [1.0, 0.0, 0.5],
        });
        let towards = Vec3::new(0.3, 0.0, -1.0).normalize().to_array();
        b.light(Light::Directional {
            direction: towards,
            irradiance: [0.2; 3],
        });
        b.camera.width = 40;
        b.camera.height = 30;
        b
    }

    /// Without the `shadows` feature (the compiler's proof that nothing
    /// can cast one, here a single quad under its lights) no shadow ray is
    /// traced and the image is the one the traced shadow rays give.
    #[test]
    fn a_scene_without_shadows_traces_no_shadow_rays_and_looks_the_same() {
        for renderer in [
            Renderer::Raycasting,
            Renderer::Pathtracing {
                samples_per_pixel: 2,
                direct_only: false,
            },
        ] {
            let mut b = quad_with_point_light();
            b.area_light_quad_facing_down(3.0, 0.5, 2.0);
            b.renderer = renderer;
            let traced = render_bytes(&b.finish(), &RenderOptions::default()).unwrap();
            b.no_shadows = true;
            let untraced = render_bytes(&b.finish(), &RenderOptions::default()).unwrap();
            assert!(traced.stats.shadow_rays > 0);
            assert_eq!(untraced.stats.shadow_rays, 0);
            assert_eq!(traced.image, untraced.image, "{renderer:?}");
        }
    }

    #[test]
    fn busy_scene_is_finite_and_independent_of_threads_and_intersector() {
        let mut b = busy_scene(false);
        let linear = b.finish();
        b.bvh = true;
        let bvh = b.finish();
        let one = RenderOptions {
            seed: 3,
            threads: Some(1),
            ..Default::default()
        };
        let two = RenderOptions {
            seed: 3,
            threads: Some(2),
            ..Default::default()
        };
        let a = render_bytes(&linear, &one).unwrap();
        assert_finite(&a.image);
        assert_eq!(a.intersector, "linear");
        let c = render_bytes(&linear, &two).unwrap();
        assert_eq!(a.image, c.image, "image depends on the thread count");
        assert_eq!(a.stats, c.stats);
        let d = render_bytes(
            &bvh,
            &RenderOptions {
                blob_intersector: true,
                ..two.clone()
            },
        )
        .unwrap();
        assert_eq!(d.intersector, "bvh");
        assert_eq!(a.image, d.image, "bvh and linear disagree");
        // Without the tree (where the CPU has the lanes for it).
        let f = render_bytes(&bvh, &two).unwrap();
        assert!(
            ["bvh", "flat"].contains(&f.intersector),
            "{}",
            f.intersector
        );
        assert_eq!(a.image, f.image, "{} and linear disagree", f.intersector);
        // Another seed changes the area light samples only.
        let e = render_bytes(
            &linear,
            &RenderOptions {
                seed: 4,
                ..Default::default()
            },
        )
        .unwrap();
        assert_ne!(a.image, e.image);
        assert!(lit_count(&a.image) > 0);
    }

    #[test]
    fn renders_started_inside_the_pool_at_once_finish_and_agree() {
        // The tile driver broadcasts to every thread of the current pool.
        // Renders started from that pool's own workers, several at once,
        // must neither wait on each other forever nor differ.
        let blob = busy_scene(false).finish();
        let opts = RenderOptions {
            seed: 3,
            ..Default::default()
        };
        let alone = render_bytes(&blob, &opts).unwrap().image;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let images: Vec<Image> = pool.install(|| {
            use rayon::prelude::*;
            (0..4)
                .into_par_iter()
                .map(|_| render_bytes(&blob, &opts).unwrap().image)
                .collect()
        });
        for im in &images {
            assert_eq!(*im, alone);
        }
    }

    #[test]
    fn emitter_seen_from_its_front_shows_its_radiance() {
        let mut b = SceneBuilder::new();
        // An emitter at z = 0 under the camera, flipped to face up (+z) by
        // swapping two vertices of each triangle.
        b.area_light_quad_facing_down(0.0, 3.0, 2.5);
        for t in b.triangles.iter_mut() {
            t.v.swap(1, 2);
        }
        let out = render_bytes(&b.finish(), &RenderOptions::default()).unwrap();
        assert_eq!(out.image.get(16, 16), [2.5; 3]);
        assert_eq!(
            out.stats.shadow_rays, 0,
            "a null material needs no shadow rays"
        );
    }

    #[test]
    fn spp_override_is_reported_for_raycasting() {
        let out = render_bytes(
            &quad_with_point_light().finish(),
            &RenderOptions {
                spp: Some(8),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(out.warnings.len(), 1);
        assert!(out.warnings[0].contains("--spp"));
    }

    #[test]
    fn empty_scene_renders_black() {
        let mut b = SceneBuilder::new();
        b.light(Light::Point {
            position: [0.0; 3],
            power: [1.0; 3],
            attenuation: [0.0, 0.0, 1.0],
        });
        let out = render_bytes(&b.finish(), &RenderOptions::default()).unwrap();
        assert!(out.image.pixels.iter().all(|p| *p == [0.0; 3]));
    }
}
