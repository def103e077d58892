//! PNG writers for the sensor images. Each writes `path.tmp` and renames it over `path`, so a
//! killed process leaves the old file or the new one, never half of one.

use crate::error::RenderError;
use sasra_scene::Class;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes an RGB8 image (row-major, row 0 at the top).
///
/// ```
/// let dir = std::env::temp_dir().join("sasra_render_doc_rgb");
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("rgb.png");
/// sasra_render::write_rgb_png(&path, 2, 1, &[[255, 0, 0], [0, 0, 255]]).unwrap();
/// assert!(path.exists());
/// assert!(sasra_render::write_rgb_png(&path, 3, 1, &[[0; 3]; 2]).is_err()); // wrong size
/// ```
pub fn write_rgb_png(
    path: &Path,
    width: u32,
    height: u32,
    rgb: &[[u8; 3]],
) -> Result<(), RenderError> {
    check_len(path, width, height, rgb.len())?;
    let bytes: Vec<u8> = rgb.iter().flatten().copied().collect();
    write_png(
        path,
        width,
        height,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &bytes,
    )
}

/// Writes depth as 16-bit grayscale millimetres (z-depth, as Habitat's depth PNGs), saturating
/// at 65.535 m; negative and NaN depths write 0.
pub fn write_depth_png_mm(
    path: &Path,
    width: u32,
    height: u32,
    depth_m: &[f32],
) -> Result<(), RenderError> {
    check_len(path, width, height, depth_m.len())?;
    let values: Vec<u16> = depth_m.iter().map(|d| depth_mm(*d)).collect();
    write_gray16(path, width, height, &values)
}

/// Writes the class image as 8-bit grayscale whose value is the mpcat40 id.
pub fn write_class_png(
    path: &Path,
    width: u32,
    height: u32,
    class: &[u8],
) -> Result<(), RenderError> {
    check_len(path, width, height, class.len())?;
    write_png(
        path,
        width,
        height,
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        class,
    )
}

/// Writes the class image in the mpcat40 palette colours, for people to look at.
pub fn write_class_color_png(
    path: &Path,
    width: u32,
    height: u32,
    class: &[u8],
) -> Result<(), RenderError> {
    let rgb: Vec<[u8; 3]> = class.iter().map(|c| Class(*c).color()).collect();
    write_rgb_png(path, width, height, &rgb)
}

/// Millimetres, rounded, saturating into `u16` (`as` maps NaN to 0 and clamps).
/// Instance ids as a 16-bit grayscale PNG (value = instance id, 0 where nothing was hit).
/// An id above 65,535 cannot be stored and is refused rather than wrapped.
///
/// ```
/// let path = std::env::temp_dir().join(format!("sasra-doc-instance-{}.png", std::process::id()));
/// sasra_render::write_instance_png(&path, 2, 1, &[0, 7]).unwrap();
/// assert!(sasra_render::write_instance_png(&path, 1, 1, &[70_000]).is_err());
/// ```
pub fn write_instance_png(
    path: &Path,
    width: u32,
    height: u32,
    instance: &[u32],
) -> Result<(), RenderError> {
    check_len(path, width, height, instance.len())?;
    let values = instance
        .iter()
        .map(|&id| {
            u16::try_from(id).map_err(|_| RenderError::InstanceTooLarge {
                path: path.to_path_buf(),
                instance: id,
            })
        })
        .collect::<Result<Vec<u16>, _>>()?;
    write_gray16(path, width, height, &values)
}

/// 16-bit grayscale, big-endian as PNG stores it.
fn write_gray16(path: &Path, width: u32, height: u32, values: &[u16]) -> Result<(), RenderError> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    write_png(
        path,
        width,
        height,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    )
}

fn depth_mm(depth_m: f32) -> u16 {
    (depth_m * 1000.0).round() as u16
}

fn check_len(path: &Path, width: u32, height: u32, len: usize) -> Result<(), RenderError> {
    let expected = width as usize * height as usize;
    if len != expected {
        return Err(RenderError::ImageSize {
            path: path.to_path_buf(),
            width,
            height,
            len,
        });
    }
    Ok(())
}

fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    bytes: &[u8],
) -> Result<(), RenderError> {
    let tmp = tmp_path(path);
    let io_err = |source| RenderError::Io {
        path: tmp.clone(),
        source,
    };
    let png_err = |source| RenderError::Png {
        path: tmp.clone(),
        source,
    };
    let file = std::fs::File::create(&tmp).map_err(io_err)?;
    let mut out = BufWriter::new(file);
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(color);
    encoder.set_depth(depth);
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(bytes).map_err(png_err)?;
    writer.finish().map_err(png_err)?;
    out.flush().map_err(io_err)?;
    std::fs::rename(&tmp, path).map_err(|source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// `path` with `.tmp` appended to its file name.
fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(path: &Path) -> (png::OutputInfo, Vec<u8>) {
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (info, buf)
    }

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sasra_render_png_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn depth_is_16_bit_millimetres_saturating() {
        let path = temp("depth.png");
        write_depth_png_mm(&path, 4, 1, &[0.0, 1.2345, 70.0, -1.0]).unwrap();
        let (info, bytes) = read(&path);
        assert_eq!(
            (info.color_type, info.bit_depth),
            (png::ColorType::Grayscale, png::BitDepth::Sixteen)
        );
        let mm: Vec<u16> = bytes
            .chunks(2)
            .map(|b| u16::from_be_bytes([b[0], b[1]]))
            .collect();
        assert_eq!(mm, vec![0, 1235, 65535, 0]);
        assert!(!tmp_path(&path).exists());
    }

    #[test]
    fn class_images_carry_ids_and_palette() {
        let path = temp("class.png");
        write_class_png(&path, 2, 1, &[Class::WALL.0, Class::MISC.0]).unwrap();
        assert_eq!(read(&path).1, vec![1, 40]);
        let path = temp("class_color.png");
        write_class_color_png(&path, 1, 1, &[Class::FLOOR.0]).unwrap();
        assert_eq!(read(&path).1, Class::FLOOR.color().to_vec());
    }

    #[test]
    fn errors_name_the_file() {
        let path = Path::new("/nonexistent-dir/x.png");
        let err = write_class_png(path, 1, 1, &[0]).unwrap_err();
        assert!(err.to_string().contains("/nonexistent-dir/x.png"), "{err}");
    }
}
