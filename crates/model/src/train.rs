//! The training step: Adam, gradient clipping, a learning-rate schedule hook (SPEC section 9).

use burn::grad_clipping::GradientClippingConfig;
use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Tensor;
use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::data::{EpisodeBatch, EpisodeData};
use crate::loss::{inflection_loss, progress_loss_sum};
use crate::{tensor_to_vec, Model, ModelConfig, ModelError};

/// The training objective of `batch`, a part of a training batch that holds `share` of its
/// episodes and `total_steps` valid steps in all: the inflection loss times `share`, plus the
/// progress monitor's squared errors summed over the part and divided by `total_steps` (VLN-CE's
/// `AuxLosses.reduce` takes the mean over every valid step of the whole batch), so that the
/// parts' objectives add up to the whole batch's.
fn objective(model: &Model, batch: &EpisodeBatch, share: f32, total_steps: usize) -> Tensor<1> {
    let (logits, progress) = model.forward_training(batch);
    let loss = inflection_loss(logits, batch).mul_scalar(share);
    match progress.and_then(|p| progress_loss_sum(p, batch)) {
        Some(pm) => loss + pm.div_scalar(total_steps as f32),
        None => loss,
    }
}

/// The learning rate over iterations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum LrSchedule {
    /// `TrainerConfig::lr` throughout (VLN-CE: 2.5e-4).
    Constant,
    /// Triangular cyclical LR (Smith 2017) between `min_lr` and `max_lr`, rising for
    /// `half_cycle` iterations then falling (SPEC: 2e-6 .. 1e-4).
    Triangular {
        /// Lowest LR.
        min_lr: f64,
        /// Highest LR.
        max_lr: f64,
        /// Iterations from the lowest to the highest LR.
        half_cycle: usize,
    },
}

impl LrSchedule {
    /// The LR at `iteration` (0-based) given the base LR.
    pub fn lr(&self, base: f64, iteration: usize) -> f64 {
        match *self {
            LrSchedule::Constant => base,
            LrSchedule::Triangular {
                min_lr,
                max_lr,
                half_cycle,
            } => {
                let h = half_cycle.max(1) as f64;
                let pos = (iteration as f64 / h) % 2.0;
                let x = if pos <= 1.0 { pos } else { 2.0 - pos };
                min_lr + (max_lr - min_lr) * x
            }
        }
    }
}

/// Adam's epsilon in torch, and so in VLN-CE's `torch.optim.Adam(params, lr)`.
pub const ADAM_EPS: f32 = 1e-8;

/// Optimiser settings: VLN-CE's (`torch.optim.Adam`, no clipping) by default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainerConfig {
    /// Base learning rate (VLN-CE: 2.5e-4).
    pub lr: f64,
    /// Clip each parameter's gradient to this L2 norm (burn clips per parameter tensor);
    /// `None` disables clipping, as VLN-CE does (its trainers call `optimizer.step()` on the
    /// raw gradients).
    pub grad_clip_norm: Option<f32>,
    /// Adam's epsilon (torch's and so VLN-CE's: 1e-8; burn's own default is 1e-5).
    pub adam_eps: f32,
    /// The LR schedule.
    pub schedule: LrSchedule,
    /// Parts the batch of each step is cut into, each on its own thread (see
    /// [`Trainer::train_step`]). Results are the same bytes for a given count whatever the
    /// number of threads or cores; another count gives the same step up to float rounding.
    pub shards: usize,
    /// Seeds the dropout masks ([`crate::dropout`]): a step's masks are a function of it, the
    /// iteration and the shard, so a run resumed from a checkpoint draws what an
    /// uninterrupted one does.
    pub dropout_seed: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            lr: 2.5e-4,
            grad_clip_norm: None,
            adam_eps: ADAM_EPS,
            schedule: LrSchedule::Constant,
            shards: SHARDS,
            dropout_seed: 0,
        }
    }
}

/// Trains a [`Model`] on batches of whole episodes (teacher forcing or DAgger data). The model
/// lives on an autodiff device ([`crate::backend::train_device`]); deterministic on CPU given
/// the seed.
pub struct Trainer {
    model: Model,
    optim: ModuleOptimizer,
    cfg: TrainerConfig,
    iteration: usize,
    lr_override: Option<f64>,
}

impl std::fmt::Debug for Trainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("cfg", &self.cfg)
            .field("iteration", &self.iteration)
            .finish()
    }
}

impl Trainer {
    /// A fresh model from `model_cfg` and `seed` on `device` (which must have autodiff).
    pub fn new(
        model_cfg: &ModelConfig,
        cfg: TrainerConfig,
        device: &burn::tensor::Device,
        seed: u64,
    ) -> Result<Self, ModelError> {
        if !device.is_autodiff() {
            return Err(ModelError::input(
                "device",
                "training needs an autodiff device (backend::train_device)",
            ));
        }
        Self::from_model(model_cfg.init(device, seed)?, cfg)
    }

    /// Trains an existing model (a fresh one or a loaded checkpoint, on a plain device or
    /// forked to an autodiff one): burn's `train` puts its parameters into training on the
    /// autodiff version of their device (gradients tracked, except the ones frozen on
    /// purpose, such as a frozen word-embedding table).
    ///
    /// # Errors
    /// The model could not be put on an autodiff device.
    pub fn from_model(model: Model, cfg: TrainerConfig) -> Result<Self, ModelError> {
        let model = model.train();
        if !model.device().is_autodiff() {
            return Err(ModelError::input(
                "device",
                "training needs a model on an autodiff device (fork it to backend::train_device)",
            ));
        }
        let mut adam = AdamConfig::new().with_epsilon(cfg.adam_eps);
        if let Some(norm) = cfg.grad_clip_norm {
            adam = adam.with_grad_clipping(Some(GradientClippingConfig::Norm(norm)));
        }
        Ok(Self {
            model,
            optim: adam.init(),
            cfg,
            iteration: 0,
            lr_override: None,
        })
    }

    /// The model being trained (on the autodiff device).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model without autodiff, for stepping and checkpoints.
    pub fn inference_model(&self) -> Model {
        self.model.valid()
    }

    /// Iterations done.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// The LR of the next iteration.
    pub fn lr(&self) -> f64 {
        self.lr_override
            .unwrap_or_else(|| self.cfg.schedule.lr(self.cfg.lr, self.iteration))
    }

    /// Sets the LR of the following iterations, overriding the schedule (a protocol that
    /// measures its schedule in epochs sets it before each step); `None` returns to the
    /// schedule.
    pub fn set_lr(&mut self, lr: Option<f64>) {
        self.lr_override = lr;
    }

    /// Sets the count of iterations done (a resumed run continues its count).
    pub fn set_iteration(&mut self, iteration: usize) {
        self.iteration = iteration;
    }

    /// Adam's state (moments and step counts per parameter), written atomically to `path`: a
    /// manifest of the model's parameters (path and shape) and burn's burnpack bytes.
    /// Parameter ids are derived from parameter paths, so a model built by another process from
    /// the same config finds its state again ([`Trainer::load_optimizer`]).
    ///
    /// # Errors
    /// The state could not be serialised or the file written.
    pub fn save_optimizer(&self, path: &Path) -> Result<(), ModelError> {
        save_optimizer_state(&self.optim, &self.model, path)
    }

    /// Restores Adam's state saved by [`Trainer::save_optimizer`] for this same model (every
    /// parameter path and shape as saved).
    ///
    /// # Errors
    /// A missing, truncated or foreign file, or one saved for another model, naming it.
    pub fn load_optimizer(&mut self, path: &Path) -> Result<(), ModelError> {
        let optim = std::mem::replace(&mut self.optim, AdamConfig::new().init());
        self.optim = load_optimizer_state(optim, &self.model, path)?;
        Ok(())
    }

    /// The loss of a batch without training on it.
    pub fn loss(&self, episodes: &[EpisodeData]) -> Result<f32, ModelError> {
        let model = self.model.valid();
        let batch = EpisodeBatch::new(model.config(), episodes, &model.device())?;
        let steps = batch.lengths.iter().sum();
        let loss = objective(&model, &batch, 1.0, steps);
        Ok(tensor_to_vec(loss)?.first().copied().unwrap_or(f32::NAN))
    }

    /// One iteration: forward over the whole episodes, inflection-weighted loss, backward,
    /// clipped Adam step. Returns the loss before the step.
    ///
    /// The batch is cut into [`TrainerConfig::shards`] runs of whole episodes with about equal numbers of
    /// steps ([`shard_bounds`]); each runs its forward and backward on its own thread, on its
    /// own fork of the model (its own autodiff graph: burn serialises backward passes that
    /// share a graph), with its part of the loss (its episodes' mean times their share of the
    /// batch). The gradients are summed in shard order, so the step is the full batch's
    /// gradient step and the same bytes whichever thread finishes first.
    pub fn train_step(&mut self, episodes: &[EpisodeData]) -> Result<f32, ModelError> {
        self.train_step_in(episodes, self.cfg.shards)
    }

    /// [`Trainer::train_step`] with the batch cut into `shards` parts (at least 1, at most one
    /// per episode). Every number of shards gives the same step up to float rounding; the
    /// number is part of what makes a run reproducible byte for byte.
    pub fn train_step_in(
        &mut self,
        episodes: &[EpisodeData],
        shards: usize,
    ) -> Result<f32, ModelError> {
        if episodes.is_empty() {
            return Err(ModelError::input("episodes", "an empty batch"));
        }
        let bounds = shard_bounds(episodes, shards);
        let total = episodes.len() as f32;
        let total_steps = episodes.iter().map(EpisodeData::steps).sum::<usize>();
        let (seed, iteration) = (self.cfg.dropout_seed, self.iteration);
        let shard = |index: usize,
                     range: std::ops::Range<usize>|
         -> Result<(f32, GradientsParams), ModelError> {
            let stream = crate::dropout::stream_seed(seed, iteration, index);
            crate::dropout::with_stream(stream, || {
                let replica = self.model.clone().fork(&self.model.device());
                let part = &episodes[range];
                let batch = EpisodeBatch::new(replica.config(), part, &replica.device())?;
                let loss = objective(&replica, &batch, part.len() as f32 / total, total_steps);
                let value = tensor_to_vec(loss.clone())?
                    .first()
                    .copied()
                    .unwrap_or(f32::NAN);
                Ok((
                    value,
                    GradientsParams::from_grads(loss.backward(), &replica),
                ))
            })
        };
        let results: Vec<Result<(f32, GradientsParams), ModelError>> =
            std::thread::scope(|scope| {
                let handles: Vec<_> = bounds[1..]
                    .iter()
                    .enumerate()
                    .map(|(i, range)| {
                        let range = range.clone();
                        let shard = &shard;
                        scope.spawn(move || shard(i + 1, range))
                    })
                    .collect();
                let mut results = vec![shard(0, bounds[0].clone())];
                for handle in handles {
                    results.push(handle.join().unwrap_or_else(|_| {
                        Err(ModelError::input("train_step", "a shard's thread panicked"))
                    }));
                }
                results
            });
        let mut value = 0.0;
        let mut grads: Option<GradientsParams> = None;
        for result in results {
            let (v, g) = result?;
            value += v;
            grads = Some(match grads {
                None => g,
                Some(sum) => add_gradients(&self.model, sum, g),
            });
        }
        let grads = grads.expect("at least one shard");
        let lr = self.lr();
        self.model = self.optim.step(lr, self.model.clone(), grads);
        self.iteration += 1;
        Ok(value)
    }
}

/// The first bytes of an optimizer state file.
const OPTIM_MAGIC: &[u8; 9] = b"SASRAOPT\x01";

/// A burnpack container with its tensors in name order. burn writes an optimizer's tensors in
/// its parameter map's (hash) order, so two identical states would give different bytes.
fn in_name_order(bytes: burn::tensor::Bytes) -> Result<burn::tensor::Bytes, burn_pack::Error> {
    let reader = burn_pack::Reader::from_bytes(bytes)?;
    let metadata = reader.metadata().clone();
    let scalars = reader.scalars().clone();
    let mut tensors = reader.into_tensors()?;
    tensors.sort_by(|a, b| a.name.cmp(&b.name));
    let mut writer = burn_pack::Writer::new(tensors);
    for (key, value) in &scalars {
        writer = writer.with_scalar(key, *value);
    }
    for (key, value) in &metadata {
        writer = writer.with_metadata(key, value);
    }
    writer.into_bytes()
}

/// Writes an optimizer's state for `module` atomically to `path`: a magic, a manifest of the
/// module's parameters (path and shape) and burn's burnpack bytes with the tensors in name
/// order (so the same state gives the same bytes).
pub(crate) fn save_optimizer_state<M: Module>(
    optim: &ModuleOptimizer,
    module: &M,
    path: &Path,
) -> Result<(), ModelError> {
    let fail = |message: String| ModelError::Checkpoint {
        path: path.to_path_buf(),
        message: format!("optimizer state: {message}"),
    };
    let state = optim
        .into_bytes()
        .map_err(|e| fail(e.to_string()))
        .and_then(|b| in_name_order(b).map_err(|e| fail(e.to_string())))?;
    let manifest = serde_json::to_vec(&param_manifest(module)).unwrap_or_default();
    let mut bytes = Vec::with_capacity(OPTIM_MAGIC.len() + 8 + manifest.len() + state.len());
    bytes.extend_from_slice(OPTIM_MAGIC);
    bytes.extend_from_slice(&(manifest.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&manifest);
    bytes.extend_from_slice(&state[..]);
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    let tmp = crate::checkpoint::temp_beside(path);
    std::fs::write(&tmp, &bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// `optim` with the state [`save_optimizer_state`] wrote for this same module (every
/// parameter path and shape as saved).
pub(crate) fn load_optimizer_state<M: Module>(
    optim: ModuleOptimizer,
    module: &M,
    path: &Path,
) -> Result<ModuleOptimizer, ModelError> {
    let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let fail = |message: String| ModelError::Checkpoint {
        path: path.to_path_buf(),
        message,
    };
    let rest = bytes
        .strip_prefix(OPTIM_MAGIC)
        .ok_or_else(|| fail("not an optimizer state written by sasra".into()))?;
    let len = rest
        .get(..8)
        .map(|b| u64::from_le_bytes(b.try_into().unwrap_or_default()) as usize)
        .ok_or_else(|| fail("truncated header".into()))?;
    let manifest = rest
        .get(8..8usize.saturating_add(len))
        .ok_or_else(|| fail("truncated manifest".into()))?;
    let saved: Vec<String> =
        serde_json::from_slice(manifest).map_err(|e| fail(format!("manifest: {e}")))?;
    let ours = param_manifest(module);
    if let Some((a, b)) = saved.iter().zip(&ours).find(|(a, b)| a != b) {
        return Err(fail(format!(
            "saved for parameter {a}, this model has {b} there: the state of another model"
        )));
    }
    if saved.len() != ours.len() {
        return Err(fail(format!(
            "saved for {} parameters, this model has {}: the state of another model",
            saved.len(),
            ours.len()
        )));
    }
    let state = burn::tensor::Bytes::from_bytes_vec(rest[8 + len..].to_vec());
    let record = burn::optim::OptimizerRecord::from_bytes(state)
        .map_err(|e| fail(format!("optimizer state: {e}")))?;
    Ok(optim.load_record(record))
}

/// `path [shape]` of every float parameter of `model`, in visiting order.
fn param_manifest<M: Module>(model: &M) -> Vec<String> {
    struct Paths {
        at: Vec<String>,
        out: Vec<String>,
    }
    impl ModuleVisitor for Paths {
        fn enter_module(&mut self, name: &str, _container_type: &str) {
            self.at.push(name.to_owned());
        }
        fn exit_module(&mut self, _name: &str, _container_type: &str) {
            self.at.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let shape = param.val().shape();
            self.out
                .push(format!("{} {:?}", self.at.join("."), shape.as_slice()));
        }
    }
    let mut p = Paths {
        at: Vec::new(),
        out: Vec::new(),
    };
    model.visit(&mut p);
    p.out
}

/// How many parts [`Trainer::train_step`] cuts a batch into unless told
/// ([`TrainerConfig::shards`]): a fixed number, so that a library user's result does not depend
/// on the machine. The command line defaults to [`default_shards`] and records the count.
pub const SHARDS: usize = 2;

/// A shard per core of this machine (`std::thread::available_parallelism`, 1 when unknown): the
/// command line's default.
pub fn default_shards() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Cuts `episodes` into at most `shards` consecutive, non-empty runs with about equal numbers
/// of steps (a run ends once it reaches its share of the steps).
pub fn shard_bounds(episodes: &[EpisodeData], shards: usize) -> Vec<std::ops::Range<usize>> {
    let shards = shards.clamp(1, episodes.len().max(1));
    let steps: Vec<usize> = episodes.iter().map(|e| e.expert_actions.len()).collect();
    let total: usize = steps.iter().sum();
    let mut bounds = Vec::with_capacity(shards);
    let (mut start, mut seen) = (0, 0);
    for (i, &len) in steps.iter().enumerate() {
        seen += len;
        let left = steps.len() - (i + 1);
        let parts_left = shards - bounds.len() - 1;
        let reached = seen * shards >= total * (bounds.len() + 1);
        if parts_left > 0 && left >= parts_left && (reached || left == parts_left) {
            bounds.push(start..i + 1);
            start = i + 1;
        }
    }
    bounds.push(start..steps.len());
    bounds
}

/// `a + b` for every parameter of `model` that has a gradient in either.
fn add_gradients(model: &Model, a: GradientsParams, b: GradientsParams) -> GradientsParams {
    struct Adder {
        a: GradientsParams,
        b: GradientsParams,
        sum: GradientsParams,
    }
    impl ModuleVisitor for Adder {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let summed = match (self.a.remove::<D>(param.id), self.b.remove::<D>(param.id)) {
                (Some(x), Some(y)) => x + y,
                (Some(x), None) | (None, Some(x)) => x,
                (None, None) => return,
            };
            self.sum.register(param.id, summed);
        }
    }
    let mut adder = Adder {
        a,
        b,
        sum: GradientsParams::new(),
    };
    model.visit(&mut adder);
    adder.sum
}

#[cfg(test)]
mod tests {
    use super::*;

    fn episodes(lengths: &[usize]) -> Vec<EpisodeData> {
        lengths
            .iter()
            .map(|&n| EpisodeData {
                instruction: vec![2],
                features: crate::FrameFeatures {
                    frames: 0,
                    rgb_channels: 0,
                    depth_channels: 0,
                    rgb: Vec::new(),
                    depth: Vec::new(),
                },
                maps: Vec::new(),
                prev_actions: vec![0; n],
                expert_actions: vec![0; n],
                progress: Vec::new(),
            })
            .collect()
    }

    #[test]
    fn shards_balance_steps_and_cover_every_episode_once() {
        // (episode lengths, shards, the expected runs as (start, end)).
        type Case = (&'static [usize], usize, &'static [(usize, usize)]);
        let cases: &[Case] = &[
            (&[20; 8], 2, &[(0, 4), (4, 8)]),
            (&[5], 2, &[(0, 1)]),
            (&[5, 5], 2, &[(0, 1), (1, 2)]),
            (&[30, 5, 5, 5, 5], 2, &[(0, 1), (1, 5)]),
            (&[5, 5, 5, 5, 30], 2, &[(0, 4), (4, 5)]),
            (&[1, 1, 1, 1, 1, 1], 3, &[(0, 2), (2, 4), (4, 6)]),
            (&[10, 1, 1], 3, &[(0, 1), (1, 2), (2, 3)]),
            (&[4, 4, 4], 1, &[(0, 3)]),
        ];
        for (lengths, shards, want) in cases {
            let got: Vec<(usize, usize)> = shard_bounds(&episodes(lengths), *shards)
                .into_iter()
                .map(|r| (r.start, r.end))
                .collect();
            assert_eq!(got, want.to_vec(), "{lengths:?} in {shards}");
        }
    }
}
