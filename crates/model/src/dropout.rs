//! Dropout whose masks come from a seeded stream, never from burn's device RNG.
//!
//! burn's `Dropout::forward` draws its mask from the backend's global RNG, which is seeded from
//! the operating system's entropy unless a program seeds it, and which the shards of a training
//! step (one thread each) would share in whatever order they reach it. Here every mask is drawn
//! from a stream local to the thread, which [`with_stream`] sets for the length of one shard's
//! forward pass from the training seed, the iteration and the shard's index. The masks are then
//! a function of those three and of the order of the dropout calls in the model's code, so a
//! training run gives the same bytes every time and a run resumed from a checkpoint (which
//! holds the iteration) draws what an uninterrupted one does.

use burn::nn::transformer::PositionWiseFeedForward;
use burn::nn::Dropout;
use burn::tensor::{Tensor, TensorData};
use std::cell::RefCell;

use crate::SplitMix64;

thread_local! {
    static STREAM: RefCell<Option<SplitMix64>> = const { RefCell::new(None) };
}

/// The stream of one shard of one training step.
pub fn stream_seed(seed: u64, iteration: usize, shard: usize) -> u64 {
    let mut mix = SplitMix64::new(seed ^ 0xd50f_0000_0000_0000);
    let a = mix.next_u64();
    let mut mix = SplitMix64::new(a ^ iteration as u64);
    let b = mix.next_u64();
    SplitMix64::new(b ^ (shard as u64).rotate_left(32)).next_u64()
}

/// Runs `f` with this thread's dropout stream seeded with `seed` (the stream it had before is
/// put back after).
pub fn with_stream<R>(seed: u64, f: impl FnOnce() -> R) -> R {
    let before = STREAM.with(|s| s.replace(Some(SplitMix64::new(seed))));
    let out = f();
    STREAM.with(|s| *s.borrow_mut() = before);
    out
}

/// `layer`'s dropout of `x`: where burn's would act (a layer in training, on an autodiff
/// device, with a probability above 0), each element is kept with probability `1 - p` and
/// scaled by `1 / (1 - p)`, the mask drawn from this thread's stream (a stream seeded with 0
/// where no [`with_stream`] set one); elsewhere `x` itself.
pub fn dropout<const D: usize>(layer: &Dropout, x: Tensor<D>) -> Tensor<D> {
    if !layer.training.is_enabled() || !x.device().is_autodiff() || layer.prob == 0.0 {
        return x;
    }
    let keep = 1.0 - layer.prob;
    // A 24-bit draw below `keep * 2^24` keeps the element.
    let threshold = (keep * (1u64 << 24) as f64).round() as u64;
    let scale = (1.0 / keep) as f32;
    let shape = x.shape();
    let n = shape.num_elements();
    let mask: Vec<f32> = STREAM.with(|s| {
        let mut s = s.borrow_mut();
        let stream = s.get_or_insert_with(|| SplitMix64::new(0));
        (0..n)
            .map(|_| {
                if stream.next_u64() >> 40 < threshold {
                    scale
                } else {
                    0.0
                }
            })
            .collect()
    });
    let mask = Tensor::<D>::from_data(TensorData::new(mask, shape), &x.device());
    x * mask
}

/// burn's position-wise feed-forward (`linear_inner`, activation, dropout, `linear_outer`) with
/// the dropout of [`dropout`].
pub fn feed_forward<const D: usize>(ff: &PositionWiseFeedForward, x: Tensor<D>) -> Tensor<D> {
    let x = ff.activation.forward(ff.linear_inner.forward(x));
    ff.linear_outer.forward(dropout(&ff.dropout, x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::DropoutConfig;

    fn ones(n: usize) -> Tensor<1> {
        Tensor::from_data(
            TensorData::new(vec![1.0f32; n], [n]),
            &crate::backend::train_device(),
        )
    }

    fn values(t: Tensor<1>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    #[test]
    fn masks_follow_the_stream_and_keep_about_one_minus_p() {
        let layer = DropoutConfig::new(0.25).init();
        let draw = |seed| with_stream(seed, || values(dropout(&layer, ones(20_000))));
        let a = draw(stream_seed(7, 3, 0));
        assert_eq!(
            a,
            draw(stream_seed(7, 3, 0)),
            "the same stream, the same mask"
        );
        for other in [
            stream_seed(8, 3, 0),
            stream_seed(7, 4, 0),
            stream_seed(7, 3, 1),
        ] {
            assert_ne!(a, draw(other));
        }
        let kept = a.iter().filter(|&&v| v != 0.0).count() as f64 / a.len() as f64;
        assert!((kept - 0.75).abs() < 0.01, "kept {kept}");
        assert!(a.iter().all(|&v| v == 0.0 || (v - 4.0 / 3.0).abs() < 1e-6));
        // Two calls in one stream draw different masks.
        let (x, y) = with_stream(1, || {
            (
                values(dropout(&layer, ones(64))),
                values(dropout(&layer, ones(64))),
            )
        });
        assert_ne!(x, y);
    }

    #[test]
    fn inference_and_p_zero_leave_the_input_alone() {
        let plain: Tensor<1> = Tensor::from_data(
            TensorData::new(vec![1.0f32; 100], [100]),
            &crate::backend::cpu(),
        );
        let layer = DropoutConfig::new(0.5).init();
        assert_eq!(values(dropout(&layer, plain)), vec![1.0; 100]);
        let none = DropoutConfig::new(0.0).init();
        assert_eq!(values(dropout(&none, ones(100))), vec![1.0; 100]);
    }
}
