//! One module per command; each validates its raw arguments into typed options first.

mod bench;
mod data;
mod demo;
mod eval;
mod map;
mod pretrain;
mod progress;
mod render;
mod reproduce;
mod scene;
mod show;
mod train;

use crate::args::{Cli, Command};
use anyhow::{bail, Context, Result};
use sasra_scene::Scene;
use std::path::Path;

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Scene(c) => scene::run(c),
        Command::Render(a) => render::run(&a),
        Command::Map(a) => map::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Data(c) => data::run(c),
        Command::Train(a) => train::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Show(a) => show::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Pretrain(a) => pretrain::run(&a),
    }
}

/// Loads a scene given on the command line (a mesh file with `--up`'s axis up), naming it in
/// the error.
pub fn load_scene(path: &Path, up: crate::args::UpArg) -> Result<Scene> {
    let scene = Scene::load_with_up(path, up.axis())
        .with_context(|| format!("cannot load scene {}", path.display()))?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

/// Parses `N` comma-separated finite numbers given to `--flag`.
pub fn parse_floats<const N: usize>(text: &str, flag: &str) -> Result<[f32; N]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        bail!(
            "--{flag} {text:?}: expected {N} comma-separated numbers, got {}",
            parts.len()
        );
    }
    let mut out = [0.0f32; N];
    for (slot, part) in out.iter_mut().zip(&parts) {
        let v: f32 = part
            .parse()
            .with_context(|| format!("--{flag} {text:?}: {part:?} is not a number"))?;
        if !v.is_finite() {
            bail!("--{flag} {text:?}: {part:?} is not finite");
        }
        *slot = v;
    }
    Ok(out)
}

/// A rayon pool with `threads` workers (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            bail!("--threads must be at least 1");
        }
        b = b.num_threads(n);
    }
    b.build().context("cannot start worker threads")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_parse_and_refuse() {
        assert_eq!(
            parse_floats::<3>("1, -2.5,3", "p").unwrap(),
            [1.0, -2.5, 3.0]
        );
        assert!(parse_floats::<3>("1,2", "p").is_err());
        assert!(parse_floats::<3>("1,x,2", "p").is_err());
        assert!(parse_floats::<3>("1,NaN,2", "p").is_err());
    }
}
