//! A glTF material's base colour texture: the image (PNG or JPEG, in a buffer view, a data URI
//! or a file beside the glTF) decoded to sRGB bytes, multiplied by the material's
//! `baseColorFactor`, with the sampler's wrap modes. Basis Universal (KTX2, `.basis`) images are
//! refused, naming what they are.

use super::srgb_from_linear;
use crate::io::base64;
use crate::texture::{Texture, Wrap};
use ::gltf::image::Source;
use ::gltf::texture::WrappingMode;
use std::collections::BTreeMap;
use std::path::Path;

/// Textures decoded so far, by (glTF texture index, factor bits): a texture shared by
/// materials with the same factor is decoded once.
#[derive(Debug, Default)]
pub(super) struct Decoded {
    pub textures: Vec<Texture>,
    index: BTreeMap<(usize, [u32; 3]), u32>,
}

impl Decoded {
    /// The index in `textures` of glTF texture `tex` times `factor` (linear RGB).
    pub fn get(
        &mut self,
        tex: &::gltf::Texture<'_>,
        factor: [f32; 3],
        buffers: &[Vec<u8>],
        path: &Path,
    ) -> Result<u32, String> {
        let key = (tex.index(), factor.map(f32::to_bits));
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let image = tex.source();
        let bytes = image_bytes(&image, buffers, path)?;
        let (width, height, mut texels) =
            decode(&bytes).map_err(|e| format!("image {}: {e}", image.index()))?;
        if factor != [1.0; 3] {
            for t in &mut texels {
                for k in 0..3 {
                    let l = super::linear_from_srgb(t[k]) * factor[k];
                    t[k] = srgb_from_linear(f64::from(l));
                }
            }
        }
        let sampler = tex.sampler();
        let wrap = [sampler.wrap_s(), sampler.wrap_t()].map(|w| match w {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        });
        let i = self.textures.len() as u32;
        self.textures
            .push(Texture::new(width, height, texels, wrap));
        self.index.insert(key, i);
        Ok(i)
    }
}

fn image_bytes(
    image: &::gltf::Image<'_>,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<Vec<u8>, String> {
    match image.source() {
        Source::View { view, .. } => {
            let buffer = &buffers[view.buffer().index()];
            buffer
                .get(view.offset()..view.offset() + view.length())
                .map(<[u8]>::to_vec)
                .ok_or_else(|| format!("image {}: its buffer view is out of range", image.index()))
        }
        Source::Uri { uri, .. } => {
            if let Some(data) = uri.strip_prefix("data:") {
                let (_, encoded) = data.split_once(";base64,").ok_or_else(|| {
                    format!("image {}: a data URI that is not base64", image.index())
                })?;
                return base64::decode(encoded)
                    .ok_or_else(|| format!("image {}: invalid base64", image.index()));
            }
            let file = path
                .parent()
                .unwrap_or(Path::new(""))
                .join(super::read::percent_decode(uri));
            std::fs::read(&file)
                .map_err(|e| format!("image {}: {}: {e}", image.index(), file.display()))
        }
    }
}

/// `(width, height, sRGB texels)` of a PNG or JPEG.
fn decode(bytes: &[u8]) -> Result<(usize, usize, Vec<[u8; 3]>), String> {
    if bytes.starts_with(b"\x89PNG") {
        return decode_png(bytes);
    }
    if bytes.starts_with(&[0xFF, 0xD8]) {
        return decode_jpeg(bytes);
    }
    if bytes.starts_with(b"\xABKTX 20") {
        return Err("a KTX2 (Basis Universal) texture, which sasra does not decode yet".into());
    }
    if bytes.starts_with(b"sB") {
        return Err("a .basis (Basis Universal) texture, which sasra does not decode yet".into());
    }
    Err("not a PNG or JPEG image (the only kinds core glTF allows)".into())
}

fn decode_png(bytes: &[u8]) -> Result<(usize, usize, Vec<[u8; 3]>), String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("PNG: {e}"))?;
    let mut buf = vec![0; reader.output_buffer_size().ok_or("PNG: too large")?];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| format!("PNG: {e}"))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let texels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| match channels {
            1 | 2 => [p[0]; 3],
            _ => [p[0], p[1], p[2]],
        })
        .collect::<Vec<_>>();
    if w == 0 || h == 0 || texels.len() != w * h {
        return Err(format!("PNG: {w} x {h} with {} texels", texels.len()));
    }
    Ok((w, h, texels))
}

fn decode_jpeg(bytes: &[u8]) -> Result<(usize, usize, Vec<[u8; 3]>), String> {
    use zune_jpeg::zune_core::colorspace::ColorSpace;
    use zune_jpeg::zune_core::options::DecoderOptions;
    let options = DecoderOptions::default().jpeg_set_out_colorspace(ColorSpace::RGB);
    let mut decoder =
        zune_jpeg::JpegDecoder::new_with_options(std::io::Cursor::new(bytes), options);
    let pixels = decoder.decode().map_err(|e| format!("JPEG: {e:?}"))?;
    let (w, h) = decoder.dimensions().ok_or("JPEG: no dimensions")?;
    let texels: Vec<[u8; 3]> = pixels.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    if w == 0 || h == 0 || texels.len() != w * h {
        return Err(format!("JPEG: {w} x {h} with {} texels", texels.len()));
    }
    Ok((w, h, texels))
}
