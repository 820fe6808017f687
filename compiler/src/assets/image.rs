//! Texture images: PNG, JPEG, OpenEXR and Radiance HDR decoded to linear RGBA
//! floats (SEMANTICS.md §6).
//!
//! - Row 0 of a [`TextureImage`] is the image's *bottom* row, so texture
//!   coordinate (0, 0) is the bottom-left corner as in OBJ; texel (i, j) has
//!   its centre at ((i + 0.5) / w, (j + 0.5) / h).
//! - 8- and 16-bit images used as [`Usage::Albedo`] are sRGB-decoded with the
//!   exact sRGB EOTF; [`Usage::Data`] (normal, bump, sharpness maps) keeps
//!   them linear (v / 255, v / 65535). Alpha is always linear. Float images
//!   (EXR, HDR) are linear in both usages. Embedded colour profiles and PNG
//!   gamma chunks are ignored: integer images are taken to be sRGB.
//! - Grey images are spread to r = g = b; a missing alpha is 1.
//! - The header is read first: an image larger than [`MAX_TEXTURE_SIZE`] in
//!   either dimension is an error before any pixel memory is allocated, and
//!   the decoders run under an allocation limit.
//! - A float image with a NaN or infinite texel is an error (no NaN may reach
//!   the film).

use std::io::Cursor;
use std::path::Path;
use std::sync::OnceLock;

use ::image::{DynamicImage, ImageError, ImageFormat, ImageReader, Limits};
use rayon::prelude::*;

use super::{read_file, AssetError};

/// The largest accepted width and height of a texture image.
pub const MAX_TEXTURE_SIZE: u32 = 16384;

/// What a texture's values mean, which decides how integer images decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Usage {
    /// Colour (albedo): integer images are sRGB-encoded.
    Albedo,
    /// Data (normal, bump, sharpness): integer images are linear.
    Data,
}

/// A decoded texture: `width * height` linear RGBA texels, row by row from
/// the image's bottom row up.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 4]>,
}

impl TextureImage {
    /// The texel in column `x` of row `y` (row 0 is the bottom), if inside.
    pub fn texel(&self, x: u32, y: u32) -> Option<[f32; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = y as usize * self.width as usize + x as usize;
        self.texels.get(i).copied()
    }
}

/// The exact sRGB EOTF: encoded value in [0, 1] to linear.
fn srgb_eotf(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The linear value of an 8-bit sRGB-encoded channel (table computed once).
pub fn srgb_to_linear(v: u8) -> f32 {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    let table = TABLE.get_or_init(|| std::array::from_fn(|i| srgb_eotf(i as f64 / 255.0) as f32));
    table[usize::from(v)]
}

/// The linear value of a 16-bit sRGB-encoded channel (table computed once,
/// on first use).
fn srgb16_to_linear(v: u16) -> f32 {
    static TABLE: OnceLock<Vec<f32>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=u16::MAX)
            .map(|i| srgb_eotf(f64::from(i) / 65535.0) as f32)
            .collect()
    });
    table.get(usize::from(v)).copied().unwrap_or(1.0)
}

/// Loads and decodes the image at `path` for `usage`.
pub fn load_texture(path: &Path, usage: Usage) -> Result<TextureImage, AssetError> {
    let bytes = read_file(path)?;
    decode_texture(&bytes, path, usage)
}

const SUPPORTED: &str = "PNG, JPEG, OpenEXR or Radiance HDR";

/// Decodes image bytes read from `path` (the path is only used in messages
/// and, when the content is not recognised, for its extension).
pub fn decode_texture(bytes: &[u8], path: &Path, usage: Usage) -> Result<TextureImage, AssetError> {
    let format = image_format(bytes, path)?;
    let decode_error = |e: ImageError| AssetError::image(path, format!("cannot be decoded: {e}"));

    // The header alone, to refuse oversized images before allocating (with
    // no limits here: the decoders' default budget would refuse legal sizes).
    let mut header = ImageReader::with_format(Cursor::new(bytes), format);
    header.no_limits();
    let (width, height) = header.into_dimensions().map_err(decode_error)?;
    if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE {
        return Err(AssetError::TooLarge {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    if width == 0 || height == 0 {
        return Err(AssetError::image(
            path,
            format!("is {width} x {height}: it has no pixels"),
        ));
    }

    let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
    let mut limits = Limits::no_limits();
    limits.max_image_width = Some(MAX_TEXTURE_SIZE);
    limits.max_image_height = Some(MAX_TEXTURE_SIZE);
    // Twice the largest legal image in RGBA f32: room for a decoder's copy.
    limits.max_alloc = Some(2 * 16 * u64::from(MAX_TEXTURE_SIZE) * u64::from(MAX_TEXTURE_SIZE));
    reader.limits(limits);
    let image = reader.decode().map_err(decode_error)?;
    if image.width() != width || image.height() != height {
        return Err(AssetError::image(
            path,
            "cannot be decoded: its size changed while decoding",
        ));
    }

    let texels = to_linear_rgba(&image, usage)
        .ok_or_else(|| AssetError::image(path, "is too large for the available memory"))?;
    if texels.par_iter().any(|t| t.iter().any(|c| !c.is_finite())) {
        return Err(AssetError::image(
            path,
            "has texels that are not finite (NaN or infinity)",
        ));
    }
    Ok(TextureImage {
        width,
        height,
        texels,
    })
}

/// The format of the image bytes: from the content, else from the extension;
/// it must be one this build can read.
fn image_format(bytes: &[u8], path: &Path) -> Result<ImageFormat, AssetError> {
    let format = match ::image::guess_format(bytes) {
        Ok(format) => format,
        Err(_) => match ImageFormat::from_path(path) {
            // The name promises a format the content does not start with.
            Ok(format) if format.reading_enabled() => {
                return Err(AssetError::image(
                    path,
                    format!("is not a valid {} file", format_name(format)),
                ))
            }
            _ => {
                return Err(AssetError::image(
                    path,
                    format!("is not in a supported image format ({SUPPORTED})"),
                ))
            }
        },
    };
    if !format.reading_enabled() {
        return Err(AssetError::image(
            path,
            format!(
                "is in the {} format, which is not supported (use {SUPPORTED})",
                format_name(format)
            ),
        ));
    }
    Ok(format)
}

fn format_name(format: ImageFormat) -> String {
    match format {
        ImageFormat::Png => "PNG".into(),
        ImageFormat::Jpeg => "JPEG".into(),
        ImageFormat::OpenExr => "OpenEXR".into(),
        ImageFormat::Hdr => "Radiance HDR".into(),
        other => format!("{other:?}").to_uppercase(),
    }
}

/// Converts a decoded image to linear RGBA, flipping it so row 0 is the
/// bottom. `None` if the output cannot be allocated.
fn to_linear_rgba(image: &DynamicImage, usage: Usage) -> Option<Vec<[f32; 4]>> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let albedo = usage == Usage::Albedo;
    let u8c = |v: u8| {
        if albedo {
            srgb_to_linear(v)
        } else {
            f32::from(v) / 255.0
        }
    };
    let u16c = |v: u16| {
        if albedo {
            srgb16_to_linear(v)
        } else {
            f32::from(v) / 65535.0
        }
    };
    let a8 = |v: u8| f32::from(v) / 255.0;
    let a16 = |v: u16| f32::from(v) / 65535.0;
    match image {
        DynamicImage::ImageLuma8(b) => flip_map::<1, _>(b.as_raw(), w, h, |p| {
            let l = u8c(p[0]);
            [l, l, l, 1.0]
        }),
        DynamicImage::ImageLumaA8(b) => flip_map::<2, _>(b.as_raw(), w, h, |p| {
            let l = u8c(p[0]);
            [l, l, l, a8(p[1])]
        }),
        DynamicImage::ImageRgb8(b) => {
            flip_map::<3, _>(b.as_raw(), w, h, |p| [u8c(p[0]), u8c(p[1]), u8c(p[2]), 1.0])
        }
        DynamicImage::ImageRgba8(b) => flip_map::<4, _>(b.as_raw(), w, h, |p| {
            [u8c(p[0]), u8c(p[1]), u8c(p[2]), a8(p[3])]
        }),
        DynamicImage::ImageLuma16(b) => flip_map::<1, _>(b.as_raw(), w, h, |p| {
            let l = u16c(p[0]);
            [l, l, l, 1.0]
        }),
        DynamicImage::ImageLumaA16(b) => flip_map::<2, _>(b.as_raw(), w, h, |p| {
            let l = u16c(p[0]);
            [l, l, l, a16(p[1])]
        }),
        DynamicImage::ImageRgb16(b) => flip_map::<3, _>(b.as_raw(), w, h, |p| {
            [u16c(p[0]), u16c(p[1]), u16c(p[2]), 1.0]
        }),
        DynamicImage::ImageRgba16(b) => flip_map::<4, _>(b.as_raw(), w, h, |p| {
            [u16c(p[0]), u16c(p[1]), u16c(p[2]), a16(p[3])]
        }),
        DynamicImage::ImageRgb32F(b) => {
            flip_map::<3, _>(b.as_raw(), w, h, |p| [p[0], p[1], p[2], 1.0])
        }
        DynamicImage::ImageRgba32F(b) => {
            flip_map::<4, _>(b.as_raw(), w, h, |p| [p[0], p[1], p[2], p[3]])
        }
        // A layout added to `image` later: taken as linear.
        other => {
            let rgba = other.to_rgba32f();
            flip_map::<4, _>(rgba.as_raw(), w, h, |p| [p[0], p[1], p[2], p[3]])
        }
    }
}

/// Maps `C`-channel pixels of a `w x h` top-down buffer to RGBA texels,
/// bottom row first, in parallel over rows.
fn flip_map<const C: usize, T: Copy + Sync>(
    data: &[T],
    w: usize,
    h: usize,
    f: impl Fn(&[T]) -> [f32; 4] + Sync,
) -> Option<Vec<[f32; 4]>> {
    let n = w.checked_mul(h)?;
    let data = data.get(..n.checked_mul(C)?)?;
    if n == 0 {
        return Some(Vec::new());
    }
    let mut out: Vec<[f32; 4]> = Vec::new();
    out.try_reserve_exact(n).ok()?;
    out.resize(n, [0.0; 4]);
    out.par_chunks_mut(w)
        .zip(data.par_chunks_exact(w * C).rev())
        .for_each(|(dst, src)| {
            for (d, s) in dst.iter_mut().zip(src.chunks_exact(C)) {
                *d = f(s);
            }
        });
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::image::{ImageBuffer, LumaA, Rgb, Rgba, RgbaImage};
    use std::path::PathBuf;

    fn temp() -> tempfile::TempDir {
        tempfile::tempdir().unwrap()
    }

    /// A 2x2 PNG: top row red, green; bottom row blue, (128, 128, 128, 64).
    fn two_by_two(dir: &tempfile::TempDir) -> PathBuf {
        let mut img = RgbaImage::new(2, 2);
        img.put_pixel(0, 0, Rgba([255, 0, 0, 255]));
        img.put_pixel(1, 0, Rgba([0, 255, 0, 255]));
        img.put_pixel(0, 1, Rgba([0, 0, 255, 255]));
        img.put_pixel(1, 1, Rgba([128, 128, 128, 64]));
        let p = dir.path().join("2x2.png");
        img.save(&p).unwrap();
        p
    }

    #[test]
    fn srgb_table() {
        assert_eq!(srgb_to_linear(0), 0.0);
        assert_eq!(srgb_to_linear(255), 1.0);
        assert!((srgb_to_linear(128) - 0.215_860_5).abs() < 1e-6);
        // The linear segment.
        assert!((srgb_to_linear(10) - (10.0 / 255.0 / 12.92) as f32).abs() < 1e-9);
        assert!((1..=255u8).all(|v| srgb_to_linear(v) > srgb_to_linear(v - 1)));
        assert_eq!(srgb16_to_linear(0), 0.0);
        assert_eq!(srgb16_to_linear(65535), 1.0);
        assert!((srgb16_to_linear(257 * 128) - srgb_to_linear(128)).abs() < 1e-7);
    }

    #[test]
    fn orientation_and_srgb_decode() {
        let dir = temp();
        let t = load_texture(&two_by_two(&dir), Usage::Albedo).unwrap();
        assert_eq!((t.width, t.height), (2, 2));
        assert_eq!(t.texels.len(), 4);
        // The PNG's top-left pixel is in the last row.
        assert_eq!(t.texel(0, 1), Some([1.0, 0.0, 0.0, 1.0]));
        assert_eq!(t.texel(1, 1), Some([0.0, 1.0, 0.0, 1.0]));
        assert_eq!(t.texel(0, 0), Some([0.0, 0.0, 1.0, 1.0]));
        let grey = t.texel(1, 0).unwrap();
        for c in &grey[..3] {
            assert!((c - 0.215_860_5).abs() < 1e-6, "{grey:?}");
        }
        // Alpha stays linear.
        assert!((grey[3] - 64.0 / 255.0).abs() < 1e-7);
        assert_eq!(t.texel(2, 0), None);
    }

    #[test]
    fn data_usage_is_linear() {
        let dir = temp();
        let t = load_texture(&two_by_two(&dir), Usage::Data).unwrap();
        let grey = t.texel(1, 0).unwrap();
        assert_eq!(
            grey,
            [128.0 / 255.0, 128.0 / 255.0, 128.0 / 255.0, 64.0 / 255.0]
        );
        assert_eq!(t.texel(0, 1), Some([1.0, 0.0, 0.0, 1.0]));
    }

    #[test]
    fn grey_alpha_png() {
        let dir = temp();
        let p = dir.path().join("ga.png");
        // 1 wide, 2 high: top (128, 255), bottom (0, 10).
        let img: ImageBuffer<LumaA<u8>, Vec<u8>> =
            ImageBuffer::from_raw(1, 2, vec![128, 255, 0, 10]).unwrap();
        img.save(&p).unwrap();
        let t = load_texture(&p, Usage::Albedo).unwrap();
        assert_eq!((t.width, t.height), (1, 2));
        assert_eq!(t.texels[0], [0.0, 0.0, 0.0, 10.0 / 255.0]);
        let l = srgb_to_linear(128);
        assert_eq!(t.texels[1], [l, l, l, 1.0]);
        let t = load_texture(&p, Usage::Data).unwrap();
        let l = 128.0 / 255.0;
        assert_eq!(t.texels[1], [l, l, l, 1.0]);
    }

    #[test]
    fn sixteen_bit_png() {
        let dir = temp();
        let p = dir.path().join("16.png");
        let img: ImageBuffer<Rgb<u16>, Vec<u16>> =
            ImageBuffer::from_raw(1, 1, vec![0, 32896, 65535]).unwrap();
        img.save(&p).unwrap();
        let t = load_texture(&p, Usage::Albedo).unwrap();
        let [r, g, b, a] = t.texels[0];
        assert_eq!((r, b, a), (0.0, 1.0, 1.0));
        assert!((g - srgb_eotf(32896.0 / 65535.0) as f32).abs() < 1e-7);
        assert!((g - 0.215_860_5).abs() < 1e-6);
        let t = load_texture(&p, Usage::Data).unwrap();
        assert!((t.texels[0][1] - 32896.0 / 65535.0).abs() < 1e-7);
    }

    #[test]
    fn exr_round_trip_is_linear() {
        let dir = temp();
        let p = dir.path().join("t.exr");
        // 2 wide, 1 high... plus a second row to check the flip.
        let values = vec![
            0.25, 2.5, 100.0, 1.0, /**/ 0.0, 0.5, 0.75, 0.5, //
            3.0, 0.0, 0.125, 1.0, /**/ 1e-3, 7.0, 0.0, 0.0,
        ];
        let img: ImageBuffer<Rgba<f32>, Vec<f32>> =
            ImageBuffer::from_raw(2, 2, values.clone()).unwrap();
        img.save(&p).unwrap();
        for usage in [Usage::Albedo, Usage::Data] {
            let t = load_texture(&p, usage).unwrap();
            assert_eq!((t.width, t.height), (2, 2));
            // Top row of the file is row 1.
            assert_eq!(t.texel(0, 1), Some([0.25, 2.5, 100.0, 1.0]));
            assert_eq!(t.texel(1, 1), Some([0.0, 0.5, 0.75, 0.5]));
            assert_eq!(t.texel(0, 0), Some([3.0, 0.0, 0.125, 1.0]));
            assert_eq!(t.texel(1, 0), Some([1e-3, 7.0, 0.0, 0.0]));
        }
    }

    #[test]
    fn hdr_is_linear() {
        let dir = temp();
        let p = dir.path().join("t.hdr");
        let img: ImageBuffer<Rgb<f32>, Vec<f32>> =
            ImageBuffer::from_raw(1, 2, vec![0.5, 2.0, 8.0, 1.0, 1.0, 1.0]).unwrap();
        img.save(&p).unwrap();
        let t = load_texture(&p, Usage::Albedo).unwrap();
        assert_eq!(t.texels[1], [0.5, 2.0, 8.0, 1.0]);
        assert_eq!(t.texels[0], [1.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn non_finite_float_texels_are_errors() {
        let dir = temp();
        let p = dir.path().join("nan.exr");
        let img: ImageBuffer<Rgba<f32>, Vec<f32>> =
            ImageBuffer::from_raw(1, 1, vec![f32::NAN, 0.0, 0.0, 1.0]).unwrap();
        img.save(&p).unwrap();
        let e = load_texture(&p, Usage::Data).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }

    #[test]
    fn missing_file() {
        let e = load_texture(Path::new("tex/wood.png"), Usage::Albedo).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot open `tex/wood.png`: No such file or directory"
        );
    }

    #[test]
    fn unsupported_and_corrupt_files() {
        let dir = temp();
        let p = Path::new("x.bmp");
        let e = decode_texture(b"BM\x00\x00\x00\x00\x00\x00", p, Usage::Albedo).unwrap_err();
        assert_eq!(
            e.to_string(),
            "image `x.bmp`: is in the BMP format, which is not supported \
             (use PNG, JPEG, OpenEXR or Radiance HDR)"
        );
        let e = decode_texture(b"hello world", Path::new("notes.txt"), Usage::Albedo)
            .unwrap_err()
            .to_string();
        assert!(e.contains("is not in a supported image format"), "{e}");
        let e = decode_texture(b"hello world", Path::new("a.png"), Usage::Albedo)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "image `a.png`: is not a valid PNG file");

        // A real PNG cut short.
        let png = std::fs::read(two_by_two(&dir)).unwrap();
        for cut in [8, 20, 40, png.len() - 13] {
            let e = decode_texture(&png[..cut], Path::new("cut.png"), Usage::Albedo)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("image `cut.png`: cannot be decoded"), "{e}");
        }
        // Flipped bytes in the middle never panic.
        for i in 8..png.len() {
            let mut bad = png.clone();
            bad[i] ^= 0x5a;
            let _ = decode_texture(&bad, Path::new("bad.png"), Usage::Albedo);
        }
        let e = decode_texture(&[], Path::new("empty.jpg"), Usage::Albedo)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "image `empty.jpg`: is not a valid JPEG file");
    }

    #[test]
    fn corrupt_files_of_every_format_never_panic() {
        let dir = temp();
        let mut files = Vec::new();
        let rgb: ImageBuffer<Rgb<u8>, Vec<u8>> =
            ImageBuffer::from_fn(5, 3, |x, y| Rgb([x as u8 * 40, y as u8 * 80, 7]));
        let p = dir.path().join("t.jpg");
        rgb.save(&p).unwrap();
        files.push(p);
        let f: ImageBuffer<Rgba<f32>, Vec<f32>> =
            ImageBuffer::from_fn(3, 2, |x, y| Rgba([x as f32, y as f32, 0.5, 1.0]));
        let p = dir.path().join("t.exr");
        f.save(&p).unwrap();
        files.push(p);
        let h: ImageBuffer<Rgb<f32>, Vec<f32>> =
            ImageBuffer::from_fn(3, 2, |x, y| Rgb([x as f32, y as f32, 0.5]));
        let p = dir.path().join("t.hdr");
        h.save(&p).unwrap();
        files.push(p);
        for p in files {
            let good = std::fs::read(&p).unwrap();
            let t = decode_texture(&good, &p, Usage::Albedo).unwrap();
            assert_eq!(t.texels.len(), (t.width * t.height) as usize);
            for cut in (0..good.len()).step_by(7) {
                let _ = decode_texture(&good[..cut], &p, Usage::Albedo);
            }
            for i in 0..good.len() {
                for flip in [0x01, 0x80, 0xff] {
                    let mut bad = good.clone();
                    bad[i] ^= flip;
                    let _ = decode_texture(&bad, &p, Usage::Data);
                }
            }
        }
    }

    /// A PNG header (signature, IHDR claiming `w x h` RGBA8 pixels, and an
    /// empty IDAT): an oversized one must be refused from the header alone.
    fn png_header(w: u32, h: u32) -> Vec<u8> {
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(b"IHDR");
        ihdr.extend_from_slice(&w.to_be_bytes());
        ihdr.extend_from_slice(&h.to_be_bytes());
        ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
        let crc = crc32(&ihdr);
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend_from_slice(&13u32.to_be_bytes());
        png.extend_from_slice(&ihdr);
        png.extend_from_slice(&crc.to_be_bytes());
        png.extend_from_slice(&0u32.to_be_bytes());
        png.extend_from_slice(b"IDAT");
        png.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
        png
    }

    fn crc32(data: &[u8]) -> u32 {
        let mut crc = 0xffff_ffffu32;
        for &b in data {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ 0xedb8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    #[test]
    fn oversized_images_are_refused_before_decoding() {
        let e =
            decode_texture(&png_header(20000, 100), Path::new("x.png"), Usage::Albedo).unwrap_err();
        assert_eq!(
            e,
            AssetError::TooLarge {
                path: "x.png".into(),
                width: 20000,
                height: 100
            }
        );
        assert_eq!(
            e.to_string(),
            "image `x.png` is 20000 x 100, larger than the 16384 x 16384 limit"
        );
        let e =
            decode_texture(&png_header(16, 1 << 30), Path::new("y.png"), Usage::Data).unwrap_err();
        assert!(
            matches!(
                e,
                AssetError::TooLarge {
                    height: 1073741824,
                    ..
                }
            ),
            "{e}"
        );
        // At the limit the header is accepted, and the missing pixel data is
        // reported as corruption (without allocating the image first).
        let e = decode_texture(&png_header(16384, 1), Path::new("z.png"), Usage::Data)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("image `z.png`: cannot be decoded"), "{e}");
    }
}
