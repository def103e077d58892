//! The SASRA agent and its baselines (paper section 3; SPEC sections 7-9), in burn 0.22.
//!
//! - [`ModelConfig`] (kind, ablation, sizes, [`Preset`]s) builds a [`Model`] with
//!   [`ModelConfig::init`]. burn 0.22 keeps the backend in the [`Device`], so models are not
//!   generic; [`backend`] is the one place that picks devices (Flex CPU by default, CUDA behind
//!   the `cuda` feature).
//! - [`Backbones`] (frozen; SmallCnn by default, torchvision ResNet-50 loading safetensors)
//!   turn observations ([`StepObs`]) into plain [`FrameFeatures`] that a feature store can cache.
//! - Stepping: [`Model::begin`] then [`Model::step`] per step; training:
//!   [`Model::forward_episodes`] over an [`EpisodeBatch`] of whole episodes, the
//!   [`inflection_loss`], and [`Trainer::train_step`]. Both ways give the same logits.
//! - [`save_checkpoint`] / [`load_checkpoint`]; [`bench_train`].
//!
//! Backbone and model weights are random, drawn from the seed, unless loaded.

pub mod backbone;
pub mod backend;
pub mod baselines;
pub mod bench;
pub mod blocks;
pub mod checkpoint;
pub mod config;
pub mod conv;
pub mod data;
pub mod diagnostics;
pub mod dropout;
mod error;
pub mod fused;
pub mod glove;
pub mod loss;
pub mod model;
pub mod norm;
pub mod pretrain;
pub mod resnet;
pub mod sasra;
#[cfg(test)]
mod testing;
pub mod train;

use std::sync::Mutex;

pub use burn;
pub use burn::tensor::Device;

pub use backbone::{Backbones, SmallCnn};
pub use bench::{bench_encoders, bench_train, bench_train_kind, BenchReport, EncoderBenchReport};
pub use blocks::LanguageEncoder;
pub use checkpoint::{
    file_digest, fnv1a, load_checkpoint, load_checkpoint_on, read_config, save_checkpoint,
};
pub use config::{Ablation, BackboneKind, MapPosition, ModelConfig, ModelKind, Preset};
pub use data::{EpisodeBatch, EpisodeData, FrameFeatures, InstructionBatch, StepObs};
pub use error::ModelError;
pub use glove::{load_word_embeddings, WordEmbeddings};
pub use loss::inflection_loss;
pub use model::{Model, RolloutState};
pub use resnet::ResNet;
pub use sasra::{HybridActionDecoder, RgbdLinguisticTransformer, SlamT};
pub use train::{LrSchedule, Trainer, TrainerConfig};

/// burn draws parameter initialisations from the device's RNG, which may be global: building
/// under one lock, seeded, and touching every parameter inside it makes a model a function of
/// its seed even when tests build models on several threads.
static INIT_LOCK: Mutex<()> = Mutex::new(());

struct Touch;

impl burn::module::ModuleVisitor for Touch {
    fn visit_float<const D: usize>(
        &mut self,
        param: &burn::module::Param<burn::tensor::Tensor<D>>,
    ) {
        let _ = param.val();
    }
}

pub(crate) fn seeded<M: burn::module::Module>(
    device: &Device,
    seed: u64,
    build: impl FnOnce() -> M,
) -> M {
    let _guard = INIT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    device.seed(seed);
    let module = build();
    module.visit(&mut Touch);
    module
}

pub(crate) fn tensor_to_vec<const D: usize>(
    t: burn::tensor::Tensor<D>,
) -> Result<Vec<f32>, ModelError> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .map_err(|e| ModelError::Data(format!("{e:?}")))
}

/// A small portable seeded RNG (SplitMix64) for synthetic inputs and benchmarks.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}
