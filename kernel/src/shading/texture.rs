//! Texture look-ups (SEMANTICS §6).
//!
//! uv (0,0) is the image's bottom-left corner and row 0 of the texel data is
//! the image's bottom row, so texel (i, j) is centred at
//! `((i + 0.5)/w, (j + 0.5)/h)`. `nearest` returns the texel whose cell
//! `[i/w, (i+1)/w) x [j/h, (j+1)/h)` contains uv (a point exactly on a cell
//! edge belongs to the cell above/right of it); `bilinear` interpolates the
//! four texels whose centres surround uv. Indices outside the image wrap
//! (`repeat`) or clamp to the edge.

use formats::{Filter, Texel, TextureDesc};
use glam::{Vec2, Vec4};

/// One texture: its descriptor and its texels, in place in the blob.
#[derive(Clone, Copy, Debug)]
pub struct Texture<'a> {
    pub desc: &'a TextureDesc,
    texels: &'a [Texel],
}

impl<'a> Texture<'a> {
    /// The texture `desc` over the blob's texel section (whose ranges
    /// `Blob::parse` has checked; an out-of-range one reads as black).
    pub fn new(desc: &'a TextureDesc, all: &'a [Texel]) -> Texture<'a> {
        let len = desc.width as u64 * desc.height as u64;
        let texels = usize::try_from(desc.first_texel)
            .ok()
            .zip(usize::try_from(len).ok())
            .and_then(|(first, len)| all.get(first..first.checked_add(len)?))
            .unwrap_or(&[]);
        Texture { desc, texels }
    }

    fn wrap(&self, i: i64, n: u32) -> i64 {
        let n = n as i64;
        if self.desc.repeat {
            i.rem_euclid(n)
        } else {
            i.clamp(0, n - 1)
        }
    }

    /// Texel (i, j), row 0 at the bottom, wrapped or clamped.
    pub fn texel(&self, i: i64, j: i64) -> Vec4 {
        let (w, h) = (self.desc.width, self.desc.height);
        let (i, j) = (self.wrap(i, w), self.wrap(j, h));
        let idx = (j as u64 * w as u64 + i as u64) as usize;
        self.texels
            .get(idx)
            .map_or(Vec4::ZERO, |t| Vec4::from_array(t.rgba))
    }

    /// The filtered RGBA value at `uv`. Non-finite uv reads texel (0, 0).
    pub fn lookup(&self, uv: Vec2) -> Vec4 {
        let (w, h) = (self.desc.width as f64, self.desc.height as f64);
        let finite = |x: f32| if x.is_finite() { x as f64 } else { 0.0 };
        let (x, y) = (finite(uv.x) * w, finite(uv.y) * h);
        match self.desc.filter {
            // `as` saturates, so huge coordinates cannot overflow.
            Filter::Nearest => self.texel(x.floor() as i64, y.floor() as i64),
            Filter::Bilinear => {
                let (x, y) = (x - 0.5, y - 0.5);
                let (x0, y0) = (x.floor(), y.floor());
                let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
                let (i, j) = (x0 as i64, y0 as i64);
                let bottom = self
                    .texel(i, j)
                    .lerp(self.texel(i.saturating_add(1), j), fx);
                let top = self
                    .texel(i, j.saturating_add(1))
                    .lerp(self.texel(i.saturating_add(1), j.saturating_add(1)), fx);
                bottom.lerp(top, fy)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::ColorSpace;

    /// A 2 x 2 texture: texel (i, j) has red = 10 j + i (+1), so bottom row
    /// is 1, 2 and top row 11, 12.
    fn tex(filter: Filter, repeat: bool) -> (TextureDesc, Vec<Texel>) {
        let desc = TextureDesc {
            name: "t.png".into(),
            width: 2,
            height: 2,
            filter,
            repeat,
            color_space: ColorSpace::Linear,
            first_texel: 1,
        };
        let mut texels = vec![Texel { rgba: [-1.0; 4] }]; // another texture's texel
        for j in 0..2 {
            for i in 0..2 {
                let v = (10 * j + i + 1) as f32;
                texels.push(Texel {
                    rgba: [v, 2.0 * v, 0.0, 1.0],
                });
            }
        }
        (desc, texels)
    }

    fn red(filter: Filter, repeat: bool, u: f32, v: f32) -> f32 {
        let (d, t) = tex(filter, repeat);
        Texture::new(&d, &t).lookup(Vec2::new(u, v)).x
    }

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-4
    }

    #[test]
    fn nearest_at_texel_centres_and_edges() {
        for repeat in [true, false] {
            let r = |u, v| red(Filter::Nearest, repeat, u, v);
            // Centres: (0.25, 0.25) is the bottom-left texel.
            assert_eq!(r(0.25, 0.25), 1.0);
            assert_eq!(r(0.75, 0.25), 2.0);
            assert_eq!(r(0.25, 0.75), 11.0);
            assert_eq!(r(0.75, 0.75), 12.0);
            // A point on a cell edge belongs to the cell above/right.
            assert_eq!(r(0.5, 0.25), 2.0);
            assert_eq!(r(0.25, 0.5), 11.0);
            assert_eq!(r(0.0, 0.0), 1.0);
        }
        // Outside [0,1]: repeat wraps, clamp holds the edge.
        assert_eq!(red(Filter::Nearest, true, 1.25, 0.25), 1.0);
        assert_eq!(red(Filter::Nearest, true, -0.25, 0.25), 2.0);
        assert_eq!(red(Filter::Nearest, true, 0.25, 1.0), 1.0);
        assert_eq!(red(Filter::Nearest, false, 1.25, 0.25), 2.0);
        assert_eq!(red(Filter::Nearest, false, -0.25, 0.25), 1.0);
        assert_eq!(red(Filter::Nearest, false, 0.25, 1.0), 11.0);
        assert_eq!(red(Filter::Nearest, false, 5.0, -7.0), 2.0);
    }

    #[test]
    fn bilinear_at_texel_centres_and_edges() {
        for repeat in [true, false] {
            let r = |u, v| red(Filter::Bilinear, repeat, u, v);
            // At texel centres bilinear returns the texel itself.
            assert!(close(r(0.25, 0.25), 1.0));
            assert!(close(r(0.75, 0.25), 2.0));
            assert!(close(r(0.25, 0.75), 11.0));
            assert!(close(r(0.75, 0.75), 12.0));
            // Half-way between centres, inside the image.
            assert!(close(r(0.5, 0.25), 1.5));
            assert!(close(r(0.25, 0.5), 6.0));
            assert!(close(r(0.5, 0.5), 6.5));
        }
        // At the image's left edge u = 0: clamp holds texel 0, repeat blends
        // with the texel wrapped from the right.
        assert!(close(red(Filter::Bilinear, false, 0.0, 0.25), 1.0));
        assert!(close(red(Filter::Bilinear, true, 0.0, 0.25), 1.5));
        // Bottom-left corner: clamp gives texel (0,0); repeat averages all four.
        assert!(close(red(Filter::Bilinear, false, 0.0, 0.0), 1.0));
        assert!(close(red(Filter::Bilinear, true, 0.0, 0.0), 6.5));
        // Top edge v = 1 with clamp: the top row.
        assert!(close(red(Filter::Bilinear, false, 0.75, 1.0), 12.0));
        // Repeat is periodic.
        assert!(close(
            red(Filter::Bilinear, true, 0.4 + 3.0, 0.1 - 2.0),
            red(Filter::Bilinear, true, 0.4, 0.1)
        ));
    }

    #[test]
    fn other_channels_and_odd_inputs() {
        let (d, t) = tex(Filter::Bilinear, true);
        let tx = Texture::new(&d, &t);
        assert!(close(tx.lookup(Vec2::new(0.75, 0.75)).y, 24.0));
        for uv in [
            Vec2::new(f32::NAN, 0.5),
            Vec2::new(f32::INFINITY, -1e30),
            Vec2::new(1e30, 1e30),
        ] {
            assert!(tx.lookup(uv).is_finite());
        }
        // A descriptor outside the texel data reads black instead of panicking.
        let mut bad = d.clone();
        bad.first_texel = 100;
        assert_eq!(Texture::new(&bad, &t).lookup(Vec2::splat(0.5)), Vec4::ZERO);
    }
}
