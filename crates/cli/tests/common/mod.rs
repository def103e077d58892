//! Running the real binary and reading what it wrote.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh directory for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sasra-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The tiny benchmark of `seed` generated into `dir` (`sasra data gen --preset tiny`).
pub fn tiny_bench(dir: &Path, seed: u64) {
    let seed = seed.to_string();
    sasra(&[
        "data",
        "gen",
        "--preset",
        "tiny",
        "--seed",
        &seed,
        "--out",
        &dir.to_string_lossy(),
    ]);
}

/// `sasra train` of a tiny `model` for 2 iterations of batch 2 on 2 episodes of `bench`'s
/// train split (a benchmark made by [`tiny_bench`]) into `out`, with `flags` added and `env`
/// set; returns stdout.
pub fn train_tiny(
    bench: &Path,
    model: &str,
    out: &Path,
    flags: &[&str],
    env: &[(&str, &str)],
) -> String {
    let path = |p: &Path| p.to_string_lossy().into_owned();
    let (split, scenes, out) = (
        path(&bench.join("train")),
        path(&bench.join("scenes")),
        path(out),
    );
    let args = [
        "train",
        "--model",
        model,
        "--preset",
        "tiny",
        "--split",
        &split,
        "--scenes",
        &scenes,
        "--out",
        &out,
        "--episodes",
        "2",
        "--iterations",
        "2",
        "--batch-size",
        "2",
    ];
    sasra_with_env(&[&args[..], flags].concat(), env)
}

/// Owned arguments as the `&[&str]` that [`sasra`] takes.
pub fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Runs `sasra` with `args` whatever its exit status; returns stdout and stderr together.
pub fn sasra_fails_or_passes(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr)
}

/// Runs `sasra` with `args`, expects success, returns stdout.
pub fn sasra(args: &[&str]) -> String {
    sasra_with_env(args, &[])
}

/// [`sasra`] with extra environment variables.
pub fn sasra_with_env(args: &[&str], env: &[(&str, &str)]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "sasra {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `sasra` with `args`, expects failure, returns stderr.
pub fn sasra_fails(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_sasra"))
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "sasra {args:?} should have failed");
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        !stderr.contains("panicked"),
        "sasra {args:?} panicked:\n{stderr}"
    );
    stderr
}

fn decode(path: &Path) -> (png::OutputInfo, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info, buf)
}

/// A 16-bit grayscale PNG's values.
pub fn read_png_u16(path: &Path) -> Vec<u16> {
    let (info, buf) = decode(path);
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    buf.chunks(2)
        .map(|b| u16::from_be_bytes([b[0], b[1]]))
        .collect()
}

/// An 8-bit grayscale PNG's values.
pub fn read_png_u8(path: &Path) -> Vec<u8> {
    let (info, buf) = decode(path);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert_eq!(info.color_type, png::ColorType::Grayscale);
    buf
}
