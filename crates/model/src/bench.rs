//! `bench_train`: the cost of one training iteration and of one inference step at a preset's
//! sizes, on random but seeded inputs.

use std::time::Instant;

use serde::Serialize;

use crate::data::{EpisodeData, StepObs};
use crate::train::{Trainer, TrainerConfig};
use crate::{backend, Backbones, ModelConfig, ModelError, ModelKind, Preset, SplitMix64};

/// Episodes per training iteration in the benchmark.
pub const BENCH_EPISODES: usize = 8;
/// Steps per episode in the benchmark, unless asked for another length.
pub const BENCH_STEPS: usize = 20;

/// What `bench_train` measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchReport {
    /// Model kind name.
    pub kind: String,
    /// Preset name.
    pub preset: String,
    /// Median seconds of one training iteration (8 episodes x `steps` steps: backbones without
    /// gradients + forward + loss + backward + Adam step), after a warm-up.
    pub iteration_s: f64,
    /// Median seconds of the same iterations' training step alone (forward + loss + backward +
    /// Adam on features already encoded): what an iteration costs the protocol, which encodes
    /// every frame once, when it collects, and trains on the stored features.
    pub train_step_s: f64,
    /// Median milliseconds of one batch-1 inference step (backbones + model step).
    pub step_ms: f64,
    /// Trainable parameters of the model.
    pub params: usize,
    /// Episodes per iteration.
    pub episodes: usize,
    /// Steps per episode.
    pub steps: usize,
    /// Map tokens per step.
    pub map_tokens: usize,
    /// Parts the training step's batch was cut into, one thread each.
    pub shards: usize,
}

impl BenchReport {
    /// One JSON line.
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// Random observations at the config's sizes: `(rgb, depth, map)` for `n` frames.
pub fn random_frames(
    cfg: &ModelConfig,
    n: usize,
    rng: &mut SplitMix64,
) -> Vec<(Vec<u8>, Vec<f32>, Vec<f32>)> {
    (0..n)
        .map(|_| {
            let rgb = (0..cfg.rgb_size_px * cfg.rgb_size_px * 3)
                .map(|_| (rng.next_u64() % 256) as u8)
                .collect();
            let depth = (0..cfg.depth_size_px * cfg.depth_size_px)
                .map(|_| rng.next_f32())
                .collect();
            let map = (0..cfg.map_tokens() * cfg.map_channels)
                .map(|_| (rng.next_f32() < 0.1) as u8 as f32)
                .collect();
            (rgb, depth, map)
        })
        .collect()
}

/// [`random_frames`] as the backbones' inputs.
pub fn observations(frames: &[(Vec<u8>, Vec<f32>, Vec<f32>)]) -> Vec<StepObs<'_>> {
    frames
        .iter()
        .map(|(r, d, m)| StepObs {
            rgb: r,
            depth: d,
            map: m,
        })
        .collect()
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs.get(xs.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The median of `repeats` calls of `run` (each returning its seconds) after one warm-up call.
fn median_after_warm_up(
    repeats: usize,
    mut run: impl FnMut() -> Result<f64, ModelError>,
) -> Result<f64, ModelError> {
    run()?;
    Ok(median(
        (0..repeats).map(|_| run()).collect::<Result<_, _>>()?,
    ))
}

/// [`bench_train_kind`] for SASRA, with the default [`crate::train::SHARDS`] and
/// [`BENCH_STEPS`].
pub fn bench_train(preset: Preset) -> Result<BenchReport, ModelError> {
    bench_train_kind(ModelKind::Sasra, preset, crate::train::SHARDS, BENCH_STEPS)
}

/// Benchmarks one model kind at a preset on the CPU (Flex) backend (after
/// [`backend::tune_allocator`], as the `sasra` binary runs), its training step cut into
/// `shards` parts, on episodes of `steps` steps (SASRA's decoder attends over its history, so
/// its cost per step grows with the episode; R2R-CE's episodes average about 55 steps).
pub fn bench_train_kind(
    kind: ModelKind,
    preset: Preset,
    shards: usize,
    steps: usize,
) -> Result<BenchReport, ModelError> {
    if steps < 2 {
        return Err(ModelError::input(
            "steps",
            format!("benchmark episodes of {steps} steps: expected at least 2"),
        ));
    }
    backend::tune_allocator();
    let cfg = ModelConfig::preset(kind, None, preset)?;
    let cpu = backend::cpu();
    let backbones = Backbones::new(&cfg, &cpu, 1)?;
    // The PyTorch twin's Trainer (tools/sasra_torch.py): clipped at 1 per parameter, eps 1e-5.
    let tcfg = TrainerConfig {
        shards,
        grad_clip_norm: Some(1.0),
        adam_eps: 1e-5,
        ..TrainerConfig::default()
    };
    let mut trainer = Trainer::new(&cfg, tcfg, &backend::train_device(), 2)?;
    let mut rng = SplitMix64::new(3);
    let frames = random_frames(&cfg, BENCH_EPISODES * steps, &mut rng);
    let episodes_input: Vec<(Vec<u32>, Vec<u8>, Vec<u8>)> = (0..BENCH_EPISODES)
        .map(|_| {
            let ins = (0..60)
                .map(|_| 2 + (rng.next_u64() % (cfg.vocab_size as u64 - 2)) as u32)
                .collect();
            let expert: Vec<u8> = (0..steps).map(|_| (rng.next_u64() % 4) as u8).collect();
            let prev = std::iter::once(0)
                .chain(expert.iter().take(steps - 1).map(|a| a + 1))
                .collect();
            (ins, prev, expert)
        })
        .collect();
    let iteration = |trainer: &mut Trainer| -> Result<(f64, f64), ModelError> {
        let start = Instant::now();
        let mut episodes = Vec::with_capacity(BENCH_EPISODES);
        for (e, (ins, prev, expert)) in episodes_input.iter().enumerate() {
            let obs = observations(&frames[e * steps..(e + 1) * steps]);
            let features = backbones.encode_frames(&obs)?;
            let maps = obs.iter().flat_map(|o| o.map.iter().copied()).collect();
            episodes.push(EpisodeData {
                instruction: ins.clone(),
                features,
                maps,
                prev_actions: prev.clone(),
                expert_actions: expert.clone(),
                progress: Vec::new(),
            });
        }
        let step = Instant::now();
        trainer.train_step(&episodes)?;
        Ok((start.elapsed().as_secs_f64(), step.elapsed().as_secs_f64()))
    };
    iteration(&mut trainer)?;
    let times = (0..3)
        .map(|_| iteration(&mut trainer))
        .collect::<Result<Vec<_>, _>>()?;
    let iteration_s = median(times.iter().map(|t| t.0).collect());
    let train_step_s = median(times.iter().map(|t| t.1).collect());
    let model = trainer.inference_model();
    let mut state = model.begin(&[&episodes_input[0].0])?;
    let mut step_times = Vec::new();
    for (s, obs) in observations(&frames[..steps]).into_iter().enumerate() {
        let start = Instant::now();
        let feats = backbones.encode_frames(&[obs])?;
        model.step(&mut state, &feats, obs.map, &[episodes_input[0].1[s]])?;
        if s > 0 {
            step_times.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(BenchReport {
        kind: kind.name().into(),
        preset: preset.name().into(),
        iteration_s,
        train_step_s,
        step_ms: median(step_times),
        params: model.num_trainable_params(),
        episodes: BENCH_EPISODES,
        steps,
        map_tokens: cfg.map_tokens(),
        shards,
    })
}

/// Frames the encoder benchmark encodes in one call (a training iteration's 8 x 20).
pub const BENCH_ENCODE_FRAMES: usize = 160;
/// Frames per pretraining step in the encoder benchmark (`sasra pretrain`'s batch).
pub const BENCH_PRETRAIN_BATCH: usize = 32;

/// What `bench_encoders` measured: the same JSON keys as
/// `python3 tools/sasra_torch.py --bench-encoders`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EncoderBenchReport {
    /// Always `"encoders"`.
    pub bench: String,
    /// Preset name.
    pub preset: String,
    /// Frames per encoding call.
    pub frames: usize,
    /// Median seconds to encode `frames` frames with both frozen backbones (RGB and depth
    /// through their CNNs, no gradients), inputs already tensors.
    pub encode_s: f64,
    /// Frames per pretraining step.
    pub pretrain_batch: usize,
    /// Median seconds of one pretraining step from the frames' bytes and targets (input
    /// tensors, both encoders and the four heads: forward, the four losses, backward, Adam).
    pub pretrain_step_s: f64,
}

/// Times the backbones' forward over [`BENCH_ENCODE_FRAMES`] frames and one pretraining step
/// over [`BENCH_PRETRAIN_BATCH`] frames at a preset, each the median of `repeats` runs after a
/// warm-up, on random but seeded inputs.
pub fn bench_encoders(preset: Preset, repeats: usize) -> Result<EncoderBenchReport, ModelError> {
    use crate::pretrain::{
        FrameTargets, PretrainNet, PretrainTrainer, LAYOUT_CELLS, PATCH_CELLS, PATCH_CLASSES, RAYS,
        ROOM_TYPES,
    };
    backend::tune_allocator();
    let cfg = ModelConfig::preset(ModelKind::Sasra, None, preset)?;
    let mut rng = SplitMix64::new(5);
    let frames = random_frames(&cfg, BENCH_ENCODE_FRAMES, &mut rng);
    let obs = observations(&frames);
    let cpu = backend::cpu();
    let backbones = Backbones::new(&cfg, &cpu, 1)?;
    let (rgb, depth) = backbones.input_tensors(&obs, &cpu)?;
    let encode = || -> Result<f64, ModelError> {
        let start = Instant::now();
        let (fr, fd) = backbones.forward(rgb.clone(), depth.clone());
        crate::tensor_to_vec(fr)?;
        crate::tensor_to_vec(fd)?;
        Ok(start.elapsed().as_secs_f64())
    };
    let encode_s = median_after_warm_up(repeats, encode)?;

    let batch = &obs[..BENCH_PRETRAIN_BATCH];
    let targets: Vec<FrameTargets> = (0..BENCH_PRETRAIN_BATCH)
        .map(|i| FrameTargets {
            patch: (0..PATCH_CLASSES * PATCH_CELLS)
                .map(|_| (rng.next_f32() < 0.1) as u8 as f32)
                .collect(),
            room: Some(i % ROOM_TYPES),
            layout: (0..LAYOUT_CELLS)
                .map(|_| (rng.next_f32() < 0.5) as u8 as f32)
                .collect(),
            rays: (0..RAYS).map(|_| rng.next_f32()).collect(),
        })
        .collect();
    let net = PretrainNet::new(&cfg, &backend::train_device(), 1, true)?;
    let mut trainer = PretrainTrainer::new(net, 1e-3);
    let pretrain_step_s = median_after_warm_up(repeats, || {
        let start = Instant::now();
        trainer.step(batch, &targets)?;
        Ok(start.elapsed().as_secs_f64())
    })?;
    Ok(EncoderBenchReport {
        bench: "encoders".into(),
        preset: preset.name().into(),
        frames: BENCH_ENCODE_FRAMES,
        encode_s,
        pretrain_batch: BENCH_PRETRAIN_BATCH,
        pretrain_step_s,
    })
}
