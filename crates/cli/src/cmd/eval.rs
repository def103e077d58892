//! `sasra eval`: an agent over a split, scored exactly as VLN-CE scores.

use crate::args::{EvalArgs, EvalCommand, EvalMergeArgs};
use anyhow::{bail, Context, Result};
use sasra_agent::LearnedAgent;
use sasra_env::EnvConfig;
use sasra_eval::{evaluate, evaluate_batched, AgentFactory, AgentKind, EvalOptions};
use sasra_metrics::{Aggregate, MetricsConfig};
use sasra_model::ModelKind;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Episodes a learned agent runs side by side unless `--batch` says otherwise.
pub const DEFAULT_BATCH: usize = 16;

pub fn run(a: &EvalArgs) -> Result<()> {
    if let Some(EvalCommand::Merge(m)) = &a.command {
        return merge(m);
    }
    // clap requires these unless a subcommand is given (`subcommand_negates_reqs`).
    let (Some(agent_name), Some(split), Some(scenes), Some(out)) =
        (a.agent.as_deref(), &a.split, &a.scenes, &a.out)
    else {
        bail!("sasra eval needs --agent, --split, --scenes and --out");
    };
    let agent = agent(agent_name, a.checkpoint.as_deref(), a.hold_step_encoding)?;
    if let (Agent::Blind(kind), Some(_)) = (&agent, a.batch) {
        bail!(
            "--batch is for learned agents; --agent {} runs one episode per policy",
            kind.name()
        );
    }
    let split_file = split_file(split)?;
    let stats = match agent {
        Agent::Blind(kind) => {
            let opts = EvalOptions {
                render_all: a.render,
                shard: a.shard,
                ..options(
                    Arc::new(kind),
                    EnvConfig::default(),
                    &split_file,
                    scenes,
                    out,
                    a.seed,
                )
            };
            with_bar(|progress| Ok(evaluate(&opts, progress)?))?
        }
        Agent::Learned(learned) => {
            let env = learned.env_config().clone();
            let opts = options(learned.clone(), env, &split_file, scenes, out, a.seed);
            let opts = EvalOptions {
                render_all: a.render,
                shard: a.shard,
                ..opts
            };
            run_batched(&opts, learned, a.batch.unwrap_or(DEFAULT_BATCH))?
        }
    };
    if let Some(shard) = a.shard {
        say!("part {shard} of the split; join the parts with `sasra eval merge`");
    }
    say!("{}", table(&[(agent_name, &stats)]));
    for f in ["stats.json", "episodes.jsonl", "predictions.json"] {
        say!("wrote {}", out.join(f).display());
    }
    Ok(())
}

/// What `--agent` names: a built-in (blind) agent, or a learned one from its checkpoint.
enum Agent {
    Blind(AgentKind),
    Learned(Arc<LearnedAgent>),
}

/// A built-in agent, or a learned one from its checkpoint (whose cameras are its model's:
/// [`LearnedAgent::env_config`]).
fn agent(name: &str, checkpoint: Option<&Path>, hold_step_encoding: bool) -> Result<Agent> {
    if let Ok(kind) = AgentKind::from_name(name) {
        if checkpoint.is_some() {
            bail!(
                "--checkpoint is for learned agents; --agent {} takes none",
                kind.name()
            );
        }
        if hold_step_encoding {
            bail!(
                "--hold-step-encoding is for a learned sasra; --agent {} has no step encoding",
                kind.name()
            );
        }
        return Ok(Agent::Blind(kind));
    }
    let Ok(kind) = ModelKind::from_name(name) else {
        bail!(
            "unknown agent `{name}`; expected random, forward or oracle, or a trained model \
             (sasra, seq2seq, cma, seq2seq-sm, cma-sm) with --checkpoint"
        );
    };
    let Some(checkpoint) = checkpoint else {
        bail!(
            "--agent {name} is a learned model: give its --checkpoint <dir>/checkpoint.safetensors"
        );
    };
    let learned = LearnedAgent::load(checkpoint, &EnvConfig::default())
        .with_context(|| format!("cannot load the checkpoint {}", checkpoint.display()))?;
    if learned.config().kind != kind {
        bail!(
            "--agent {name}, but {} holds a {} model",
            checkpoint.display(),
            learned.config().kind.name()
        );
    }
    let learned = if hold_step_encoding {
        learned.with_step_encoding_held()?
    } else {
        learned
    };
    Ok(Agent::Learned(Arc::new(learned)))
}

/// The evaluation of `agent` under `env` on a split, results in `out`.
pub(crate) fn options(
    agent: Arc<dyn AgentFactory>,
    env: EnvConfig,
    split_file: &Path,
    scenes: &Path,
    out: &Path,
    seed: u64,
) -> EvalOptions {
    EvalOptions {
        split_file: split_file.to_path_buf(),
        gt_file: None,
        scenes_dir: scenes.to_path_buf(),
        agent,
        seed,
        out_dir: out.to_path_buf(),
        env,
        metrics: MetricsConfig::default(),
        render_all: false,
        shard: None,
    }
}

/// `sasra eval merge`: the parts of a sharded evaluation joined into one.
fn merge(m: &EvalMergeArgs) -> Result<()> {
    let stats = sasra_eval::merge(&m.parts, &m.out)?;
    say!("{}", table(&[("merged", &stats)]));
    for f in ["stats.json", "episodes.jsonl", "predictions.json"] {
        say!("wrote {}", m.out.join(f).display());
    }
    Ok(())
}

/// Evaluates one agent with a progress bar, one episode per policy.
pub fn run_agent(
    agent: Arc<dyn AgentFactory>,
    env: EnvConfig,
    split_file: &Path,
    scenes: &Path,
    out: &Path,
    seed: u64,
    render: bool,
) -> Result<Aggregate> {
    let opts = EvalOptions {
        render_all: render,
        ..options(agent, env, split_file, scenes, out, seed)
    };
    with_bar(|progress| Ok(evaluate(&opts, progress)?))
}

/// Evaluates a learned agent with a progress bar, `batch` episodes side by side.
pub fn run_batched(
    opts: &EvalOptions,
    agent: Arc<LearnedAgent>,
    batch: usize,
) -> Result<Aggregate> {
    with_bar(|progress| Ok(evaluate_batched(opts, agent, batch, progress)?))
}

/// Runs `work` with a progress bar of episodes on stderr.
fn with_bar(
    work: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> Result<Aggregate>,
) -> Result<Aggregate> {
    let progress = super::progress::Progress::new("episodes");
    let stats = work(&|done, total| progress.update(done, total))?;
    progress.finish();
    Ok(stats)
}

/// A split given as its file or as its directory (`<dir>/val_unseen` holds
/// `val_unseen.json.gz`).
pub fn split_file(split: &Path) -> Result<PathBuf> {
    Ok(sasra_data::resolve_split(split)?)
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
            a.mean.success,
            a.mean.spl,
            a.mean.ndtw,
            a.mean.sdtw,
            a.mean.oracle_success,
            a.mean.distance_to_goal,
            a.mean.path_length,
            a.mean.steps_taken,
            a.num_episodes
        );
    }
    out
}
