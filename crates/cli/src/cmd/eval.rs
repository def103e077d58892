//! `sasra eval`: an agent over a split, scored exactly as VLN-CE scores.

use crate::args::EvalArgs;
use anyhow::{bail, Result};
use sasra_env::EnvConfig;
use sasra_eval::{evaluate, AgentKind, EvalOptions};
use sasra_metrics::{Aggregate, MetricsConfig};
use std::path::{Path, PathBuf};

pub fn run(a: &EvalArgs) -> Result<()> {
    let agent = AgentKind::from_name(&a.agent)?;
    let split_file = split_file(&a.split)?;
    let stats = run_agent(agent, &split_file, &a.scenes, &a.out, a.seed, a.render)?;
    say!("{}", table(&[(a.agent.as_str(), &stats)]));
    for f in ["stats.json", "episodes.jsonl", "predictions.json"] {
        say!("wrote {}", a.out.join(f).display());
    }
    Ok(())
}

/// Evaluates one agent with a progress bar.
pub fn run_agent(
    agent: AgentKind,
    split_file: &Path,
    scenes: &Path,
    out: &Path,
    seed: u64,
    render: bool,
) -> Result<Aggregate> {
    let opts = EvalOptions {
        split_file: split_file.to_path_buf(),
        gt_file: None,
        scenes_dir: scenes.to_path_buf(),
        agent,
        seed,
        out_dir: out.to_path_buf(),
        env: EnvConfig::default(),
        metrics: MetricsConfig::default(),
        render_all: render,
    };
    let bar = super::progress::bar(0, "episodes");
    let stats = evaluate(&opts, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    Ok(stats)
}

/// A split given as its file or as its directory (`<dir>/val_unseen` holds
/// `val_unseen.json.gz`).
pub fn split_file(split: &Path) -> Result<PathBuf> {
    if split.is_file() {
        return Ok(split.to_path_buf());
    }
    if split.is_dir() {
        if let Some(name) = split.file_name().and_then(|n| n.to_str()) {
            let f = split.join(format!("{name}.json.gz"));
            if f.is_file() {
                return Ok(f);
            }
            bail!(
                "{}: no {name}.json.gz in this split directory",
                split.display()
            );
        }
    }
    bail!("{}: no such split file or directory", split.display())
}

/// VLN-CE's metrics for each agent, one row per agent.
pub fn table(rows: &[(&str, &Aggregate)]) -> String {
    let mut out = format!(
        "{:<10} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>9}",
        "agent", "SR", "SPL", "nDTW", "sDTW", "OS", "NE (m)", "TL (m)", "steps", "episodes"
    );
    for (name, a) in rows {
        out += &format!(
            "\n{:<10} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>7.2} {:>7.2} {:>7.1} {:>9}",
            name,
            a.success,
            a.spl,
            a.ndtw,
            a.sdtw,
            a.oracle_success,
            a.distance_to_goal,
            a.path_length,
            a.steps_taken,
            a.num_episodes
        );
    }
    out
}
