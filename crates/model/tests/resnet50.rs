//! torchvision's ResNet-50 at full size: a safetensors file in torchvision's own layout loads
//! through `ResNet::load_torchvision` and the backbones then compute what torchvision's modules
//! compute; bad files are errors naming the file and the tensor.
//!
//! Expected values from `tools/resnet50_parity.py` (PyTorch 2.15, torchvision 0.29, CPU):
//!
//! ```text
//! python3 tools/resnet50_parity.py crates/model/tests/data/resnet50/expected.json
//! ```
//!
//! A full-size state dict is about 100 MB, so the fixture holds only torchvision's tensor names,
//! shapes and dtypes (exactly as `resnet50().state_dict()` lists them), and the outputs. Every
//! tensor's values come from a formula of its name and flat index that the script and
//! [`values`] both compute (the script's docstring states it); this test writes the file
//! itself, byte by byte, in the safetensors format, with torchvision's names (`downsample.0`,
//! batch-norm `weight` / `bias`, `num_batches_tracked` as int64 scalars, `fc.*`), not with our
//! writer's.

use std::io::Write;
use std::path::{Path, PathBuf};

use sasra_model::config::BackboneKind;
use sasra_model::resnet::DepthResNet;
use sasra_model::{
    backend, fnv1a, Backbones, ModelConfig, ModelError, ModelKind, Preset, ResNet, StepObs,
};
use serde_json::Value;

/// Every comparison is against PyTorch's float64 answer (the weights and inputs are exact f32
/// values, so it is exact as far as f32 can tell), bounded by `TOL_REL` times the output's
/// largest value. burn computes in f32 through 53 convolutions with sums of up to 4608
/// products, ordered otherwise than PyTorch's. PyTorch's own float32 answer is 9.7e-7 (RGB,
/// 5.0e-5 against values up to 51) and 1.0e-6 (depth) of the largest value from its float64
/// one; ours, measured, 4.9e-7 and 8.9e-7. The bound leaves 5x that; a 1e-4 relative change
/// to the stem's weights moves the RGB output by 20x the bound (the fixture's `sensitivity`,
/// checked below).
const TOL_REL: f64 = 5e-6;

fn fixture() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/resnet50/expected.json");
    let text = std::fs::read_to_string(&path).expect("expected.json");
    serde_json::from_str(&text).expect("expected.json parses")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// A tensor as `state_dict()` lists it: name, shape, dtype (`float32` or `int64`).
struct Entry {
    name: String,
    shape: Vec<usize>,
    dtype: String,
}

fn layout(v: &Value) -> Vec<Entry> {
    v.as_array()
        .expect("a tensor list")
        .iter()
        .map(|e| Entry {
            name: e[0].as_str().expect("name").to_string(),
            shape: e[1]
                .as_array()
                .expect("shape")
                .iter()
                .map(|d| d.as_u64().expect("dim") as usize)
                .collect(),
            dtype: e[2].as_str().expect("dtype").to_string(),
        })
        .collect()
}

/// SplitMix64's output for the state `fnv1a64(name) + (i + 1) * gamma`, i = 0..n.
fn hashes(name: &str, n: usize) -> impl Iterator<Item = u64> {
    let seed = fnv1a(name.as_bytes());
    (1..=n as u64).map(move |i| {
        let mut z = seed.wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    })
}

/// `c = (2 k + 1 - 2^24) / 2^24` for `k = h >> 40`: in (-1, 1), exact in f64.
fn centered(h: u64) -> f64 {
    ((h >> 40) as f64 * 2.0 + 1.0 - 16_777_216.0) / 16_777_216.0
}

/// The formula's f32 values of a float tensor (the script's `value`).
fn values(name: &str, shape: &[usize]) -> Vec<f32> {
    let n = shape.iter().product();
    let map: Box<dyn Fn(f64) -> f64> = if shape.len() >= 2 {
        let s = (6.0 / shape[1..].iter().product::<usize>() as f64).sqrt();
        Box::new(move |c| c * s)
    } else if name.ends_with("running_var") {
        Box::new(|c| 1.0 + 0.5 * c)
    } else if name.ends_with("running_mean") || name.ends_with("bias") {
        Box::new(|c| 0.1 * c)
    } else if name.ends_with("weight") {
        Box::new(|c| 0.75 + 0.25 * c)
    } else {
        panic!("no formula for {name}")
    };
    hashes(name, n).map(|h| map(centered(h)) as f32).collect()
}

/// Each tensor's little-endian bytes: the formula's values, or zeros.
fn tensor_bytes(e: &Entry, formula: bool) -> Vec<u8> {
    let n: usize = e.shape.iter().product();
    match (e.dtype.as_str(), formula) {
        ("int64", true) => hashes(&e.name, n)
            .flat_map(|h| ((h >> 48) as i64).to_le_bytes())
            .collect(),
        ("int64", false) => vec![0; n * 8],
        ("float32", true) => values(&e.name, &e.shape)
            .into_iter()
            .flat_map(f32::to_le_bytes)
            .collect(),
        ("float32", false) => vec![0; n * 4],
        (other, _) => panic!("dtype {other}"),
    }
}

/// Writes a safetensors file by hand: an 8-byte little-endian header length, the JSON header
/// (padded with spaces to 8 bytes), then each tensor's data in the layout's order.
fn write_safetensors(path: &Path, entries: &[Entry], formula: bool) {
    let mut header = serde_json::Map::new();
    let mut data = Vec::new();
    for e in entries {
        let bytes = tensor_bytes(e, formula);
        let dtype = if e.dtype == "int64" { "I64" } else { "F32" };
        header.insert(
            e.name.clone(),
            serde_json::json!({
                "dtype": dtype,
                "shape": e.shape,
                "data_offsets": [data.len(), data.len() + bytes.len()],
            }),
        );
        data.extend_from_slice(&bytes);
    }
    let mut text = Value::Object(header).to_string();
    while !text.len().is_multiple_of(8) {
        text.push(' ');
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
    f.write_all(&(text.len() as u64).to_le_bytes()).unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f.write_all(&data).unwrap();
    f.flush().unwrap();
}

fn resnet_config(size_px: usize, depth_channels: usize) -> ModelConfig {
    let mut cfg = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).expect("tiny");
    cfg.backbone = BackboneKind::ResNet50;
    cfg.rgb_channels = 2048;
    cfg.depth_channels = depth_channels;
    cfg.rgb_size_px = size_px;
    cfg.depth_size_px = size_px;
    cfg
}

/// The fixture's frames: RGB bytes and depth values from the formula's hashes.
fn frames(n: usize, size: usize) -> (Vec<u8>, Vec<f32>) {
    let rgb = hashes("input.rgb", n * size * size * 3)
        .map(|h| (h >> 56) as u8)
        .collect();
    let depth = hashes("input.depth", n * size * size)
        .map(|h| ((h >> 40) as f64 / 16_777_216.0) as f32)
        .collect();
    (rgb, depth)
}

struct Errors {
    max_abs: f64,
    max_rel: f64,
}

/// Largest absolute error, and largest error relative to the value where `|value|` is above
/// a hundredth of the tensor's largest (relative errors of values near 0 say nothing).
fn errors(ours: &[f64], expected: &[f64]) -> Errors {
    assert_eq!(ours.len(), expected.len());
    let scale = expected.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut e = Errors {
        max_abs: 0.0,
        max_rel: 0.0,
    };
    for (a, b) in ours.iter().zip(expected) {
        let d = (a - b).abs();
        e.max_abs = e.max_abs.max(d);
        if b.abs() > scale / 100.0 {
            e.max_rel = e.max_rel.max(d / b.abs());
        }
    }
    e
}

fn check(what: &str, ours: &[f64], expected: &[f64], scale: f64) {
    let e = errors(ours, expected);
    println!(
        "{what}: {} values, max abs error {:.2e}, max rel error {:.2e} (bound {:.2e})",
        ours.len(),
        e.max_abs,
        e.max_rel,
        TOL_REL * scale
    );
    assert!(e.max_abs <= TOL_REL * scale, "{what}: {:.3e}", e.max_abs);
}

/// Not a vacuous comparison: the reference is neither all zeros nor exploding.
fn sane(what: &str, stats: &Value) {
    let (mean, max, zeros) = (
        stats["mean"].as_f64().unwrap(),
        stats["max"].as_f64().unwrap(),
        stats["zero_fraction"].as_f64().unwrap(),
    );
    assert!(
        mean > 0.1 && max < 1e3 && zeros < 0.5,
        "{what}: mean {mean}, max {max}, zeros {zeros}"
    );
}

/// The formula here gives, bit for bit, what torchvision's module held after the script
/// loaded its state dict (the first values of a few tensors; float32 as bit patterns).
#[test]
fn the_formula_is_the_scripts() {
    let fx = fixture();
    let entries = layout(&fx["rgb_tensors"]);
    let samples = fx["samples"].as_object().expect("samples");
    assert!(samples.len() >= 8);
    for (name, expected) in samples {
        let e = entries.iter().find(|e| &e.name == name).expect(name);
        let expected: Vec<u64> = expected
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().expect("bits"))
            .collect();
        let n = expected.len();
        let ours: Vec<u64> = if e.dtype == "int64" {
            hashes(name, n).map(|h| h >> 48).collect()
        } else {
            values(name, &e.shape)[..n]
                .iter()
                .map(|x| u64::from(x.to_bits()))
                .collect()
        };
        assert_eq!(ours, expected, "{name}");
    }
}

#[test]
fn full_size_resnet50_in_torchvisions_layout_matches_torchvision() {
    let fx = fixture();
    let dir = tempfile::tempdir().expect("tempdir");
    let device = backend::cpu();
    let (n, size) = (
        fx["frames"].as_u64().unwrap() as usize,
        fx["size_px"].as_u64().unwrap() as usize,
    );
    let depth_channels = fx["depth_channels"].as_u64().unwrap() as usize;

    let rgb_file = dir.path().join("resnet50_imagenet.safetensors");
    let depth_file = dir.path().join("resnet50_depth.safetensors");
    let rgb_layout = layout(&fx["rgb_tensors"]);
    // torchvision's full state dict: 320 tensors, fc and the batch-norm counters included.
    assert_eq!(rgb_layout.len(), 320);
    write_safetensors(&rgb_file, &rgb_layout, true);
    // The depth file holds the trunk in torchvision's layout and the 1x1 compression.
    let mut depth_layout = layout(&fx["depth_tensors"]);
    for (name, shape) in [
        ("compress.weight", vec![depth_channels, 2048, 1, 1]),
        ("compress.bias", vec![depth_channels]),
    ] {
        depth_layout.push(Entry {
            name: name.to_string(),
            shape,
            dtype: "float32".to_string(),
        });
    }
    write_safetensors(&depth_file, &depth_layout, true);

    let cfg = resnet_config(size, depth_channels);
    let backbones = Backbones::new(&cfg, &device, 0)
        .expect("backbones")
        .load_torchvision(Some(&rgb_file), Some(&depth_file))
        .expect("load the RGB and depth files");

    let (rgb, depth) = frames(n, size);
    let (rs, ds) = (size * size * 3, size * size);
    let obs: Vec<StepObs> = (0..n)
        .map(|i| StepObs {
            rgb: &rgb[i * rs..(i + 1) * rs],
            depth: &depth[i * ds..(i + 1) * ds],
            map: &[],
        })
        .collect();
    let out = backbones.encode_frames(&obs).expect("encode");
    let ours_rgb: Vec<f64> = out.rgb.iter().map(|&x| f64::from(x)).collect();
    let ours_depth: Vec<f64> = out.depth.iter().map(|&x| f64::from(x)).collect();

    let rgb_fx = &fx["rgb"];
    sane("rgb", &rgb_fx["stats"]);
    sane("depth", &fx["depth"]["stats"]);
    let rgb_scale = rgb_fx["stats"]["max"].as_f64().unwrap();
    let nudge = fx["sensitivity"]["rgb_stem_weights_times_1_plus_1e-4"]
        .as_f64()
        .unwrap();
    assert!(
        nudge > 10.0 * TOL_REL * rgb_scale,
        "a real change passes: {nudge}"
    );
    assert_eq!(ours_rgb.len(), n * 2048 * 49);
    let stride = rgb_fx["stride"].as_u64().unwrap() as usize;
    let sub: Vec<f64> = ours_rgb.iter().step_by(stride).copied().collect();
    check(
        "rgb (subsample)",
        &sub,
        &floats(&rgb_fx["subsample"]),
        rgb_scale,
    );
    let means: Vec<f64> = ours_rgb
        .chunks(49)
        .map(|c| c.iter().sum::<f64>() / 49.0)
        .collect();
    check(
        "rgb (channel means)",
        &means,
        &floats(&rgb_fx["channel_means"]),
        rgb_scale,
    );
    let mean = ours_rgb.iter().sum::<f64>() / ours_rgb.len() as f64;
    let max = ours_rgb.iter().fold(f64::MIN, |m, &x| m.max(x));
    check(
        "rgb (mean, max)",
        &[mean, max],
        &[
            rgb_fx["stats"]["mean"].as_f64().unwrap(),
            rgb_fx["stats"]["max"].as_f64().unwrap(),
        ],
        rgb_scale,
    );
    let depth_fx = &fx["depth"];
    assert_eq!(ours_depth.len(), n * depth_channels * 16);
    check(
        "depth",
        &ours_depth,
        &floats(&depth_fx["values"]),
        depth_fx["stats"]["max"].as_f64().unwrap(),
    );
}

/// torchvision's layout with zeros for values (only the names and shapes matter here), with
/// `edit` applied to the list.
fn torchvision_file(dir: &Path, name: &str, edit: impl FnOnce(&mut Vec<Entry>)) -> PathBuf {
    let mut entries = layout(&fixture()["rgb_tensors"]);
    edit(&mut entries);
    let path = dir.join(name);
    write_safetensors(&path, &entries, false);
    path
}

fn load_error(path: &Path) -> String {
    let device = backend::cpu();
    let err: ModelError = ResNet::resnet50(3, &device)
        .load_torchvision(path)
        .expect_err("a bad file");
    println!("{err}");
    err.to_string()
}

#[test]
fn a_missing_tensor_is_named_as_torchvision_names_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    for missing in ["layer2.0.downsample.1.weight", "layer3.4.bn2.running_var"] {
        let path = torchvision_file(dir.path(), "missing.safetensors", |e| {
            e.retain(|t| t.name != missing)
        });
        let msg = load_error(&path);
        assert!(
            msg.contains("missing.safetensors") && msg.contains(&format!("`{missing}`")),
            "{msg}"
        );
        assert!(msg.contains("missing"), "{msg}");
    }
}

#[test]
fn a_misshapen_tensor_is_named_with_both_shapes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = torchvision_file(dir.path(), "misshapen.safetensors", |e| {
        let t = e
            .iter_mut()
            .find(|t| t.name == "layer4.1.conv2.weight")
            .unwrap();
        t.shape = vec![512, 512, 1, 3];
    });
    let msg = load_error(&path);
    assert!(
        msg.contains("misshapen.safetensors")
            && msg.contains("`layer4.1.conv2.weight`")
            && msg.contains("[512, 512, 1, 3]")
            && msg.contains("[512, 512, 3, 3]"),
        "{msg}"
    );
}

#[test]
fn a_damaged_file_is_an_error_naming_the_file_and_the_problem() {
    let dir = tempfile::tempdir().expect("tempdir");
    let whole = torchvision_file(dir.path(), "whole.safetensors", |_| {});
    let bytes = std::fs::read(&whole).expect("read");

    // Cut in half: the error names the first tensor whose data is not all there.
    let cut = dir.path().join("cut.safetensors");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let msg = load_error(&cut);
    assert!(
        msg.contains("cut.safetensors") && msg.contains("truncated") && msg.contains("tensor `"),
        "{msg}"
    );

    // Bytes after the last tensor's data.
    let long = dir.path().join("long.safetensors");
    std::fs::write(&long, [&bytes[..], &[0u8; 16]].concat()).unwrap();
    let msg = load_error(&long);
    assert!(
        msg.contains("long.safetensors") && msg.contains("damaged: 16 bytes follow"),
        "{msg}"
    );

    // A header entry whose offsets do not fit its shape.
    let odd = dir.path().join("odd.safetensors");
    let header = r#"{"conv1.weight":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}}"#;
    let mut file = (header.len() as u64).to_le_bytes().to_vec();
    file.extend_from_slice(header.as_bytes());
    file.extend_from_slice(&[0; 4]);
    std::fs::write(&odd, file).unwrap();
    let msg = load_error(&odd);
    assert!(
        msg.contains("odd.safetensors")
            && msg
                .contains("tensor `conv1.weight`: data_offsets 0..4 do not hold its F32 shape [2]"),
        "{msg}"
    );

    // Garbage: not a safetensors file at all.
    let garbage = dir.path().join("garbage.safetensors");
    let noise: Vec<u8> = hashes("garbage", 4096).map(|h| (h >> 56) as u8).collect();
    std::fs::write(&garbage, noise).unwrap();
    let msg = load_error(&garbage);
    assert!(
        msg.contains("garbage.safetensors") && msg.contains("not a safetensors file"),
        "{msg}"
    );

    // A header whose JSON is cut: the same.
    let header = dir.path().join("header.safetensors");
    std::fs::write(&header, &bytes[..100]).unwrap();
    let msg = load_error(&header);
    assert!(msg.contains("header.safetensors"), "{msg}");

    // No file.
    let msg = load_error(&dir.path().join("nope.safetensors"));
    assert!(msg.contains("nope.safetensors"), "{msg}");
}

/// The depth file: torchvision's names for the trunk (errors too, not our `trunk.` paths), and
/// the 1x1 compression optional (the module keeps its seeded one where the file has none).
#[test]
fn the_depth_file_holds_the_trunk_in_torchvisions_names_and_may_hold_the_compression() {
    let fx = fixture();
    let dir = tempfile::tempdir().expect("tempdir");
    let device = backend::cpu();
    let depth_channels = fx["depth_channels"].as_u64().unwrap() as usize;
    let depth_file = |name: &str, edit: &dyn Fn(&mut Vec<Entry>)| {
        let mut entries = layout(&fx["depth_tensors"]);
        edit(&mut entries);
        let path = dir.path().join(name);
        write_safetensors(&path, &entries, false);
        path
    };

    let plain = depth_file("plain.safetensors", &|_| {});
    let depth = DepthResNet::new(depth_channels, &device);
    let seeded = depth.compress.weight.val().to_data();
    let depth = depth
        .load_torchvision(&plain)
        .expect("a trunk-only file loads");
    assert_eq!(depth.compress.weight.val().to_data(), seeded);
    let stem = depth.trunk.conv1.weight.val().to_data();
    assert!(
        stem.iter::<f32>().all(|x| x == 0.0),
        "the trunk came from the file"
    );

    let missing = depth_file("missing.safetensors", &|e| {
        e.retain(|t| t.name != "layer3.1.bn2.weight")
    });
    let err = DepthResNet::new(depth_channels, &device)
        .load_torchvision(&missing)
        .expect_err("a missing trunk tensor");
    let msg = err.to_string();
    assert!(
        msg.contains("missing.safetensors") && msg.contains("`layer3.1.bn2.weight` is missing"),
        "{msg}"
    );

    let misshapen = depth_file("compress.safetensors", &|e| {
        e.push(Entry {
            name: "compress.weight".to_string(),
            shape: vec![depth_channels + 1, 2048, 1, 1],
            dtype: "float32".to_string(),
        })
    });
    let msg = DepthResNet::new(depth_channels, &device)
        .load_torchvision(&misshapen)
        .expect_err("a misshapen compression")
        .to_string();
    assert!(
        msg.contains("compress.safetensors") && msg.contains("`compress.weight`"),
        "{msg}"
    );

    let small = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).expect("tiny");
    let msg = Backbones::new(&small, &device, 0)
        .expect("backbones")
        .load_torchvision(Some(&plain), None)
        .expect_err("torchvision weights need resnet50")
        .to_string();
    assert!(
        msg.contains("backbone") && msg.contains("resnet50"),
        "{msg}"
    );
}
