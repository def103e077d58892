//! Synthetic tiny episodes shared by the integration tests.
#![allow(dead_code)]

use sasra_model::{
    backend, Backbones, EpisodeData, FrameFeatures, ModelConfig, ModelKind, Preset, SplitMix64,
};

pub fn tiny(kind: ModelKind) -> ModelConfig {
    ModelConfig::preset(kind, None, Preset::Tiny).expect("tiny preset")
}

/// Random features for `steps` frames through random seeded backbones.
pub fn features(
    cfg: &ModelConfig,
    steps: usize,
    rng: &mut SplitMix64,
) -> (FrameFeatures, Vec<f32>) {
    let backbones = Backbones::new(cfg, &backend::cpu(), 5).expect("backbones");
    let frames = sasra_model::bench::random_frames(cfg, steps, rng);
    let obs = sasra_model::bench::observations(&frames);
    let feats = backbones.encode_frames(&obs).expect("encode");
    let maps = frames.iter().flat_map(|f| f.2.iter().copied()).collect();
    (feats, maps)
}

/// An episode with random inputs and the given expert actions (teacher forcing: prev actions
/// are the expert's).
pub fn episode(
    cfg: &ModelConfig,
    instruction: Vec<u32>,
    expert: Vec<u8>,
    rng: &mut SplitMix64,
) -> EpisodeData {
    let (features, maps) = features(cfg, expert.len(), rng);
    let prev = std::iter::once(0)
        .chain(expert.iter().take(expert.len() - 1).map(|a| a + 1))
        .collect();
    EpisodeData {
        instruction,
        features,
        maps,
        prev_actions: prev,
        // A steady walk to the goal (read only by a model with the progress monitor).
        progress: (0..expert.len())
            .map(|s| s as f32 / expert.len() as f32)
            .collect(),
        expert_actions: expert,
    }
}

pub fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}
