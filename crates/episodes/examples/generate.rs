//! Generates a benchmark and prints its statistics and a few instructions.
//!
//! `cargo run --release -p sasra-episodes --example generate -- [tiny|paper] [seed] [out]`

use sasra_episodes::{generate_benchmark, Preset};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let preset = match args.first().map(String::as_str) {
        None | Some("tiny") => Preset::Tiny,
        Some("paper") => Preset::Paper,
        Some(other) => {
            eprintln!("unknown preset {other:?}; expected tiny or paper");
            return ExitCode::FAILURE;
        }
    };
    let seed = match args.get(1).map(|s| s.parse::<u64>()) {
        None => 0,
        Some(Ok(s)) => s,
        Some(Err(e)) => {
            eprintln!("seed: {e}");
            return ExitCode::FAILURE;
        }
    };
    let out = args.get(2).map_or_else(
        || std::env::temp_dir().join("sasra-episodes"),
        PathBuf::from,
    );
    let started = Instant::now();
    let progress = |stage: &str, done: usize, total: usize| eprintln!("{stage} {done}/{total}");
    match generate_benchmark(&preset.config(), seed, &out, &progress) {
        Ok(summary) => {
            println!(
                "generated in {:.2} s into {}",
                started.elapsed().as_secs_f64(),
                out.display()
            );
            for s in &summary.splits {
                println!("{s:?}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            let mut source = std::error::Error::source(&e);
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::FAILURE
        }
    }
}
