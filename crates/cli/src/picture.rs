//! Pictures for people: the top-down map of a scene with paths drawn on it, and the strip of
//! RGB | depth | semantic that an agent sees at a step.

use glam::Vec3;
use sasra_nav::NavGrid;
use sasra_render::Renderer;
use sasra_scene::Class;

/// An RGB8 image, row-major, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<[u8; 3]>,
}

impl Image {
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Image {
        Image {
            width,
            height,
            rgb: vec![fill; (width * height) as usize],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 {
            self.rgb[(y as u32 * self.width + x as u32) as usize] = c;
        }
    }

    /// A filled disc of `radius_px` around `(x, y)`.
    pub fn disc(&mut self, x: f32, y: f32, radius_px: f32, c: [u8; 3]) {
        let r = radius_px.ceil() as i64;
        for dy in -r..=r {
            for dx in -r..=r {
                if ((dx * dx + dy * dy) as f32) <= radius_px * radius_px {
                    self.put(x as i64 + dx, y as i64 + dy, c);
                }
            }
        }
    }

    /// A line `width_px` wide from `a` to `b` (pixel coordinates).
    pub fn line(&mut self, a: (f32, f32), b: (f32, f32), width_px: f32, c: [u8; 3]) {
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let n = (len.ceil() as usize).max(1);
        for i in 0..=n {
            let t = i as f32 / n as f32;
            let x = a.0 + (b.0 - a.0) * t;
            let y = a.1 + (b.1 - a.1) * t;
            self.disc(x, y, width_px * 0.5, c);
        }
    }

    /// Places `other` with its top-left corner at `(x0, y0)`.
    pub fn blit(&mut self, other: &Image, x0: u32, y0: u32) {
        for y in 0..other.height {
            for x in 0..other.width {
                let c = other.rgb[(y * other.width + x) as usize];
                self.put((x0 + x) as i64, (y0 + y) as i64, c);
            }
        }
    }

    /// An image from RGB8 bytes (`width * height * 3`, row-major), as cameras give them.
    pub fn from_rgb8(width: u32, height: u32, bytes: &[u8]) -> Image {
        Image {
            width,
            height,
            rgb: bytes.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        }
    }

    /// This image scaled to `width x height` by nearest pixel.
    pub fn resized(&self, width: u32, height: u32) -> Image {
        if (self.width, self.height) == (width, height) {
            return self.clone();
        }
        let mut out = Image::new(width, height, [0; 3]);
        for y in 0..height {
            let sy = (y * self.height / height).min(self.height - 1);
            for x in 0..width {
                let sx = (x * self.width / width).min(self.width - 1);
                out.rgb[(y * width + x) as usize] = self.rgb[(sy * self.width + sx) as usize];
            }
        }
        out
    }

    /// Images one above the other, left-aligned, `gap_px` apart, on `fill`.
    pub fn vstack(images: &[Image], gap_px: u32, fill: [u8; 3]) -> Image {
        let width = images.iter().map(|i| i.width).max().unwrap_or(1);
        let height = images.iter().map(|i| i.height).sum::<u32>()
            + gap_px * images.len().saturating_sub(1) as u32;
        let mut out = Image::new(width, height, fill);
        let mut y = 0;
        for img in images {
            out.blit(img, 0, y);
            y += img.height + gap_px;
        }
        out
    }

    /// Images side by side with a `gap_px` white gap, top-aligned.
    pub fn hstack(images: &[Image], gap_px: u32) -> Image {
        let width = images.iter().map(|i| i.width).sum::<u32>()
            + gap_px * images.len().saturating_sub(1) as u32;
        let height = images.iter().map(|i| i.height).max().unwrap_or(0);
        let mut out = Image::new(width, height, [255, 255, 255]);
        let mut x = 0;
        for img in images {
            out.blit(img, x, 0);
            x += img.width + gap_px;
        }
        out
    }
}

/// Depth in metres as grey (near is bright), misses black.
pub fn depth_image(width: u32, height: u32, depth_m: &[f32], max_depth_m: f32) -> Image {
    let rgb = depth_m
        .iter()
        .map(|d| {
            if *d <= 0.0 {
                [0, 0, 0]
            } else {
                let v = (255.0 * (1.0 - (d / max_depth_m).clamp(0.0, 1.0))) as u8;
                [v, v, v]
            }
        })
        .collect();
    Image { width, height, rgb }
}

/// Class ids in the mpcat40 palette.
pub fn class_image(width: u32, height: u32, class: &[u8]) -> Image {
    let rgb = class.iter().map(|c| Class(*c).color()).collect();
    Image { width, height, rgb }
}

fn mix(a: [u8; 3], b: [u8; 3], t: f32) -> [u8; 3] {
    let m = |x: u8, y: u8| (x as f32 * (1.0 - t) + y as f32 * t).round() as u8;
    [m(a[0], b[0]), m(a[1], b[1]), m(a[2], b[2])]
}

/// A top-down picture: what a downward ray from just under the agent's height meets, in the
/// mpcat40 palette, lightened where the agent can stand and darkened where it cannot; the
/// mapping from world to pixels comes with it.
#[derive(Clone, Debug)]
pub struct TopDown {
    pub image: Image,
    origin_x: f32,
    origin_z: f32,
    px_per_m: f32,
}

impl TopDown {
    pub fn new(renderer: &Renderer, grid: &NavGrid, px_per_m: u32) -> TopDown {
        let g = grid.geom();
        let (origin_x, origin_z) = (g.origin_x_m, g.origin_z_m);
        let s = px_per_m as f32;
        let width = (g.nx as f32 * g.cell_size_m * s).ceil().max(1.0) as u32;
        let height = (g.nz as f32 * g.cell_size_m * s).ceil().max(1.0) as u32;
        let mut image = Image::new(width, height, [40, 40, 40]);
        let floor_y = grid.floor_y_m();
        let eye_y = floor_y + 1.4;
        for py in 0..height {
            for px in 0..width {
                let x = origin_x + (px as f32 + 0.5) / s;
                let z = origin_z + (py as f32 + 0.5) / s;
                let hit = renderer.cast(Vec3::new(x, eye_y, z), Vec3::NEG_Y, 3.0);
                let Some(hit) = hit else { continue };
                let base = hit.class.color();
                let p = Vec3::new(x, floor_y, z);
                let c = if grid.is_navigable(p) {
                    mix(base, [255, 255, 255], 0.55)
                } else {
                    mix(base, [0, 0, 0], 0.45)
                };
                image.rgb[(py * width + px) as usize] = c;
            }
        }
        TopDown {
            image,
            origin_x,
            origin_z,
            px_per_m: s,
        }
    }

    /// Pixel coordinates of a world point.
    pub fn to_px(&self, p: Vec3) -> (f32, f32) {
        (
            (p.x - self.origin_x) * self.px_per_m,
            (p.z - self.origin_z) * self.px_per_m,
        )
    }

    /// Draws a polyline of world points.
    pub fn path(&mut self, points: &[Vec3], width_px: f32, c: [u8; 3]) {
        for w in points.windows(2) {
            let (a, b) = (self.to_px(w[0]), self.to_px(w[1]));
            self.image.line(a, b, width_px, c);
        }
    }

    /// Draws a marker disc at a world point.
    pub fn marker(&mut self, p: Vec3, radius_px: f32, c: [u8; 3]) {
        let (x, y) = self.to_px(p);
        self.image.disc(x, y, radius_px, c);
    }
}
