//! The kiln render kernel: maps a compiled blob and renders it.
//!
//! The kernel never sees XML, OBJ files or image decoders: everything it
//! knows about a scene comes from a blob written by `scenec` and validated by
//! [`formats::Blob::parse`]. Its stages, one module each:
//!
//! - [`load`]: memory-map a blob file and validate it (the only `unsafe`).
//! - [`geometry`]: rays, the watertight ray/triangle test, the linear and BVH
//!   intersectors, error bounds and offset ray origins for spawned rays.
//! - [`sampling`]: the per-(seed, pixel, sample) random number streams and the
//!   small sampling routines the lights need.
//! - [`shading`]: surface points, shading frames, textures, normal and bump
//!   maps, and BSDF evaluation from the manifest's material trees.
//! - [`lights`]: direct illumination from point, spot, directional and area
//!   lights, each with one shadow ray.
//! - [`camera`]: the pinhole camera of SEMANTICS §8.
//! - [`scene`]: everything above assembled once per render.
//! - [`render`]: the renderers (one module each), tiled over rayon.
//! - [`variant`]: the feature sets render code is specialised to, and the
//!   choice of one for a scene.
//! - `simd8` (x86_64): eight-lane AVX2 arithmetic for the code that works
//!   across samples (diffuse light samples and continuations).
//! - [`film`]: the image and its encoders (PNG, EXR, PFM), written atomically.
//! - [`info`]: the summary `kernel info` prints.
//! - [`trace`]: `kernel trace`, timing a file of rays against the intersector.
//!
//! A typical end-to-end use:
//!
//! ```no_run
//! let file = kernel::load::open("scene.bin".as_ref())?;
//! let blob = file.parse()?;
//! let out = kernel::render::render(&blob, &kernel::render::RenderOptions::default())?;
//! kernel::film::write(&out.image, "out.png".as_ref())?;
//! # Ok::<(), kernel::Error>(())
//! ```

pub mod camera;
pub mod converge;
pub mod film;
pub mod geometry;
pub mod info;
pub mod lights;
pub mod load;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shading;
#[cfg(target_arch = "x86_64")]
mod simd8;
pub mod trace;
pub mod variant;

#[cfg(test)]
mod chi2;
#[doc(hidden)]
pub mod testutil;

/// Any error the kernel reports, with the exit code it maps to.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Load(#[from] load::LoadError),
    #[error(transparent)]
    Render(#[from] render::RenderError),
    #[error(transparent)]
    Film(#[from] film::FilmError),
}

impl Error {
    /// The process exit code: 1 for bad input, 2 for bad usage.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Load(_) | Error::Render(_) => 1,
            Error::Film(e) => e.exit_code(),
        }
    }
}
