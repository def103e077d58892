//! Textures a mesh's faces sample: glTF base colour textures, decoded to sRGB bytes, with their
//! wrap modes and a mip pyramid, kept beside the mesh (a [`TextureSet`] per scene; most meshes
//! have none).

use glam::Vec2;

/// How a texture coordinate outside [0, 1] wraps (glTF's sampler `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrap {
    /// glTF's default (10497).
    #[default]
    Repeat,
    /// 33071.
    Clamp,
    /// 33648.
    Mirror,
}

impl Wrap {
    /// The glTF sampler constant's mode.
    pub fn from_gl(code: u32) -> Option<Wrap> {
        match code {
            10497 => Some(Wrap::Repeat),
            33071 => Some(Wrap::Clamp),
            33648 => Some(Wrap::Mirror),
            _ => None,
        }
    }

    /// Texel index `i` (any integer) wrapped into `0..n`.
    fn index(self, i: i64, n: usize) -> usize {
        // Most lookups land inside the texture: no division for them.
        if (0..n as i64).contains(&i) {
            return i as usize;
        }
        let n = n as i64;
        let j = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let k = i.rem_euclid(2 * n);
                if k < n {
                    k
                } else {
                    2 * n - 1 - k
                }
            }
        };
        j as usize
    }
}

/// One mip level: `width * height` sRGB texels, row 0 at the top (v = 0).
#[derive(Clone, Debug, PartialEq)]
struct Level {
    width: usize,
    height: usize,
    texels: Vec<[u8; 3]>,
}

/// A decoded texture and its mip pyramid (each level half the last, box-filtered, down to 1x1).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    levels: Vec<Level>,
    pub wrap: [Wrap; 2],
}

impl Texture {
    /// A texture of `width x height` sRGB texels (rows from the top).
    ///
    /// # Panics
    /// When `texels.len() != width * height` or either side is 0 (the decoders guarantee it).
    pub fn new(width: usize, height: usize, texels: Vec<[u8; 3]>, wrap: [Wrap; 2]) -> Texture {
        assert!(width > 0 && height > 0 && texels.len() == width * height);
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            levels.push(half(last));
        }
        Texture { levels, wrap }
    }

    pub fn width(&self) -> usize {
        self.levels[0].width
    }

    pub fn height(&self) -> usize {
        self.levels[0].height
    }

    /// Mip levels, the full image first.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The colour at `uv` on mip level `level` (clamped to the last), bilinear between the four
    /// nearest texels of that level, wrapped by the texture's modes.
    pub fn sample(&self, uv: Vec2, level: usize) -> [u8; 3] {
        let l = &self.levels[level.min(self.levels.len() - 1)];
        let x = uv.x * l.width as f32 - 0.5;
        let y = uv.y * l.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let at = |i: i64, j: i64| {
            let c = self.wrap[0].index(i, l.width);
            let r = self.wrap[1].index(j, l.height);
            l.texels[r * l.width + c].map(f32::from)
        };
        let (a, b, c, d) = (
            at(x0, y0),
            at(x0 + 1, y0),
            at(x0, y0 + 1),
            at(x0 + 1, y0 + 1),
        );
        std::array::from_fn(|k| {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            (top + (bottom - top) * fy).round().clamp(0.0, 255.0) as u8
        })
    }
}

/// The next mip level: each texel the mean of the (up to) 2x2 it covers.
fn half(l: &Level) -> Level {
    let (w, h) = (l.width.div_ceil(2), l.height.div_ceil(2));
    let mut texels = Vec::with_capacity(w * h);
    for j in 0..h {
        for i in 0..w {
            let mut sum = [0u32; 3];
            let mut n = 0;
            for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let (x, y) = (2 * i + di, 2 * j + dj);
                if x < l.width && y < l.height {
                    let t = l.texels[y * l.width + x];
                    for k in 0..3 {
                        sum[k] += u32::from(t[k]);
                    }
                    n += 1;
                }
            }
            texels.push(sum.map(|s| ((s + n / 2) / n) as u8));
        }
    }
    Level {
        width: w,
        height: h,
        texels,
    }
}

/// Where one face samples a texture: its index in [`TextureSet::textures`] and each corner's
/// texture coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexturedFace {
    pub texture: u32,
    pub uv: [Vec2; 3],
}

/// The textures of a mesh and, per triangle in mesh order, the one it samples (if any).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TextureSet {
    pub textures: Vec<Texture>,
    pub faces: Vec<Option<TexturedFace>>,
}

impl TextureSet {
    /// The face `triangle` samples, if any.
    pub fn face(&self, triangle: usize) -> Option<(&Texture, &TexturedFace)> {
        let f = self.faces.get(triangle)?.as_ref()?;
        Some((self.textures.get(f.texture as usize)?, f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_modes_fold_indices_as_gl_does() {
        let n = 4;
        let seq = |w: Wrap| (-5..9).map(|i| w.index(i, n)).collect::<Vec<_>>();
        assert_eq!(
            seq(Wrap::Repeat),
            [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]
        );
        assert_eq!(seq(Wrap::Clamp), [0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]);
        assert_eq!(
            seq(Wrap::Mirror),
            [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]
        );
    }

    #[test]
    fn mips_average_and_samples_hit_texel_centres() {
        let (b, w) = ([0u8; 3], [255u8; 3]);
        // A 4 x 2 checker: its 2 x 1 level is mid grey, its 1 x 1 level too.
        let t = Texture::new(4, 2, vec![b, w, b, w, w, b, w, b], [Wrap::Clamp; 2]);
        assert_eq!(t.level_count(), 3);
        assert_eq!(t.sample(Vec2::new(0.125, 0.25), 0), b);
        assert_eq!(t.sample(Vec2::new(0.375, 0.25), 0), w);
        assert_eq!(t.sample(Vec2::new(0.5, 0.5), 1), [128; 3]);
        assert_eq!(t.sample(Vec2::new(0.9, 0.1), 7), [128; 3]);
    }
}
