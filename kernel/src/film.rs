//! The film: a linear RGB image and its encoders (SEMANTICS §11).
//!
//! The format follows the output's extension: `.png` is 8-bit sRGB of the
//! image clamped to [0, 1]; `.exr` and `.pfm` keep linear `f32`. Any other
//! extension is a usage error, found before rendering by [`Format::from_path`].
//! Files are written to a temporary file in the same directory and renamed
//! into place, so a failed or interrupted write never leaves a partial image.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A linear RGB image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// Row-major, `width * height` pixels.
    pub pixels: Vec<[f32; 3]>,
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            pixels: vec![[0.0; 3]; width as usize * height as usize],
        }
    }

    fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[self.index(x, y)]
    }

    pub fn set(&mut self, x: u32, y: u32, v: [f32; 3]) {
        let i = self.index(x, y);
        self.pixels[i] = v;
    }
}

/// An output file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Exr,
    Pfm,
}

/// Why an image could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FilmError {
    #[error("{}: unknown output format (use .png, .exr or .pfm)", path.display())]
    UnknownExtension { path: PathBuf },
    #[error("{}: cannot write the image: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: cannot encode the image: {why}", path.display())]
    Encode { path: PathBuf, why: String },
}

impl FilmError {
    /// 2 for a bad output name (usage), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            FilmError::UnknownExtension { .. } => 2,
            _ => 1,
        }
    }
}

impl Format {
    /// The format named by the extension of `path` (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, FilmError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            Some("pfm") => Ok(Format::Pfm),
            _ => Err(FilmError::UnknownExtension {
                path: path.to_owned(),
            }),
        }
    }
}

/// The sRGB transfer function of a linear value, clamped to [0, 1].
pub fn linear_to_srgb(v: f32) -> f32 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear value as an 8-bit sRGB code.
pub fn linear_to_srgb8(v: f32) -> u8 {
    (linear_to_srgb(v) * 255.0 + 0.5) as u8
}

/// The 8-bit sRGB bytes of the image (RGB, row 0 at the top).
pub fn srgb8_bytes(image: &Image) -> Vec<u8> {
    image
        .pixels
        .iter()
        .flat_map(|p| p.map(linear_to_srgb8))
        .collect()
}

/// Writes `image` to `path` in the format its extension names, atomically.
pub fn write(image: &Image, path: &Path) -> Result<(), FilmError> {
    let format = Format::from_path(path)?;
    let io = |source| FilmError::Io {
        path: path.to_owned(),
        source,
    };
    write_atomically(path, &io, |file| {
        let mut out = BufWriter::new(file);
        encode(image, format, &mut out).map_err(|why| match why {
            EncodeError::Io(source) => FilmError::Io {
                path: path.to_owned(),
                source,
            },
            EncodeError::Image(why) => FilmError::Encode {
                path: path.to_owned(),
                why,
            },
        })?;
        out.flush().map_err(&io)
    })
}

/// Creates `path` atomically: `fill` writes a temporary file in the same
/// folder, which is made 0644 (tempfile creates 0600; outputs are ordinary
/// files) and renamed into place. On any error the temporary file is
/// removed and `path` is untouched.
pub fn write_atomically<E>(
    path: &Path,
    io: &dyn Fn(std::io::Error) -> E,
    fill: impl FnOnce(&mut std::fs::File) -> Result<(), E>,
) -> Result<(), E> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".kernel-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io)?;
    fill(tmp.as_file_mut())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(io)?;
    }
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

enum EncodeError {
    Io(std::io::Error),
    Image(String),
}

fn encode<W: Write + std::io::Seek>(
    image: &Image,
    format: Format,
    out: &mut W,
) -> Result<(), EncodeError> {
    use image::ImageEncoder;
    let (w, h) = (image.width, image.height);
    let img_err = |e: image::ImageError| match e {
        image::ImageError::IoError(e) => EncodeError::Io(e),
        e => EncodeError::Image(e.to_string()),
    };
    match format {
        Format::Png => image::codecs::png::PngEncoder::new(out)
            .write_image(&srgb8_bytes(image), w, h, image::ExtendedColorType::Rgb8)
            .map_err(img_err),
        Format::Exr => {
            let floats: Vec<f32> = image
                .pixels
                .iter()
                .flatten()
                .map(|v| if v.is_finite() { *v } else { 0.0 })
                .collect();
            image::codecs::openexr::OpenExrEncoder::new(out)
                .write_image(
                    bytemuck::cast_slice(&floats),
                    w,
                    h,
                    image::ExtendedColorType::Rgb32F,
                )
                .map_err(img_err)
        }
        Format::Pfm => write_pfm(image, out).map_err(EncodeError::Io),
    }
}

/// Portable float map: little-endian (negative scale), rows bottom to top.
fn write_pfm<W: Write>(image: &Image, out: &mut W) -> std::io::Result<()> {
    write!(out, "PF\n{} {}\n-1.0\n", image.width, image.height)?;
    for y in (0..image.height).rev() {
        for x in 0..image.width {
            for v in image.get(x, y) {
                out.write_all(&(if v.is_finite() { v } else { 0.0 }).to_le_bytes())?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient() -> Image {
        let mut im = Image::new(3, 2);
        im.set(0, 0, [0.0, 0.5, 1.0]);
        im.set(2, 1, [2.0, 0.001, 0.25]);
        im
    }

    #[test]
    fn srgb_encoding() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(5.0), 255);
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert_eq!(linear_to_srgb8(0.5), 188);
        assert_eq!(linear_to_srgb8(0.18), 118);
    }

    #[test]
    fn extension_picks_the_format() {
        assert_eq!(
            Format::from_path(Path::new("a/b.png")).unwrap(),
            Format::Png
        );
        assert_eq!(Format::from_path(Path::new("b.EXR")).unwrap(), Format::Exr);
        assert_eq!(Format::from_path(Path::new("b.pfm")).unwrap(), Format::Pfm);
        for bad in ["b.jpg", "b", "b.png.tmp"] {
            let e = Format::from_path(Path::new(bad)).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains("unknown output format"));
        }
    }

    #[test]
    fn writes_png_exr_and_pfm_that_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let im = gradient();
        let png = dir.path().join("o.png");
        write(&im, &png).unwrap();
        let back = image::open(&png).unwrap().to_rgb8();
        assert_eq!(back.dimensions(), (3, 2));
        assert_eq!(back.get_pixel(0, 0).0, [0, 188, 255]);
        assert_eq!(back.get_pixel(2, 1).0, [255, linear_to_srgb8(0.001), 137]);

        let exr = dir.path().join("o.exr");
        write(&im, &exr).unwrap();
        let back = image::open(&exr).unwrap().to_rgb32f();
        assert_eq!(back.get_pixel(2, 1).0, [2.0, 0.001, 0.25]);
        assert_eq!(back.get_pixel(0, 0).0, [0.0, 0.5, 1.0]);

        let pfm = dir.path().join("o.pfm");
        write(&im, &pfm).unwrap();
        let bytes = std::fs::read(&pfm).unwrap();
        let header = b"PF\n3 2\n-1.0\n";
        assert_eq!(&bytes[..header.len()], header);
        assert_eq!(bytes.len(), header.len() + 3 * 2 * 3 * 4);
        // First stored row is the bottom one: pixel (0, 1) then (1, 1), (2, 1).
        let f =
            |i: usize| f32::from_le_bytes(bytes[header.len() + 4 * i..][..4].try_into().unwrap());
        assert_eq!([f(6), f(7), f(8)], [2.0, 0.001, 0.25]);
        assert_eq!([f(9), f(10), f(11)], [0.0, 0.5, 1.0]);

        // Nothing but the three images is left behind.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such/dir/o.png");
        let e = write(&gradient(), &missing).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("cannot write"), "{e}");
        // Writing onto a directory fails at the rename and cleans up.
        let sub = dir.path().join("d.png");
        std::fs::create_dir(&sub).unwrap();
        assert!(write(&gradient(), &sub).is_err());
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}
