//! Base colour textures through the renderer: a glTF wall whose material samples a PNG (and a
//! JPEG) shows the texture's colours, unlit, where its (u, v) say; a fine pattern seen from afar
//! reads as its mip level's mean, not as aliasing.

use glam::Vec3;
use sasra_render::{CameraSpec, Outputs, Renderer};
use sasra_scene::{Pose, Scene};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sasra-tex-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn png(path: &Path, w: u32, h: u32, rgb: &[u8]) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(rgb).unwrap();
}

/// A 4 m x 4 m wall at z = -3 facing the camera (x in [-2, 2], y in [0, 4]), its corners' (u, v)
/// (0, 0) at the top left, sampling `image` with wrap mode `wrap` (a glTF sampler constant).
fn wall(dir: &Path, image: &str, wrap: u32) -> PathBuf {
    let positions: [f32; 12] = [
        -2.0, 4.0, -3.0, 2.0, 4.0, -3.0, 2.0, 0.0, -3.0, -2.0, 0.0, -3.0,
    ];
    let uvs: [f32; 8] = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let indices: [u16; 6] = [0, 3, 2, 0, 2, 1];
    let mut bytes: Vec<u8> = positions.iter().flat_map(|f| f.to_le_bytes()).collect();
    bytes.extend(uvs.iter().flat_map(|f| f.to_le_bytes()));
    bytes.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("wall.bin"), &bytes).unwrap();
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0] }], "scene": 0,
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "indices": 2, "material": 0 }] }],
        "materials": [{ "name": "1_wall", "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }],
        "textures": [{ "source": 0, "sampler": 0 }],
        "samplers": [{ "wrapS": wrap, "wrapT": wrap }],
        "images": [{ "uri": image }],
        "buffers": [{ "uri": "wall.bin", "byteLength": bytes.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 80, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [-2.0, 0.0, -3.0], "max": [2.0, 4.0, -3.0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    let path = dir.join("wall.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path
}

/// The pixel of a `size`-pixel square camera at the origin looking down -z that sees the wall
/// point `(x, y, -3)`.
fn pixel_of(size: u32, x: f32, y: f32) -> usize {
    let col = ((x / 3.0 + 1.0) * 0.5 * size as f32) as usize;
    let row = ((1.0 - (y - 1.25) / 3.0) * 0.5 * size as f32) as usize;
    row * size as usize + col
}

fn render(path: &Path, size: u32) -> Vec<[u8; 3]> {
    let scene = Scene::load(path).unwrap();
    assert!(scene.textures.is_some(), "the wall's faces are textured");
    let r = Renderer::with_textures(&scene.mesh, scene.textures.clone());
    r.render(
        &Pose::from_yaw(Vec3::ZERO, 0.0),
        &CameraSpec::square(size),
        Outputs::RGB,
    )
    .rgb
}

fn close(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

#[test]
fn a_png_texture_shows_unlit_where_its_coordinates_say() {
    let dir = temp_dir("png");
    let (red, blue) = ([255u8, 0, 0], [0u8, 0, 255]);
    // 2 x 2: red at the top left and bottom right, blue elsewhere.
    let rgb: Vec<u8> = [red, blue, blue, red].concat();
    png(&dir.join("checker.png"), 2, 2, &rgb);
    let frame = render(&wall(&dir, "checker.png", 33071), 96);
    for ((x, y), want) in [
        ((-1.0, 3.0), red),
        ((1.0, 3.0), blue),
        ((-1.0, 1.0), blue),
        ((1.0, 1.0), red),
    ] {
        let got = frame[pixel_of(96, x, y)];
        assert!(
            close(got, want, 12),
            "({x}, {y}): {got:?}, expected {want:?}"
        );
    }
}

#[test]
fn a_fine_pattern_far_away_reads_as_its_mean() {
    let dir = temp_dir("mip");
    // 256 x 256 one-texel black and white checks: at 17 pixels across a 4 m wall 3 m away a
    // pixel covers about 23 texels, so the renderer must sample a level of about 4.5.
    let rgb: Vec<u8> = (0..256 * 256)
        .flat_map(|i| {
            let v = if (i % 256 + i / 256) % 2 == 0 { 0 } else { 255 };
            [v, v, v]
        })
        .collect();
    png(&dir.join("fine.png"), 256, 256, &rgb);
    // 17 pixels, so that pixel centres fall at every phase of the checks.
    let frame = render(&wall(&dir, "fine.png", 10497), 17);
    // Every pixel well inside the wall (which spans the middle two thirds of the image).
    for row in 4..11 {
        for col in 4..13 {
            let got = frame[row * 17 + col];
            assert!(close(got, [128; 3], 3), "pixel ({col}, {row}): {got:?}");
        }
    }
}

#[test]
fn a_jpeg_texture_decodes() {
    let dir = temp_dir("jpeg");
    let (w, h) = (16u16, 16u16);
    let green: Vec<u8> = (0..w as usize * h as usize)
        .flat_map(|_| [30u8, 200, 60])
        .collect();
    let enc = jpeg_encoder::Encoder::new_file(dir.join("green.jpg"), 95).unwrap();
    enc.encode(&green, w, h, jpeg_encoder::ColorType::Rgb)
        .unwrap();
    let frame = render(&wall(&dir, "green.jpg", 10497), 32);
    let got = frame[pixel_of(32, 0.0, 2.0)];
    assert!(close(got, [30, 200, 60], 6), "{got:?}");
}

#[test]
fn basis_textures_are_refused_by_name() {
    let dir = temp_dir("ktx2");
    std::fs::write(dir.join("t.ktx2"), b"\xABKTX 20\xBB\r\n\x1A\n").unwrap();
    let err = Scene::load(&wall(&dir, "t.ktx2", 10497))
        .unwrap_err()
        .to_string();
    assert!(err.contains("KTX2 (Basis Universal)"), "{err}");
}
