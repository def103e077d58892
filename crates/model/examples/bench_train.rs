//! Prints `bench_train` for a preset (default quick) and optional kind as one JSON line:
//! `cargo run --release -p sasra-model --example bench_train -- quick sasra`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let preset = sasra_model::Preset::from_name(&args.next().unwrap_or_else(|| "quick".into()))?;
    let kind = sasra_model::ModelKind::from_name(&args.next().unwrap_or_else(|| "sasra".into()))?;
    let report = sasra_model::bench_train_kind(
        kind,
        preset,
        sasra_model::train::SHARDS,
        sasra_model::bench::BENCH_STEPS,
    )?;
    println!("{}", report.to_json_line());
    Ok(())
}
