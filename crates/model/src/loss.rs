//! The training loss (SPEC section 9; paper section 3.4): inflection-weighted cross-entropy.

use burn::tensor::activation::log_softmax;
use burn::tensor::Tensor;

use crate::data::EpisodeBatch;

/// The progress monitor's loss weight (VLN-CE's `MODEL.PROGRESS_MONITOR.alpha`, 1.0).
pub const PROGRESS_MONITOR_ALPHA: f32 = 1.0;

/// Inflection-weighted cross-entropy: per episode `sum_t(w_t CE_t) / sum_t(w_t)` with
/// `w_t = inflection_weight` where the expert action differs from the previous expert action
/// (and at step 0), 1 elsewhere, 0 in padding; the mean over the episodes. `logits`
/// `[B, T, 4]` -> a scalar `[1]`.
pub fn inflection_loss(logits: Tensor<3>, batch: &EpisodeBatch) -> Tensor<1> {
    let [b, t, _] = logits.dims();
    let logp = log_softmax(logits, 2);
    let picked = logp
        .gather(2, batch.expert_actions.clone().reshape([b, t, 1]))
        .reshape([b, t]);
    let w = batch.weights.clone();
    let per_episode = (picked.neg() * w.clone()).sum_dim(1) / w.sum_dim(1);
    per_episode.mean()
}

/// VLN-CE's progress-monitor loss summed over the valid steps of `batch`: `alpha * sum_t
/// (p_t - target_t)^2`, from the predictions `[B, T]`; `None` when the batch carries no
/// progress targets (`progress_monitor` off). VLN-CE (`AuxLosses.reduce`) takes the mean over
/// every valid step of the batch, so a caller divides by the batch's steps (a shard, by the
/// whole batch's).
pub fn progress_loss_sum(predicted: Tensor<2>, batch: &EpisodeBatch) -> Option<Tensor<1>> {
    let target = batch.progress.clone()?;
    // The valid steps are those with a loss weight (padding has 0).
    let valid = batch.weights.clone().greater_elem(0.0).float();
    let err = (predicted - target) * valid;
    Some((err.clone() * err).sum().mul_scalar(PROGRESS_MONITOR_ALPHA))
}
