//! The raw command line, as clap parses it.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// SASRA for Vision-and-Language Navigation in Continuous Environments.
///
/// One program for the VLN-CE research loop: procedural houses with RGB, depth and semantic
/// sensors, navigation and the shortest-path expert. Coordinates are Habitat's: y up, the
/// agent looks along -z at identity rotation, rotations are [x, y, z, w] quaternions,
/// positions are on the floor (the camera is 1.25 m above).
#[derive(Debug, Parser)]
#[command(
    name = "sasra",
    version,
    propagate_version = true,
    after_help = "Quick start:\n  sasra demo                                   # house 0, an expert walk, pictures in out/demo\n  sasra scene gen --seed 7 --out h7            # another house\n  sasra map h7 --out h7/map.png                # what it looks like from above\n  sasra bench render h7                        # frames per second of the sensors"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The quick start: generate a house, walk the expert to a goal, render what the agent
    /// sees at every step and write the pictures.
    Demo(DemoArgs),
    /// Generate or export scenes.
    #[command(subcommand)]
    Scene(SceneCommand),
    /// Render RGB, depth and semantic images at one pose.
    Render(RenderArgs),
    /// Draw a scene top-down: what stands on the floor in mpcat40 colours, light where the
    /// agent can stand, dark where it cannot.
    Map(MapArgs),
    /// Run an agent over a split and score it exactly as VLN-CE does: stats.json,
    /// episodes.jsonl and predictions.json (the leaderboard format) in --out. A run that was
    /// stopped resumes where it stopped.
    Eval(EvalArgs),
    /// Generate, read, check, summarise and convert VLN-CE episode files.
    #[command(subcommand)]
    Data(DataCommand),
    /// Train a model by the paper's protocol (teacher forcing with early stopping on val_seen,
    /// then DAgger) into a run directory that resumes when re-run; or, with --split and
    /// --iterations, a fixed number of teacher-forcing iterations (a quick memorisation check).
    Train(Box<TrainArgs>),
    /// Measure the renderer, the geodesic queries, the expert, the semantic map or a training
    /// iteration; prints one JSON line.
    Bench(BenchArgs),
    /// Draw what a trained agent saw and did in one episode, step by step (the paper's
    /// Figure 4): a PNG per step, an animated GIF, an overview and the episode as JSON.
    Show(ShowArgs),
    /// Pretrain the visual encoders of a model preset on targets the simulator gives for free
    /// (patch classes and room type for RGB, the layout ahead and free distances for depth),
    /// from frames in the benchmark's train houses; measured on val_unseen houses against a
    /// linear probe of the random encoders. Writes backbones.safetensors for --backbones.
    Pretrain(PretrainArgs),
    /// The paper's experiments in one resumable command: the benchmark, every model of Tables
    /// 1 and 2 trained by the protocol (teacher forcing, then DAgger), each evaluated on
    /// val_seen and val_unseen beside the blind agents, the paired tests of the paper's claims,
    /// the instruction-shuffling control, learning curves and Figure 4.
    Reproduce(ReproduceArgs),
}

#[derive(Debug, Args)]
#[command(after_help = "Scales (wall times on this project's 2-core machine):
  smoke  the tiny benchmark and the tiny model preset, 4 training episodes, 1 epoch, 3
         evaluation episodes per split: the plumbing end to end in a few minutes (CI runs it);
         its figures mean nothing
  small  the paper-size benchmark (seed 0), the tiny model preset (hidden 32), 300 training
         episodes, at most 6 epochs of teacher forcing (patience 3) and one DAgger round of 150
         episodes and 2 epochs, 100 evaluation episodes per split: about 2 hours at one seed
  paper  the paper's protocol at its sizes (hidden 512, all 10,819 training episodes, up to 20
         epochs, 3 DAgger rounds of 4 epochs, the whole validation splits), 3 seeds: not
         run; about four months per seed of training on 2 cores (measured whole epochs: Seq2Seq
         10 minutes, CMA about half an hour; SASRA's, from a slice of it, about 17 hours)

What it writes in --out:
  bench/                       the benchmark (sasra data gen), unless one of the scale is there
  pretrain/                    the encoders pretrained in the simulator (sasra pretrain; with
                               --encoders pretrained, the default)
  splits/                      the evaluation episodes: seeded subsets of val_seen and
                               val_unseen, and val_unseen with shuffled instructions
  runs/<model>/seed_<s>/tf/    each training run (sasra train's run directory); .../dagger/
                               starts from tf/best
  eval/<agent>/seed_<s>/<split>/   each evaluation (sasra eval's outputs)
  table1.md|csv, table2.md, comparisons.md|csv, report.json   the tables, the paired tests of
                               the paper's claims and the controls (mean over seeds and
                               episodes, 95% bootstrap interval over both)
  curves/val_seen_spl.png, curves/val_seen_ndtw.png, curves/loss.png   learning curves
  figure4/success_<id>/, figure4/failure_<id>/   sasra show for SASRA (DAgger) on val_unseen

Every part is a resumable run: re-running the same command continues where a killed one
stopped and ends with the same bytes; parts already done are only checked.

Examples:
  sasra reproduce --scale smoke --out repro-smoke
  sasra reproduce --scale small --out repro-small
  sasra reproduce --scale small --seeds 3 --out repro-small")]
pub struct ReproduceArgs {
    /// smoke (minutes, the plumbing), small (about 2 hours at one seed, the tiny preset),
    /// medium (the quick preset on 1,500 training episodes, 300 evaluation episodes per split,
    /// SASRA and CMA at 2 seeds: projected at about 14 hours, over several sittings) or
    /// paper (months on 2 cores).
    #[arg(long, value_enum)]
    pub scale: ScaleArg,
    /// The experiment's directory (created; an existing one is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Training seeds 0..N (default: 1 for smoke and small, 2 for medium, 3 for paper). At
    /// medium only SASRA and CMA train at the seeds after the first.
    #[arg(long)]
    pub seeds: Option<usize>,
    /// pretrained: first pretrain the preset's encoders (sasra pretrain, into <out>/pretrain)
    /// and train every model with them; random: the frozen random encoders of each seed.
    #[arg(long, value_enum, default_value_t = EncodersArg::Pretrained)]
    pub encoders: EncodersArg,
    /// Train and evaluate only these models, in this order (comma separated: sasra, seq2seq,
    /// cma, seq2seq-sm, cma-sm, sasra-no-sm, sasra-no-had, sasra-dir); the blind agents always.
    /// The tables need every model, so such a run stops after its parts and says what is left:
    /// the same command without --arms resumes the directory and completes it.
    #[arg(long, value_delimiter = ',')]
    pub arms: Vec<String>,
    /// The finished parts of the same reproduction made elsewhere (another machine, or one
    /// whose disk was lost): a directory of the same layout, its episodes gzipped or not and
    /// its checkpoints absent, as `tools/reproduce_collect.sh` writes it. Its finished
    /// evaluations are taken into --out, and so is each training run all of whose evaluations
    /// (and, for teacher forcing, its DAgger run) are taken, so that only the rest is
    /// trained and evaluated here. Repeatable; the first that has a part gives it.
    #[arg(long)]
    pub take: Vec<PathBuf>,
}

/// Which axis of a mesh file points up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum UpArg {
    /// +y up (Habitat's frame, glTF's convention, and every file sasra writes).
    #[default]
    Y,
    /// +z up (raw Matterport meshes): turned into the y-up frame on reading.
    Z,
}

impl UpArg {
    pub fn axis(self) -> sasra_scene::UpAxis {
        match self {
            UpArg::Y => sasra_scene::UpAxis::Y,
            UpArg::Z => sasra_scene::UpAxis::Z,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EncodersArg {
    Pretrained,
    Random,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Targets (the heads are discarded; only the encoders are kept, frozen):
  RGB encoder, 7 x 7 feature grid: which mpcat40 classes cover at least 5% of each cell (a
    1 x 1 convolution per cell, binary cross-entropy), and the room type the agent stands in
    (a linear layer over the pooled grid, cross-entropy): the in-simulator analogue of
    ImageNet's object categories.
  depth encoder, 4 x 4 feature grid: the navigable layout of the 4 m x 4 m square ahead as
    8 x 8 cells (binary cross-entropy), and the free distance along headings -40..40 degrees
    up to 5 m (squared error): what DD-PPO's depth encoder has to know to avoid walls.
The same heads are trained on the frozen random encoders of the same seed (the encoders a
training run of that seed would use): the linear probe the pretrained encoders must beat.
Held-out metrics on --val-frames frames of val_unseen houses (never rendered for training),
with 95% bootstrap intervals over frames and the paired difference: results.json.

Run directory: pretrain.json, state.json (epochs done), checkpoints/epoch_NNN/, log.jsonl,
results.json, backbones.safetensors. Re-running the same command resumes it.

Examples:
  sasra pretrain --bench bench --preset quick --out pre/quick
  sasra train --bench bench --preset quick --backbones pre/quick/backbones.safetensors --out runs/q"
)]
pub struct PretrainArgs {
    /// A benchmark directory (train/, val_unseen/, scenes/).
    #[arg(long)]
    pub bench: PathBuf,
    /// Model sizes whose encoders are pretrained (they fix the image sizes and channels).
    #[arg(long, value_enum, default_value_t = ModelPresetArg::Quick)]
    pub preset: ModelPresetArg,
    /// The run directory (created; an existing one is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Training frames, spread over the train houses.
    #[arg(long, default_value_t = 4000)]
    pub frames: usize,
    /// Held-out frames, spread over the val_unseen houses.
    #[arg(long, default_value_t = 1000)]
    pub val_frames: usize,
    #[arg(long, default_value_t = 8)]
    pub epochs: usize,
    #[arg(long, default_value_t = 32)]
    pub batch_size: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f64,
    /// Seed of the encoders' starting weights, the heads, the poses and the order.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ScaleArg {
    Smoke,
    Small,
    Medium,
    Paper,
}

#[derive(Debug, Args)]
#[command(
    after_help = "The protocol (SPEC section 9; the paper's section 4), with --bench:
  1. collect: the expert walks every training episode; each step's frozen-backbone features
     (fp16), map tokens (bit-packed), previous action and the expert's label go into
     <out>/store.redb, committed 16 trajectories at a time;
  2. teacher forcing: epochs over the store (batches of whole episodes, a seeded order), Adam
     with a triangular cyclical LR between --min-lr and --max-lr (one cycle every
     --lr-cycle-epochs); after each epoch the model is evaluated greedily on val_seen; `best`
     keeps the best SPL (SR breaks ties; a tie goes to the later epoch and does not count
     against the patience); stops after --patience epochs without a better one
     or at --max-epochs;
  3. DAgger (--regime tf-dagger): from teacher forcing's best, round n = 1..--dagger-rounds
     collects trajectories that execute the expert's action with probability
     --dagger-beta^n and otherwise one sampled from the current policy (labels: always the
     expert's), adds them to the store, and trains --dagger-epochs epochs over all of it
     (the teacher-forcing trajectories too: the paper's aggregated dataset). --regime dagger
     does the same from --from, over --store-from's teacher-forcing trajectories when given;
  4. diagnostics, after each validation: on 100 training trajectories and on the expert's
     trajectories of the validation episodes (val_store.redb, collected once), the model's
     teacher-forced probability of STOP at the expert's STOP step, how often STOP is its
     choice there, and its accuracy per action: results.json, log.jsonl, TensorBoard diag/.
     Low under teacher forcing is underfitting; high here but never stopping when it acts is
     drift, which DAgger addresses.
Optimizer: Adam as VLN-CE builds it (torch's epsilon 1e-8, no clipping) unless --adam-eps and
--grad-clip say otherwise; runs before 2026-12-22 used burn's epsilon 1e-5 and clipped at 1.
Re-running the same command on the same --out resumes it (a killed run loses only the unit of
work in flight, at most --save-every minutes of an epoch, and ends with the same bytes); a
different option is refused, naming it.

Run directory: run.json (the resolved configuration), state.json, results.json (per-epoch
loss and validation, best epoch), log.jsonl (every iteration), store.redb,
checkpoints/epoch_NNN/, best and last (links to checkpoints), val/epoch_NNN/ (VLN-CE stats).

Examples:
  sasra data gen --preset tiny --seed 0 --out bench
  sasra train --bench bench --model sasra --preset tiny --out runs/sasra
  sasra eval --agent sasra --checkpoint runs/sasra/best/checkpoint.safetensors --split bench/val_unseen --scenes bench/scenes --out runs/sasra/val_unseen
  sasra train --bench bench --model sasra --preset quick --regime tf --train-episodes 500 --val-episodes 100 --out runs/q
  sasra train --model sasra --preset tiny --split bench/train --scenes bench/scenes --out runs/memo --episodes 2 --iterations 100 --lr 3e-3"
)]
pub struct TrainArgs {
    /// The model: sasra, seq2seq, cma, seq2seq-sm or cma-sm.
    #[arg(long, default_value = "sasra")]
    pub model: String,
    /// A SASRA ablation: no-sm (no semantic map) or no-had (a plain recurrent decoder).
    #[arg(long)]
    pub ablation: Option<String>,
    /// The map tokens' positional encoding (models with a map): gaussian (the paper's, a
    /// function of distance from the agent only) or directional (beyond the paper: the
    /// Gaussian plus a learned 2D encoding, so the map branch tells left from right).
    #[arg(long, default_value = "gaussian")]
    pub map_position: String,
    /// VLN-CE's progress monitor (cma and cma-sm only): an auxiliary head on the second GRU
    /// regressed on each step's progress to the goal, (d_0 - d_t) / d_0, beside the action
    /// loss (weight 1, VLN-CE's PROGRESS_MONITOR.alpha).
    #[arg(long)]
    pub progress_monitor: bool,
    /// Seq2Seq and Seq2Seq-SM read an embedding of the previous action (VLN-CE's
    /// SEQ2SEQ.use_prev_action; off by default there and here; runs before 2026-12-22 had
    /// it on). CMA and SASRA always read it.
    #[arg(long)]
    pub prev_action: bool,
    /// Model sizes: tiny (tests), quick (CPU, hidden 128) or paper (hidden 512).
    #[arg(long, value_enum, default_value_t = ModelPresetArg::Quick)]
    pub preset: ModelPresetArg,
    /// The run directory (created; an existing one is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the weights (model and backbones), the subsets, the data order and the DAgger
    /// mix.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// VLN-CE's GloVe-50d table (R2R_VLNCE_v1-3_preprocessed/embeddings.json.gz), loaded and
    /// frozen as VLN-CE does (default: learned word embeddings).
    #[arg(long)]
    pub embeddings: Option<PathBuf>,
    /// Whole episodes per training step (VLN-CE: 5).
    #[arg(long, default_value_t = 5)]
    pub batch_size: usize,
    /// Parts each training step's batch is cut into, one thread each (default: one per core;
    /// a resumed run keeps the count it recorded). Results are the same bytes for a given
    /// count on any machine; another count gives the same step up to float rounding.
    #[arg(long)]
    pub shards: Option<usize>,

    /// Minutes between mid-epoch checkpoints (weights, Adam's state and the epoch's place),
    /// so a killed run resumes inside the epoch it was in and ends with the same bytes; 0:
    /// after every iteration. A paper-preset SASRA epoch is about a day on 2 cores.
    #[arg(long, default_value_t = 30.0, requires = "bench")]
    pub save_every: f64,
    /// Take the teacher-forcing trajectories from another run's store (its directory or its
    /// store.redb) instead of collecting them: allowed when both runs see the same
    /// observations (benchmark, --train-episodes, --seed, encoders, cameras, map; Seq2Seq and
    /// CMA share one, as do the models with a map), refused naming the first that differs.
    /// The source must not be in use by a running process. With --regime dagger, the source
    /// is the teacher-forcing run --from came from (it must hold every training episode):
    /// its trajectories are the dagger run's round 0, and each DAgger epoch trains over them
    /// and the rounds so far, as the paper's aggregated dataset and --regime tf-dagger do;
    /// without it a dagger run trains on its own rounds alone (VLN-CE's DAgger from a
    /// checkpoint).
    #[arg(long, requires = "bench")]
    pub store_from: Option<PathBuf>,
    /// The protocol: a benchmark directory with train/, val_seen/ and scenes/.
    #[arg(long, conflicts_with_all = ["split", "iterations"])]
    pub bench: Option<PathBuf>,
    /// tf-dagger (teacher forcing, then DAgger from its best), tf, or dagger (from --from).
    #[arg(long, default_value = "tf-dagger")]
    pub regime: String,
    /// The checkpoint (`.../checkpoint.safetensors`) that --regime dagger starts from.
    #[arg(long = "from")]
    pub from: Option<PathBuf>,
    /// Frozen encoders to train with instead of random ones (`sasra pretrain`'s
    /// backbones.safetensors, checked against the preset; copied into the run and part of its
    /// identity). A --regime dagger run defaults to the ones beside --from.
    #[arg(long)]
    pub backbones: Option<PathBuf>,
    /// The frozen backbones: small-cnn (the presets' small CNNs, random or from --backbones)
    /// or resnet50, the paper's (torchvision's ResNet-50 on RGB, 2048 x 7 x 7 features, and a
    /// ResNet-50 on depth with a 1x1 compression to the preset's depth channels, as DD-PPO's
    /// encoder). With resnet50, --rgb-weights and --depth-weights load torchvision's layout;
    /// without them its weights are random (seeded). Use it with --preset paper (224 px RGB,
    /// 256 px depth: the sizes the real weights were trained at).
    #[arg(long, value_enum, default_value_t = BackboneArg::SmallCnn)]
    pub backbone: BackboneArg,
    /// With --backbone resnet50: the RGB trunk's weights in torchvision's layout, e.g.
    /// ImageNet's (`torchvision.models.resnet50(weights=...).state_dict()` saved with
    /// safetensors.torch.save_file; `fc.*` and the batch-norm counters are ignored). Converted
    /// into the run's backbones.safetensors, which records their identity.
    #[arg(long, requires = "bench", conflicts_with = "backbones")]
    pub rgb_weights: Option<PathBuf>,
    /// With --backbone resnet50: the depth ResNet-50 in torchvision's layout (`conv1.weight`
    /// of shape [64, 1, 7, 7]) and, where the file holds them, its compression
    /// `compress.weight` [C_d, 2048, 1, 1] and `compress.bias` [C_d] (otherwise seeded). A
    /// DD-PPO checkpoint (GroupNorm, its own names) must be converted to this layout first.
    #[arg(long, requires = "bench", conflicts_with = "backbones")]
    pub depth_weights: Option<PathBuf>,
    /// Teacher forcing: at most this many epochs (paper: 20).
    #[arg(long, default_value_t = 20)]
    pub max_epochs: usize,
    /// Teacher forcing stops after this many epochs without a better val_seen SPL.
    #[arg(long, default_value_t = 4)]
    pub patience: usize,
    /// The cyclical LR's low end (paper: 2e-6).
    #[arg(long, default_value_t = 2e-6)]
    pub min_lr: f64,
    /// The cyclical LR's high end (paper: 1e-4).
    #[arg(long, default_value_t = 1e-4)]
    pub max_lr: f64,
    /// Epochs per whole LR cycle (low, high, low).
    #[arg(long, default_value_t = 4.0)]
    pub lr_cycle_epochs: f64,
    /// Clip each parameter's gradient to this L2 norm; 0 (the default, as VLN-CE) does not
    /// clip. Runs before 2026-12-22 clipped at 1.
    #[arg(long, default_value_t = 0.0)]
    pub grad_clip: f32,
    /// Adam's epsilon (VLN-CE's, torch's default: 1e-8; runs before 2026-12-22 used burn's
    /// 1e-5).
    #[arg(long, default_value_t = 1e-8)]
    pub adam_eps: f32,
    /// DAgger rounds (paper: 3).
    #[arg(long, default_value_t = 3)]
    pub dagger_rounds: usize,
    /// Round n executes the expert's action with probability beta^n (paper: 0.75).
    #[arg(long, default_value_t = 0.75)]
    pub dagger_beta: f64,
    /// Epochs over the aggregated store per DAgger round (paper: 4).
    #[arg(long, default_value_t = 4)]
    pub dagger_epochs: usize,
    /// Episodes collected per DAgger round, a seeded draw (default: every training episode).
    #[arg(long)]
    pub dagger_episodes: Option<usize>,
    /// Train on a seeded subset of this many train episodes (default: all).
    #[arg(long)]
    pub train_episodes: Option<usize>,
    /// Validate on a seeded subset of this many val_seen episodes (default: all).
    #[arg(long)]
    pub val_episodes: Option<usize>,
    /// Episodes stepped together by validation.
    #[arg(long, default_value_t = 16)]
    pub eval_batch: usize,

    /// Fixed-iteration mode: a split directory (holding `<name>.json.gz`) or its file.
    #[arg(long, requires_all = ["scenes", "iterations"])]
    pub split: Option<PathBuf>,
    /// Fixed-iteration mode: the directory that episode `scene_id`s are relative to.
    #[arg(long)]
    pub scenes: Option<PathBuf>,
    /// Fixed-iteration mode: train on the first N episodes of the split (default: all).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Fixed-iteration mode: training iterations (one batch of whole episodes each).
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Fixed-iteration mode: Adam's constant learning rate (VLN-CE: 2.5e-4).
    #[arg(long, default_value_t = 2.5e-4)]
    pub lr: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackboneArg {
    /// The presets' small strided CNNs.
    SmallCnn,
    /// torchvision's ResNet-50 (RGB) and a depth ResNet-50 with a 1x1 compression.
    Resnet50,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelPresetArg {
    /// Hidden 32, 64 x 64 images: seconds per run, for tests.
    Tiny,
    /// Hidden 128, 112 x 112 images: the CPU preset.
    Quick,
    /// The paper's sizes: hidden 512, 4 heads, feed-forward 1024, 224 RGB and 256 depth.
    Paper,
}

#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    after_help = "Example:\n  sasra data gen --preset tiny --seed 0 --out bench\n  sasra eval --agent oracle --split bench/val_unseen --scenes bench/scenes --out runs/oracle\n  sasra eval --agent sasra --checkpoint runs/sasra/checkpoint.safetensors --split bench/val_unseen --scenes bench/scenes --out runs/sasra/eval --batch 16\n\nOn a cluster, one part per job (a Slurm array: tools/slurm_eval.sh), then one merge:\n  sasra eval --agent forward --split bench/val_unseen --scenes bench/scenes --out runs/fwd/part-$SLURM_ARRAY_TASK_ID --shard $SLURM_ARRAY_TASK_ID/8\n  sasra eval merge runs/fwd/part-* --out runs/fwd"
)]
pub struct EvalArgs {
    #[command(subcommand)]
    pub command: Option<EvalCommand>,
    /// The agent: random, forward (VLN-CE's hand-crafted agent), oracle (the expert), or a
    /// trained model (sasra, seq2seq, cma, seq2seq-sm, cma-sm) with --checkpoint.
    #[arg(long, required = true)]
    pub agent: Option<String>,
    /// The trained model's `checkpoint.safetensors` (with config.json and
    /// backbones.safetensors beside it), for a learned --agent.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// A split directory (holding `<name>.json.gz` and `<name>_gt.json.gz`) or its
    /// `{split}.json.gz`.
    #[arg(long, required = true)]
    pub split: Option<PathBuf>,
    /// The directory that episode `scene_id`s are relative to.
    #[arg(long, required = true)]
    pub scenes: Option<PathBuf>,
    /// Directory for the results (and the journal a stopped run resumes from).
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
    /// Seed of the random agents (per episode, with the episode id).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Render RGB, depth and semantics at every step even though these agents are blind:
    /// the results are the same, the time is what evaluation with rendering on costs.
    #[arg(long)]
    pub render: bool,
    /// Episodes a learned --agent runs side by side (default 16): the split's episodes in
    /// waves of N, in file order; each step renders the running episodes in parallel and calls
    /// the model once for all of them; finished episodes leave the batch. Batched arithmetic
    /// rounds differently, so results may depend on N: it is recorded in eval_config.json and
    /// a run resumes only with the same N. --batch 1 steps one episode at a time. Not for the
    /// blind agents.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub batch: Option<usize>,
    /// The timer control (a learned sasra only): its hybrid action decoder reads the
    /// sinusoidal encoding of step 0 at every step instead of the step reached, so it has no
    /// clock to stop by. Recorded in the evaluation's identity.
    #[arg(long)]
    pub hold_step_encoding: bool,
    /// Evaluate only part K of N (0 <= K < N) of the split, for a cluster's job array: the
    /// split's episodes in file order (a learned agent's waves of --batch, whole), unit u in
    /// part u mod N. Each part resumes on its own; `sasra eval merge` joins the parts into the
    /// files one unsharded run writes, byte for byte.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<sasra_eval::Shard>,
}

#[derive(Debug, Subcommand)]
pub enum EvalCommand {
    /// Join the parts of an evaluation run with --shard K/N into the stats.json,
    /// episodes.jsonl and predictions.json of an unsharded run (byte for byte). Refuses a part
    /// of another evaluation (agent, split, seed, options, part count), a part given twice, a
    /// missing or unfinished part, naming it.
    Merge(EvalMergeArgs),
}

#[derive(Debug, Args)]
pub struct EvalMergeArgs {
    /// The parts' output directories (every K of one N).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Where the merged results go.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Writes into --out: step_NNN.png (one per action: RGB | depth | semantic | the egocentric semantic map, above the house top-down with the agent's path so far in blue, the reference path in green, the goal in red and the action taken as a glyph), episode.gif (every step, looping), overview.png (--overview steps from the first to the last, like the paper's Figure 4) and episode.json (the instruction, each step's action, the expert's action, position and distance to the goal, and VLN-CE's metrics).\n\nExample:\n  sasra show --checkpoint runs/quick-sasra/best/checkpoint.safetensors --split paper/val_unseen --scenes paper/scenes --episode 7 --out runs/show/7"
)]
pub struct ShowArgs {
    /// The trained model's `checkpoint.safetensors` (with config.json and
    /// backbones.safetensors beside it).
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// A split directory (holding `<name>.json.gz` and `<name>_gt.json.gz`) or its
    /// `{split}.json.gz`.
    #[arg(long)]
    pub split: PathBuf,
    /// The directory that episode `scene_id`s are relative to.
    #[arg(long)]
    pub scenes: PathBuf,
    /// The episode's id in the split.
    #[arg(long)]
    pub episode: u64,
    /// Directory for the pictures and episode.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Steps in overview.png, spread evenly from the first to the last (1 to 12).
    #[arg(long, default_value_t = 6)]
    pub overview: usize,
    /// Stop drawing after this many actions (the episode's own end otherwise: STOP or VLN-CE's
    /// 500-action cap); the metrics are then of the part drawn.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub max_steps: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// A few houses and a few dozen episodes: seconds; for tests and the quick start.
    Tiny,
    /// The paper's sizes: train 10,819 episodes over 61 houses, val_seen 778, val_unseen 1,839
    /// over 11 houses.
    Paper,
}

#[derive(Debug, Subcommand)]
pub enum DataCommand {
    /// Generate the benchmark: <out>/scenes/..., and <out>/{train,val_seen,val_unseen}/ with
    /// {split}.json.gz and {split}_gt.json.gz in the VLN-CE format.
    Gen {
        #[arg(long, value_enum)]
        preset: PresetArg,
        /// Same seed, same files, byte for byte.
        #[arg(long)]
        seed: u64,
        /// Directory to write into (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the figures that matter for each split file, side by side: episodes, scenes,
    /// geodesic distance, reference-path points, instruction words, the expert's actions (from
    /// the `{split}_gt.json.gz` beside it, when present) and vocabulary coverage.
    Stats {
        /// `{split}.json.gz` files (VLN-CE format), ours or the real ones.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print one JSON object per file instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// The instruction-shuffling control: a copy of a split in which every episode keeps its
    /// start, goal and reference path but has the instruction of an episode on another path
    /// (a seeded permutation). An agent that follows language fails on it; one that succeeds as
    /// often as on the real split is not reading the instructions. Writes
    /// <out>/{name}.json.gz and the unchanged <out>/{name}_gt.json.gz, a split directory that
    /// `sasra eval --split` reads.
    Shuffle {
        /// The split directory (holding `{name}.json.gz` and `{name}_gt.json.gz`) or its
        /// `{name}.json.gz`.
        #[arg(long)]
        split: PathBuf,
        /// The directory to write the shuffled split into.
        #[arg(long)]
        out: PathBuf,
        /// Same seed, same shuffle.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Read a VLN-CE file, validate it, and write it again (`{split}.json.gz` or
    /// `{split}_gt.json.gz`, told apart by the `_gt` suffix).
    Convert {
        /// The file to read.
        input: PathBuf,
        /// The file to write (written atomically).
        output: PathBuf,
    },
    /// Check a split against the scenes it names before using it: every episode's start, goal
    /// and reference points on the navigable space (within 5 cm, and within 0.5 m of its
    /// floor, Habitat's rule), our geodesic distance beside the file's, and the expert walked
    /// to the goal. Runs as far as the scenes present allow and names each missing scan with
    /// how many episodes need it. Prints a table of what fails and why; exits 1 if anything
    /// does. Works on the real R2R-CE files with Habitat's `data/scene_datasets` as --scenes.
    Check {
        /// A split directory or its `{split}.json.gz`.
        #[arg(long)]
        split: PathBuf,
        /// The directory the episodes' `scene_id`s are relative to.
        #[arg(long)]
        scenes: PathBuf,
        /// Also write every episode's findings as JSON here.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Seed of the house and of the start and goal.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Directory for the house, the frames and the map.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Image side in pixels (RGB, depth and semantic alike).
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Teacher-forcing epochs of the small SASRA the demo trains on the tiny benchmark (then
    /// one DAgger round); 0 skips training it.
    #[arg(long, default_value_t = 4)]
    pub epochs: usize,
}

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Generate a procedural house: <out>/house.json (the layout) and <out>/house.glb.
    Gen {
        /// Same seed, same house, byte for byte.
        #[arg(long)]
        seed: u64,
        /// Directory to write the house into (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
    /// Write a scene as a mesh (.glb, .gltf, .obj or .ply) with the class of every face kept.
    Export {
        /// A house directory, house.json, or a mesh file.
        scene: PathBuf,
        /// The output file; its extension picks the format.
        #[arg(long)]
        out: PathBuf,
        /// The mesh file's up axis: y, or z for a z-up mesh (raw Matterport).
        #[arg(long, value_enum, default_value_t = UpArg::Y)]
        up: UpArg,
        /// Write Habitat's Matterport3D layout instead of one file: --out is the scan
        /// directory `<dir>/<scan>`, which gets `<scan>.glb` and `<scan>_semantic.ply` (z-up,
        /// as Matterport's; the PLY's faces carry object ids only) and `<scan>.house` (what
        /// each object is). No `.navmesh`: that needs Recast.
        #[arg(long, value_enum)]
        layout: Option<LayoutArg>,
    },
}

/// A dataset's file layout for `sasra scene export --layout`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LayoutArg {
    /// Habitat's Matterport3D scan: glb, semantic PLY and .house, z-up.
    Mp3d,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Example:\n  sasra render out/demo/house --position 2.1,0,3.4 --rotation 0,0.3827,0,0.9239 --out frame\n\nA position off the navigable space is refused, and the error names the nearest one that is\non it; `sasra map` shows where that space is. --rotation 0,0.3827,0,0.9239 turns the agent\n45 degrees to the left of -z."
)]
pub struct RenderArgs {
    /// A house directory, house.json, or a mesh file (.glb, .gltf, .obj, .ply).
    pub scene: PathBuf,
    /// The agent's floor position x,y,z in metres (the camera is 1.25 m above it).
    #[arg(long, allow_hyphen_values = true)]
    pub position: String,
    /// The agent's rotation as a quaternion x,y,z,w (Habitat's order).
    #[arg(long, allow_hyphen_values = true, default_value = "0,0,0,1")]
    pub rotation: String,
    /// Directory for rgb.png, depth.png, semantic.png, semantic_color.png and instance.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Image side in pixels.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Render even if the position is not on the navigable space.
    #[arg(long)]
    pub anywhere: bool,
    /// The mesh file's up axis: y, or z for a z-up mesh (raw Matterport).
    #[arg(long, value_enum, default_value_t = UpArg::Y)]
    pub up: UpArg,
}

#[derive(Debug, Args)]
pub struct MapArgs {
    /// A house directory, house.json, or a mesh file.
    pub scene: PathBuf,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Pixels per metre.
    #[arg(long, default_value_t = 40)]
    pub scale: u32,
    /// The mesh file's up axis: y, or z for a z-up mesh (raw Matterport).
    #[arg(long, value_enum, default_value_t = UpArg::Y)]
    pub up: UpArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BenchTarget {
    /// Frames per second of RGB + depth + semantic (or --depth-only).
    Render,
    /// Geodesic distance-to-goal queries per second once the goal's field exists.
    Nav,
    /// Expert (greedy geodesic follower) actions per second.
    Expert,
    /// The semantic map's cost per 256 x 256 frame: depth and semantics into the map, then the
    /// egocentric crop.
    Map,
    /// One training iteration (batch 8, episodes of 20 steps: encoding the frames, then the
    /// training step, also reported alone as train_step_s, which is what an iteration costs the
    /// protocol on its stored features) and one batch-1 inference step of a model at --preset;
    /// needs no scene.
    Train,
    /// The frozen backbones' forward over 160 frames and one pretraining step (batch 32) at
    /// --preset; needs no scene. Same JSON keys as `tools/sasra_torch.py --bench-encoders`.
    Encoders,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// What to measure.
    pub target: BenchTarget,
    /// A house directory, house.json, or a mesh file (render, nav, expert, map).
    pub scene: Option<PathBuf>,
    /// The mesh file's up axis: y, or z for a z-up mesh (raw Matterport).
    #[arg(long, value_enum, default_value_t = UpArg::Y)]
    pub up: UpArg,
    /// Model sizes (train and encoders only).
    #[arg(long, value_enum, default_value_t = ModelPresetArg::Quick)]
    pub preset: ModelPresetArg,
    /// The model (train only): sasra, seq2seq, cma, seq2seq-sm or cma-sm.
    #[arg(long, default_value = "sasra")]
    pub model: String,
    /// Seconds to measure for (at least).
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Image side in pixels (render only).
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Render depth alone (render only).
    #[arg(long)]
    pub depth_only: bool,
    /// Parts the training step's batch is cut into, one thread each (train only; default: one
    /// per core). Pin cores with `taskset` to measure scaling: the shards' threads are not
    /// --threads' pool.
    #[arg(long)]
    pub shards: Option<usize>,
    /// Steps per benchmark episode (train only). SASRA's decoder attends over its history, so
    /// its cost per step grows with the episode: R2R-CE's reference paths average about 55
    /// steps, our benchmark's default is 20.
    #[arg(long, default_value_t = sasra_model::bench::BENCH_STEPS)]
    pub steps: usize,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed for the sampled poses, starts and goals.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}
