//! `sasra reproduce`: the paper's experiments as one resumable command. The benchmark, every
//! model of Tables 1 and 2 trained by the protocol, each evaluated on the same episodes of
//! val_seen and val_unseen beside the blind agents, the shuffled-instruction control, the
//! tables with the paper's figures beside ours, the paired tests of the paper's claims,
//! learning curves and Figure 4.
//!
//! Every part is a run that resumes by itself (`sasra train`'s run directories, `sasra eval`'s
//! journals), so a killed `reproduce` re-run redoes only the part in flight; the tables are
//! recomputed from the evaluated episodes each time, with seeded bootstraps, so they come out
//! the same bytes.

use crate::args::{EncodersArg, ReproduceArgs, ScaleArg, ShowArgs};
use crate::plot::{LinePlot, Series};
use anyhow::{bail, Context, Result};
use sasra_agent::LearnedAgent;
use sasra_env::EnvConfig;
use sasra_eval::{AgentKind, EpisodeLine, EPISODES_FILE};
use sasra_experiments::plan::{self, Agent, Arm, Phase, ARMS};
use sasra_experiments::report::{VAL_SEEN, VAL_UNSEEN, VAL_UNSEEN_SHUFFLED, VAL_UNSEEN_STEP0};
use sasra_experiments::{Results, Scale, ScaleConfig};
use sasra_map::MapConfig;
use sasra_model::ModelConfig;
use sasra_protocol::{observation_identity, FeatureStore, RunOptions, STORE_FILE};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

mod take;

/// The file that says which scale a directory holds.
const IDENTITY_FILE: &str = "reproduce.json";
/// The fields of [`IDENTITY_FILE`] that must agree.
const IDENTITY_FIELDS: &[&str] = &["scale", "encoders"];
/// The fields of `bench/benchmark.json` that must agree.
const BENCH_FIELDS: &[&str] = &["seed", "config"];
/// Keeps the evaluation subsets' draws apart from every other seeded draw.
const SUBSET_LABEL: u64 = 0x7e5a_0000;

pub fn run(a: &ReproduceArgs) -> Result<()> {
    let scale = match a.scale {
        ScaleArg::Smoke => Scale::Smoke,
        ScaleArg::Small => Scale::Small,
        ScaleArg::Medium => Scale::Medium,
        ScaleArg::Paper => Scale::Paper,
    };
    let cfg = scale.config();
    let seeds = a.seeds.unwrap_or(cfg.default_seeds);
    if seeds == 0 {
        bail!("--seeds 0: expected at least 1");
    }
    let arms = chosen_arms(&a.arms)?;
    let x = Experiment {
        cfg,
        seeds: (0..seeds as u64).collect(),
        out: a.out.clone(),
        pretrained: a.encoders == EncodersArg::Pretrained,
        arms,
    };
    x.check_identity()?;
    let started = Instant::now();
    x.bench()?;
    x.splits()?;
    let units = x.units();
    for from in &a.take {
        let taken = x.take(&units, from)?;
        say!(
            "reproduce: took {} evaluations and {} training runs from {}",
            taken.evaluations,
            taken.runs,
            from.display()
        );
    }
    if units.iter().any(|u| x.to_train(u)) {
        x.pretrain()?;
    }
    let mut tracker = Tracker::new(&units);
    for (i, unit) in units.iter().enumerate() {
        tracker.begin(i, unit);
        if x.was_taken(unit) {
            eprintln!("reproduce: taken from a collection (--take), not computed here");
            continue;
        }
        let t = Instant::now();
        x.unit(unit)
            .with_context(|| format!("reproduce: {}", unit.describe()))?;
        tracker.end(i, t.elapsed().as_secs_f64());
    }
    if x.arms.len() < ARMS.len() {
        let left: Vec<&str> = ARMS
            .iter()
            .filter(|arm| !x.arms.iter().any(|a| a.key == arm.key))
            .map(|arm| arm.key)
            .collect();
        say!(
            "reproduce: the parts of {} are done in {} ({:.0} s); the tables need {} too: run the same command without --arms to complete them",
            x.arms.iter().map(|a| a.key).collect::<Vec<_>>().join(", "),
            x.out.display(),
            started.elapsed().as_secs_f64(),
            left.join(", ")
        );
        return Ok(());
    }
    let report = x.report()?;
    x.curves()?;
    let figure4 = x.figure4()?;
    let json = serde_json::json!({
        "scale": x.cfg,
        "seeds": x.seeds,
        "encoders": x.encoders_name(),
        "figure4": figure4,
        "report": report,
    });
    write(
        &x.out.join("report.json"),
        &serde_json::to_string_pretty(&json)?,
    )?;
    say!("{}", report.table1_md());
    say!("{}", report.table2_md());
    say!("{}", report.comparisons_md());
    say!(
        "wrote {}/{{table1.md,table2.md,comparisons.md,tables.csv,comparisons.csv,timer_control.csv,report.json}}, curves/ and figure4/ ({:.0} s)",
        x.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The arms `--arms` names, in its order (every arm of the plan when it names none).
fn chosen_arms(keys: &[String]) -> Result<Vec<&'static Arm>> {
    if keys.is_empty() {
        return Ok(ARMS.iter().collect());
    }
    let mut out: Vec<&'static Arm> = Vec::new();
    for key in keys {
        let Some(arm) = plan::arm(key) else {
            bail!(
                "--arms: unknown model `{key}` (expected some of: {})",
                ARMS.iter().map(|a| a.key).collect::<Vec<_>>().join(", ")
            );
        };
        if out.iter().any(|a| a.key == arm.key) {
            bail!("--arms: `{key}` is named twice");
        }
        out.push(arm);
    }
    Ok(out)
}

/// One part of the experiment.
#[derive(Clone, Copy, Debug)]
enum Unit {
    Train {
        arm: &'static Arm,
        phase: Phase,
        seed: u64,
    },
    Eval {
        agent: Agent,
        seed: u64,
        split: &'static str,
    },
}

impl Unit {
    fn describe(&self) -> String {
        match self {
            Unit::Train { arm, phase, seed } => format!(
                "train {} ({}), seed {seed}",
                arm.label,
                match phase {
                    Phase::Tf => "teacher forcing",
                    Phase::Dagger => "DAgger",
                }
            ),
            Unit::Eval { agent, seed, split } => {
                format!("evaluate {} on {split}, seed {seed}", agent.label())
            }
        }
    }

    fn is_training(&self) -> bool {
        matches!(self, Unit::Train { .. })
    }
}

struct Experiment {
    cfg: ScaleConfig,
    seeds: Vec<u64>,
    out: PathBuf,
    /// Every model trains with the encoders of `pretrain/` (else its seed's random ones).
    pretrained: bool,
    /// The models trained and evaluated, in order (`--arms`, else every arm of the plan).
    arms: Vec<&'static Arm>,
}

impl Experiment {
    fn encoders_name(&self) -> &'static str {
        if self.pretrained {
            "pretrained"
        } else {
            "random"
        }
    }

    fn pretrain_dir(&self) -> PathBuf {
        self.out.join("pretrain")
    }

    /// Pretrains the scale's encoders (seed 0) when the models are to use them.
    fn pretrain(&self) -> Result<()> {
        if !self.pretrained {
            return Ok(());
        }
        eprintln!(
            "reproduce: pretraining the encoders in {} (sasra pretrain)",
            self.pretrain_dir().display()
        );
        let p = &self.cfg.pretrain;
        let opts = sasra_pretrain::PretrainOptions {
            bench_dir: self.bench_dir(),
            out_dir: self.pretrain_dir(),
            model: ModelConfig::preset(sasra_model::ModelKind::Sasra, None, self.cfg.model_preset)?,
            env: EnvConfig::default(),
            frames: p.frames,
            val_frames: p.val_frames,
            epochs: p.epochs,
            batch_size: p.batch_size,
            lr: p.lr,
            seed: 0,
        };
        super::pretrain::run_pretrain(&opts)?;
        Ok(())
    }

    fn bench_dir(&self) -> PathBuf {
        self.out.join("bench")
    }

    fn scenes(&self) -> PathBuf {
        self.bench_dir().join("scenes")
    }

    fn split_file(&self, split: &str) -> PathBuf {
        if split == VAL_UNSEEN_STEP0 {
            return self.split_file(VAL_UNSEEN);
        }
        let name = if split == VAL_UNSEEN_SHUFFLED {
            VAL_UNSEEN
        } else {
            split
        };
        self.out
            .join("splits")
            .join(split)
            .join(format!("{name}.json.gz"))
    }

    fn run_dir(&self, arm: &Arm, phase: Phase, seed: u64) -> PathBuf {
        self.out
            .join("runs")
            .join(arm.key)
            .join(format!("seed_{seed}"))
            .join(phase.name())
    }

    fn eval_dir(&self, agent: Agent, seed: u64, split: &str) -> PathBuf {
        self.out
            .join("eval")
            .join(agent.key())
            .join(format!("seed_{seed}"))
            .join(split)
    }

    fn best(&self, arm: &Arm, phase: Phase, seed: u64) -> PathBuf {
        self.run_dir(arm, phase, seed)
            .join("best")
            .join("checkpoint.safetensors")
    }

    /// What `reproduce.json` says of this reproduction.
    fn identity(&self) -> serde_json::Value {
        serde_json::json!({
            "scale": self.cfg.scale,
            "encoders": self.encoders_name(),
        })
    }

    /// The fields of `bench/benchmark.json` that say which benchmark it is, as this scale's
    /// would have them.
    fn bench_identity(&self) -> Result<serde_json::Value> {
        Ok(serde_json::json!({
            "seed": self.cfg.bench_seed,
            "config": serde_json::to_value(self.cfg.bench_preset.config())?,
        }))
    }

    /// Whether `unit` was taken from a collection (`--take`): an evaluation whole here but
    /// not run here, or a finished training run without its checkpoint.
    fn was_taken(&self, unit: &Unit) -> bool {
        match *unit {
            Unit::Eval { agent, seed, split } => {
                take::taken_evaluation(&self.eval_dir(agent, seed, split))
            }
            Unit::Train { arm, phase, seed } => self.taken_run(arm, phase, seed),
        }
    }

    /// Whether a training run is here finished but without its best checkpoint: taken from a
    /// collection.
    fn taken_run(&self, arm: &Arm, phase: Phase, seed: u64) -> bool {
        take::finished(&self.run_dir(arm, phase, seed)) && !self.best(arm, phase, seed).is_file()
    }

    /// Whether `unit` is a training run that has work left.
    fn to_train(&self, unit: &Unit) -> bool {
        match *unit {
            Unit::Train { arm, phase, seed } => !take::finished(&self.run_dir(arm, phase, seed)),
            Unit::Eval { .. } => false,
        }
    }

    /// The best checkpoint of a run, or an error saying why it is absent when the run was
    /// taken from a collection without it.
    fn checkpoint(&self, arm: &Arm, phase: Phase, seed: u64) -> Result<PathBuf> {
        let best = self.best(arm, phase, seed);
        if self.taken_run(arm, phase, seed) {
            bail!(
                "{} is not here: the run was taken from a collection (--take) without its checkpoints; remove {} to train it here",
                best.display(),
                self.run_dir(arm, phase, seed).display()
            );
        }
        Ok(best)
    }

    /// Refuses a directory made at another scale; records this one's on first use.
    fn check_identity(&self) -> Result<()> {
        std::fs::create_dir_all(&self.out)
            .with_context(|| format!("cannot create {}", self.out.display()))?;
        let path = self.out.join(IDENTITY_FILE);
        let want = self.identity();
        if path.is_file() {
            let mut have = read_json(&path)?;
            // Made before --encoders existed: those reproductions used the random encoders.
            if have.get("encoders").is_none() {
                have["encoders"] = serde_json::json!("random");
            }
            if let Some(field) = first_difference(&have, &want, IDENTITY_FIELDS) {
                bail!(
                    "{} holds a reproduction with {} (field `{field}`); this one is {}: use another --out",
                    self.out.display(),
                    have[field],
                    want[field]
                );
            }
            return Ok(());
        }
        write(&path, &serde_json::to_string_pretty(&want)?)
    }

    /// Generates the scale's benchmark, or checks that the one there is it.
    fn bench(&self) -> Result<()> {
        let dir = self.bench_dir();
        let summary = dir.join("benchmark.json");
        let preset = self.cfg.bench_preset.config();
        if summary.is_file() {
            let have = read_json(&summary)?;
            let want = self.bench_identity()?;
            if let Some(field) = first_difference(&have, &want, BENCH_FIELDS) {
                bail!(
                    "{}: field `{field}` is {}, but the {} scale's benchmark has {}; \
                     remove {} or use another --out",
                    summary.display(),
                    have[field],
                    self.cfg.scale.name(),
                    want[field],
                    dir.display()
                );
            }
            return Ok(());
        }
        eprintln!(
            "reproduce: generating the benchmark in {} (sasra data gen --preset {} --seed {})",
            dir.display(),
            serde_json::to_value(self.cfg.bench_preset)?
                .as_str()
                .unwrap_or("?"),
            self.cfg.bench_seed
        );
        let progress = super::progress::Progress::new("houses");
        sasra_episodes::generate_benchmark(
            &preset,
            self.cfg.bench_seed,
            &dir,
            &|_, done, total| progress.update(done, total),
        )?;
        progress.finish();
        Ok(())
    }

    /// The evaluation episodes: seeded subsets of val_seen and val_unseen (or the whole
    /// splits), and the val_unseen subset with shuffled instructions.
    fn splits(&self) -> Result<()> {
        for (i, split) in [VAL_SEEN, VAL_UNSEEN].into_iter().enumerate() {
            let src = self
                .bench_dir()
                .join(split)
                .join(format!("{split}.json.gz"));
            let n = self.cfg.eval_episodes.unwrap_or(usize::MAX);
            sasra_protocol::write_split_subset(
                &src,
                &self.split_file(split),
                n,
                self.cfg.bench_seed,
                SUBSET_LABEL + i as u64,
            )
            .with_context(|| format!("cannot write the {split} evaluation episodes"))?;
        }
        let shuffled = self.split_file(VAL_UNSEEN_SHUFFLED);
        let dir = shuffled.parent().unwrap_or(&self.out).to_path_buf();
        super::data::shuffle(&self.split_file(VAL_UNSEEN), &dir, self.cfg.bench_seed)
    }

    /// Every part, in an order that gives whole rows early: the blind agents, then for each
    /// seed each model's teacher forcing, its evaluations, its DAgger and their evaluations.
    fn units(&self) -> Vec<Unit> {
        let mut out = Vec::new();
        for &seed in &self.seeds {
            for agent in [Agent::Random, Agent::Forward] {
                for split in [VAL_SEEN, VAL_UNSEEN] {
                    out.push(Unit::Eval { agent, seed, split });
                }
            }
            for &arm in &self.arms {
                if !self.trains_at(arm, seed) {
                    continue;
                }
                let phases: &[Phase] = if arm.dagger {
                    &[Phase::Tf, Phase::Dagger]
                } else {
                    &[Phase::Tf]
                };
                for &phase in phases {
                    out.push(Unit::Train { arm, phase, seed });
                    let agent = Agent::Learned {
                        arm: arm.key,
                        phase,
                    };
                    for split in [VAL_SEEN, VAL_UNSEEN] {
                        out.push(Unit::Eval { agent, seed, split });
                    }
                    if arm.key == "sasra" && phase == Phase::Dagger {
                        let split = VAL_UNSEEN_SHUFFLED;
                        out.push(Unit::Eval { agent, seed, split });
                    }
                    if arm.key == "sasra" {
                        let split = VAL_UNSEEN_STEP0;
                        out.push(Unit::Eval { agent, seed, split });
                    }
                }
            }
        }
        out
    }

    /// Whether `arm` is trained at `seed` (the scale may train some arms at the first seed
    /// only).
    fn trains_at(&self, arm: &Arm, seed: u64) -> bool {
        seed == self.seeds[0]
            || self
                .cfg
                .multi_seed_arms
                .is_none_or(|arms| arms.contains(&arm.key))
    }

    fn unit(&self, unit: &Unit) -> Result<()> {
        match *unit {
            Unit::Train { arm, phase, seed } => self.train(arm, phase, seed),
            Unit::Eval { agent, seed, split } => self.eval(agent, seed, split),
        }
    }

    fn train(&self, arm: &Arm, phase: Phase, seed: u64) -> Result<()> {
        let opts = RunOptions {
            bench_dir: self.bench_dir(),
            out_dir: self.run_dir(arm, phase, seed),
            model: arm.model(self.cfg.model_preset)?,
            map: MapConfig::default(),
            env: EnvConfig::default(),
            protocol: self.cfg.protocol_for(phase.regime()),
            seed,
            word_embeddings: None,
            start_checkpoint: match phase {
                Phase::Dagger => Some(self.checkpoint(arm, Phase::Tf, seed)?),
                Phase::Tf => None,
            },
            backbones: (self.pretrained && phase == Phase::Tf)
                .then(|| self.pretrain_dir().join(sasra_pretrain::BACKBONES_FILE)),
            shards: None,
            // A DAgger run trains over its teacher-forcing run's trajectories and its own
            // rounds (the paper's aggregated dataset), so it takes that run's round 0.
            store_from: match phase {
                Phase::Tf => self.store_source(arm, seed)?,
                Phase::Dagger => Some(self.run_dir(arm, Phase::Tf, seed)),
            },
            save_every: Some(std::time::Duration::from_secs(30 * 60)),
        };
        let report = super::train::run_protocol(&opts)?;
        if report.best_epoch.is_none() {
            bail!(
                "{}: no epoch was validated, so there is no best checkpoint",
                opts.out_dir.display()
            );
        }
        Ok(())
    }

    /// The teacher-forcing run of an earlier arm (same seed) whose collected store this arm's
    /// can take (`--store-from`): the first that sees the same observations, has finished its
    /// collection and is not open in another process. `None`: this arm collects its own.
    fn store_source(&self, arm: &Arm, seed: u64) -> Result<Option<PathBuf>> {
        let observations = |a: &Arm| -> Result<serde_json::Value> {
            let model = a.model(self.cfg.model_preset)?;
            Ok(observation_identity(
                &model,
                &MapConfig::default(),
                &EnvConfig::default(),
            )?)
        };
        let ours = observations(arm)?;
        for earlier in self.arms.iter().take_while(|a| a.key != arm.key) {
            let dir = self.run_dir(earlier, Phase::Tf, seed);
            let collected = std::fs::read(dir.join(sasra_protocol::STATE_FILE))
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
                .and_then(|v| v["collected"].as_u64())
                .is_some_and(|n| n >= 1);
            if !collected || observations(earlier)? != ours {
                continue;
            }
            // A store another process has open (reproduce --arms beside this one) is locked.
            if FeatureStore::open_existing(&dir.join(STORE_FILE)).is_ok() {
                return Ok(Some(dir));
            }
        }
        Ok(None)
    }

    fn eval(&self, agent: Agent, seed: u64, split: &'static str) -> Result<()> {
        let split_file = self.split_file(split);
        let dir = self.eval_dir(agent, seed, split);
        match agent {
            Agent::Random | Agent::Forward => {
                let kind = if agent == Agent::Random {
                    AgentKind::Random
                } else {
                    AgentKind::Forward
                };
                let env = EnvConfig::default();
                let scenes = self.scenes();
                super::eval::run_agent(
                    Arc::new(kind),
                    env,
                    &split_file,
                    &scenes,
                    &dir,
                    seed,
                    false,
                )?;
            }
            Agent::Learned { arm, phase } => {
                let arm = plan::arm(arm).context("an arm of the plan")?;
                let checkpoint = self.checkpoint(arm, phase, seed)?;
                let mut learned = LearnedAgent::load(&checkpoint, &EnvConfig::default())
                    .with_context(|| format!("cannot load {}", checkpoint.display()))?;
                if split == VAL_UNSEEN_STEP0 {
                    learned = learned.with_step_encoding_held()?;
                }
                let learned = Arc::new(learned);
                let env = learned.env_config().clone();
                let opts = super::eval::options(
                    learned.clone(),
                    env,
                    &split_file,
                    &self.scenes(),
                    &dir,
                    seed,
                );
                super::eval::run_batched(&opts, learned, self.cfg.eval_batch)?;
            }
        }
        Ok(())
    }

    fn episodes(&self, agent: Agent, seed: u64, split: &str) -> Result<Vec<EpisodeLine>> {
        let file = self.eval_dir(agent, seed, split).join(EPISODES_FILE);
        Ok(sasra_eval::read_episodes(&file)?)
    }

    /// The tables and comparisons, written as Markdown, CSV and JSON.
    fn report(&self) -> Result<sasra_experiments::Report> {
        let mut results = Results {
            scale: format!(
                "{} scale, {} encoders",
                self.cfg.scale.name(),
                self.encoders_name()
            ),
            seeds: self.seeds.clone(),
            ..Results::default()
        };
        for split in [VAL_SEEN, VAL_UNSEEN] {
            let file = self.split_file(split);
            let data = sasra_data::read_dataset(&file)
                .with_context(|| format!("cannot read the {split} evaluation episodes"))?;
            let lengths = data.episodes.iter().filter_map(|e| {
                let path = e.reference_path.as_deref()?;
                Some((
                    e.episode_id,
                    sasra_experiments::report::reference_path_m(path),
                ))
            });
            results.reference_path_m.insert(split, lengths.collect());
        }
        let sasra = Agent::Learned {
            arm: "sasra",
            phase: Phase::Dagger,
        };
        let mut wanted: Vec<(Agent, &'static str)> = Vec::new();
        for agent in plan::agents() {
            wanted.push((agent, VAL_SEEN));
            wanted.push((agent, VAL_UNSEEN));
        }
        wanted.push((sasra, VAL_UNSEEN_SHUFFLED));
        for phase in [Phase::Tf, Phase::Dagger] {
            let agent = Agent::Learned {
                arm: "sasra",
                phase,
            };
            wanted.push((agent, VAL_UNSEEN_STEP0));
        }
        for (agent, split) in wanted {
            // An arm the scale trains at the first seed only has that seed's evaluations.
            let trained = |seed: u64| match agent {
                Agent::Learned { arm, .. } => {
                    plan::arm(arm).is_some_and(|a| self.trains_at(a, seed))
                }
                Agent::Random | Agent::Forward => true,
            };
            let per_seed = self
                .seeds
                .iter()
                .filter(|&&s| trained(s))
                .map(|&s| self.episodes(agent, s, split))
                .collect::<Result<Vec<_>>>()?;
            results.evals.insert((agent, split), per_seed);
        }
        let report = results
            .report()
            .map_err(|e| anyhow::anyhow!("cannot make the tables: {e}"))?;
        write(&self.out.join("table1.md"), &report.table1_md())?;
        write(&self.out.join("table2.md"), &report.table2_md())?;
        write(&self.out.join("comparisons.md"), &report.comparisons_md())?;
        write(&self.out.join("tables.csv"), &report.tables_csv())?;
        write(&self.out.join("comparisons.csv"), &report.comparisons_csv())?;
        write(
            &self.out.join("timer_control.csv"),
            &report.timer_control_csv(),
        )?;
        Ok(report)
    }

    /// val_seen SPL and nDTW per epoch and the training loss per iteration of every run, the
    /// DAgger epochs after teacher forcing's.
    fn curves(&self) -> Result<()> {
        let dir = self.out.join("curves");
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        let (mut spl, mut ndtw, mut loss) = (Vec::new(), Vec::new(), Vec::new());
        for &seed in &self.seeds {
            for arm in ARMS.iter().filter(|a| self.trains_at(a, seed)) {
                let name = if self.seeds.len() > 1 {
                    format!("{} s{seed}", arm.key)
                } else {
                    arm.key.to_owned()
                };
                let (mut s, mut n, mut l) = (Vec::new(), Vec::new(), Vec::new());
                for phase in [Phase::Tf, Phase::Dagger] {
                    if phase == Phase::Dagger && !arm.dagger {
                        continue;
                    }
                    let run = self.run_dir(arm, phase, seed);
                    for (spl_v, ndtw_v) in epoch_validations(&run)? {
                        s.push((s.len() as f64, spl_v));
                        n.push((n.len() as f64, ndtw_v));
                    }
                    for v in iteration_losses(&run)? {
                        l.push((l.len() as f64 + 1.0, v));
                    }
                }
                spl.push(Series {
                    name: name.clone(),
                    points: s,
                });
                ndtw.push(Series {
                    name: name.clone(),
                    points: n,
                });
                loss.push(Series {
                    name,
                    points: running_mean(&l, 10),
                });
            }
        }
        let scale = self.cfg.scale.name();
        for (file, title, x, y, series) in [
            (
                "val_seen_spl.png",
                format!("val_seen SPL per epoch ({scale})"),
                "epoch (teacher forcing, then DAgger)",
                "SPL",
                spl,
            ),
            (
                "val_seen_ndtw.png",
                format!("val_seen nDTW per epoch ({scale})"),
                "epoch (teacher forcing, then DAgger)",
                "nDTW",
                ndtw,
            ),
            (
                "loss.png",
                format!("training loss, mean of 10 iterations ({scale})"),
                "iteration",
                "loss",
                loss,
            ),
        ] {
            let plot = LinePlot {
                title,
                x_label: x.into(),
                y_label: y.into(),
                series,
            };
            let img = plot.draw(960, 540);
            let path = dir.join(file);
            sasra_render::write_rgb_png(&path, img.width, img.height, &img.rgb)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    }

    /// `sasra show` of SASRA (DAgger, the first seed) on val_unseen: the success and the
    /// failure with the lowest episode ids. Returns which episodes they are.
    fn figure4(&self) -> Result<serde_json::Value> {
        let arm = plan::arm("sasra").context("SASRA is in the plan")?;
        let seed = self.seeds[0];
        let agent = Agent::Learned {
            arm: arm.key,
            phase: Phase::Dagger,
        };
        let eps = self.episodes(agent, seed, VAL_UNSEEN)?;
        let mut ids = BTreeMap::new();
        for (what, success) in [("success", 1.0), ("failure", 0.0)] {
            let pick = eps
                .iter()
                .filter(|e| e.metrics.success == success)
                .map(|e| e.episode_id)
                .min();
            ids.insert(what, pick);
            let Some(id) = pick else {
                eprintln!("reproduce: figure 4 has no {what}: SASRA (DAgger) has none among the {} val_unseen episodes", eps.len());
                continue;
            };
            let out = self.out.join("figure4").join(format!("{what}_{id}"));
            if out.join("episode.json").is_file() && out.join("overview.png").is_file() {
                continue;
            }
            let checkpoint = self.best(arm, Phase::Dagger, seed);
            if !checkpoint.is_file() {
                eprintln!(
                    "reproduce: figure 4's {what} (episode {id}) is not drawn: {} was taken from a collection without its checkpoint",
                    self.run_dir(arm, Phase::Dagger, seed).display()
                );
                continue;
            }
            super::show::run(&ShowArgs {
                checkpoint,
                split: self.split_file(VAL_UNSEEN),
                scenes: self.scenes(),
                episode: id,
                out,
                overview: 6,
                max_steps: None,
            })?;
        }
        Ok(serde_json::json!(ids))
    }
}

/// (SPL, nDTW) of each validated epoch of a run, in epoch order.
fn epoch_validations(run: &Path) -> Result<Vec<(f64, f64)>> {
    let file = run.join(sasra_protocol::RESULTS_FILE);
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("cannot read {}", file.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", file.display()))?;
    let epochs = v["epochs"]
        .as_array()
        .with_context(|| format!("{}: no `epochs` list", file.display()))?;
    Ok(epochs
        .iter()
        .filter_map(|e| Some((e["val"]["spl"].as_f64()?, e["val"]["ndtw"].as_f64()?)))
        .collect())
}

/// The loss of each training iteration of a run in order; a unit that was redone after a kill
/// logged its iterations twice, and the later lines are the ones that count.
fn iteration_losses(run: &Path) -> Result<Vec<f64>> {
    let file = run.join(sasra_protocol::LOG_FILE);
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("cannot read {}", file.display()))?;
    let mut by_key = BTreeMap::new();
    for line in text.lines() {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        if v["event"] != "iteration" {
            continue;
        }
        if let (Some(e), Some(i), Some(l)) = (
            v["epoch"].as_u64(),
            v["iteration"].as_u64(),
            v["loss"].as_f64(),
        ) {
            by_key.insert((e, i), l);
        }
    }
    Ok(by_key.into_values().collect())
}

/// The mean of each point and the `window - 1` before it.
fn running_mean(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    (0..points.len())
        .map(|i| {
            let from = (i + 1).saturating_sub(window);
            let w = &points[from..=i];
            (
                points[i].0,
                w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64,
            )
        })
        .collect()
}

fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))
}

/// The first of `fields` in which `have` and `want` differ.
fn first_difference<'a>(
    have: &serde_json::Value,
    want: &serde_json::Value,
    fields: &[&'a str],
) -> Option<&'a str> {
    fields.iter().copied().find(|&f| have[f] != want[f])
}

fn write(path: &Path, text: &str) -> Result<()> {
    sasra_scene::write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Which part of how many, and the whole's remaining time from the parts that did work so far
/// (training and evaluation measured apart; a part found already done takes no time).
struct Tracker {
    training: Vec<bool>,
    seconds: Vec<Option<f64>>,
    started: Instant,
}

impl Tracker {
    fn new(units: &[Unit]) -> Tracker {
        Tracker {
            training: units.iter().map(Unit::is_training).collect(),
            seconds: vec![None; units.len()],
            started: Instant::now(),
        }
    }

    fn begin(&self, i: usize, unit: &Unit) {
        let eta = self.eta(i).map_or("not known yet".to_owned(), |s| {
            format!("about {}", minutes(s))
        });
        eprintln!(
            "reproduce [{}/{}] {} ({} elapsed; time left for the whole: {eta})",
            i + 1,
            self.training.len(),
            unit.describe(),
            minutes(self.started.elapsed().as_secs_f64())
        );
    }

    fn end(&mut self, i: usize, seconds: f64) {
        self.seconds[i] = Some(seconds);
    }

    /// Seconds left from part `next` on, or `None` before anything of a kind left has been
    /// measured doing work.
    fn eta(&self, next: usize) -> Option<f64> {
        let mean = |training: bool| {
            let done: Vec<f64> = self
                .seconds
                .iter()
                .zip(&self.training)
                .filter(|(s, t)| **t == training && s.is_some_and(|s| s > 1.0))
                .filter_map(|(s, _)| *s)
                .collect();
            (!done.is_empty()).then(|| done.iter().sum::<f64>() / done.len() as f64)
        };
        let (train, eval) = (mean(true), mean(false));
        self.training[next..]
            .iter()
            .map(|&t| if t { train } else { eval })
            .sum()
    }
}

fn minutes(s: f64) -> String {
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
