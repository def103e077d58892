//! The residual add and the layer norm after it, `LN(x + r)`, in one operation on the CPU
//! backend, forward and backward.
//!
//! burn's autodiff has no layer norm of its own: `LayerNorm::forward` records a mean, a
//! subtraction, a square, another mean, an add, a square root, a division, a scale and a shift,
//! each a sweep over the activations and each with its own backward step, and the residual add
//! before it is one more of each. Every post-norm transformer layer does this two or three
//! times, over SLAM-T's 400 map tokens per frame. Here the forward pass is one sweep per row
//! (the sum, its statistics, the normalised row kept for the backward pass and the output) and
//! the backward pass one more:
//! `ds = rstd * (g - mean(g) - xhat * mean(g * xhat))` with `g = dy * gamma`, which is both
//! inputs' gradient, and `dgamma = sum(dy * xhat)`, `dbeta = sum(dy)` over the rows, summed over
//! fixed chunks of [`ROWS_PER_TASK`] rows and then over the chunks in order, so the bits do not
//! depend on the number of threads.
//!
//! On any other device, or for a layer norm without a bias, [`add_norm`] is burn's
//! `norm.forward(x + r)`.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::tensor::FloatTensor;
use burn::backend::{backend_extension, Autodiff, Backend, Dispatch, Flex};
use burn::nn::LayerNorm;
use burn::tensor::{DType, Tensor};
use burn_flex::FlexTensor;
use rayon::prelude::*;

use crate::blocks::LAYER_NORM_EPS;
use crate::fused::{contiguous_f32, dims, f32_tensor, on_flex, sum};

/// Rows one rayon task normalises (and whose parameter gradients it sums).
pub const ROWS_PER_TASK: usize = 64;

/// The residual add and layer norm, on the CPU backend.
#[backend_extension(Flex, Autodiff)]
pub trait NormBackend: Backend {
    /// `LN(x + r)` over the last dimension with scale `gamma` and shift `beta` (`[d]` each);
    /// `x` and `r` of one shape `[.., d]`.
    fn add_layer_norm(
        x: FloatTensor<Self>,
        r: FloatTensor<Self>,
        gamma: FloatTensor<Self>,
        beta: FloatTensor<Self>,
        epsilon: f64,
    ) -> FloatTensor<Self>;
}

fn new_tensor(data: Vec<f32>, like: &FlexTensor) -> FlexTensor {
    f32_tensor(data, dims(like))
}

/// The forward pass: the output, and (when `keep`; empty otherwise) the normalised rows and
/// each row's reciprocal standard deviation for the backward pass.
fn forward(
    x: &FlexTensor,
    r: &FlexTensor,
    gamma: &FlexTensor,
    beta: &FlexTensor,
    epsilon: f64,
    keep: bool,
) -> (FlexTensor, FlexTensor, Vec<f32>) {
    let (x, r) = (contiguous_f32(x), contiguous_f32(r));
    let (gamma, beta) = (contiguous_f32(gamma), contiguous_f32(beta));
    let (xs, rs) = (x.storage::<f32>(), r.storage::<f32>());
    let (g, b) = (gamma.storage::<f32>(), beta.storage::<f32>());
    let d = g.len().max(1);
    let rows = xs.len() / d;
    let eps = epsilon as f32;
    let mut y = vec![0f32; xs.len()];
    let mut xhat = vec![0f32; if keep { xs.len() } else { 0 }];
    let mut rstd = vec![0f32; if keep { rows } else { 0 }];
    let chunk = ROWS_PER_TASK * d;
    let row = |at: usize, y: &mut [f32], xhat: Option<&mut [f32]>| -> f32 {
        let (xr, rr) = (&xs[at..at + d], &rs[at..at + d]);
        for ((y, &a), &c) in y.iter_mut().zip(xr).zip(rr) {
            *y = a + c;
        }
        let mean = sum(y) / d as f32;
        for y in y.iter_mut() {
            *y -= mean;
        }
        let var = crate::fused::sum_of_squares(y) / d as f32;
        let inv = 1.0 / (var + eps).sqrt();
        match xhat {
            Some(xhat) => {
                for (((y, h), &g), &b) in y.iter_mut().zip(xhat.iter_mut()).zip(g).zip(b) {
                    *h = *y * inv;
                    *y = *h * g + b;
                }
            }
            None => {
                for ((y, &g), &b) in y.iter_mut().zip(g).zip(b) {
                    *y = *y * inv * g + b;
                }
            }
        }
        inv
    };
    if keep {
        y.par_chunks_mut(chunk)
            .zip(xhat.par_chunks_mut(chunk))
            .zip(rstd.par_chunks_mut(ROWS_PER_TASK))
            .enumerate()
            .for_each(|(c, ((y, h), s))| {
                for (i, ((y, h), s)) in y
                    .chunks_exact_mut(d)
                    .zip(h.chunks_exact_mut(d))
                    .zip(s.iter_mut())
                    .enumerate()
                {
                    *s = row(c * chunk + i * d, y, Some(h));
                }
            });
    } else {
        y.par_chunks_mut(chunk).enumerate().for_each(|(c, y)| {
            for (i, y) in y.chunks_exact_mut(d).enumerate() {
                row(c * chunk + i * d, y, None);
            }
        });
    }
    let xhat = if keep {
        new_tensor(xhat, &x)
    } else {
        f32_tensor(xhat, vec![0])
    };
    (new_tensor(y, &x), xhat, rstd)
}

impl NormBackend for Flex {
    fn add_layer_norm(
        x: FloatTensor<Self>,
        r: FloatTensor<Self>,
        gamma: FloatTensor<Self>,
        beta: FloatTensor<Self>,
        epsilon: f64,
    ) -> FloatTensor<Self> {
        forward(&x, &r, &gamma, &beta, epsilon, false).0
    }
}

/// The backward step of [`NormBackend::add_layer_norm`]; its state is the normalised rows, each
/// row's reciprocal standard deviation and `gamma`.
#[derive(Debug)]
struct AddLayerNorm;

impl Backward<Flex, 4> for AddLayerNorm {
    type State = (FlexTensor, Vec<f32>, FlexTensor);

    fn backward(self, ops: Ops<Self::State, 4>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node_x, node_r, node_g, node_b] = ops.parents;
        let dy = contiguous_f32(&grads.consume::<Flex>(&ops.node));
        let (xhat, rstd, gamma) = ops.state;
        let (ds, dgamma, dbeta) = backward(
            xhat.storage::<f32>(),
            &rstd,
            gamma.storage::<f32>(),
            dy.storage::<f32>(),
        );
        let ds = new_tensor(ds, &xhat);
        match (node_x, node_r) {
            (Some(a), Some(b)) => {
                grads.register::<Flex>(a.id, ds.clone());
                grads.register::<Flex>(b.id, ds);
            }
            (Some(node), None) | (None, Some(node)) => grads.register::<Flex>(node.id, ds),
            (None, None) => {}
        }
        if let Some(node) = node_g {
            grads.register::<Flex>(node.id, new_tensor(dgamma, &gamma));
        }
        if let Some(node) = node_b {
            grads.register::<Flex>(node.id, new_tensor(dbeta, &gamma));
        }
    }
}

/// `(ds, dgamma, dbeta)` from the normalised rows, the rows' reciprocal standard deviations,
/// `gamma` and `dy`.
fn backward(
    xhat: &[f32],
    rstd: &[f32],
    gamma: &[f32],
    dy: &[f32],
) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let d = gamma.len().max(1);
    let chunk = ROWS_PER_TASK * d;
    let mut ds = vec![0f32; dy.len()];
    let partials: Vec<(Vec<f32>, Vec<f32>)> = ds
        .par_chunks_mut(chunk)
        .enumerate()
        .map(|(c, ds)| {
            let (mut dg, mut db) = (vec![0f32; d], vec![0f32; d]);
            let mut g = vec![0f32; d];
            for (i, ds) in ds.chunks_exact_mut(d).enumerate() {
                let at = c * chunk + i * d;
                let (h, dy) = (&xhat[at..at + d], &dy[at..at + d]);
                for ((g, &dy), &w) in g.iter_mut().zip(dy).zip(gamma) {
                    *g = dy * w;
                }
                let m1 = sum(&g) / d as f32;
                let m2 = crate::fused::dot(&g, h) / d as f32;
                let inv = rstd[c * ROWS_PER_TASK + i];
                for ((ds, &g), &h) in ds.iter_mut().zip(&g).zip(h) {
                    *ds = inv * (g - m1 - h * m2);
                }
                for (((dg, db), &dy), &h) in dg.iter_mut().zip(db.iter_mut()).zip(dy).zip(h) {
                    *dg += dy * h;
                    *db += dy;
                }
            }
            (dg, db)
        })
        .collect();
    let (mut dgamma, mut dbeta) = (vec![0f32; d], vec![0f32; d]);
    for (dg, db) in partials {
        for (a, b) in dgamma.iter_mut().zip(dg) {
            *a += b;
        }
        for (a, b) in dbeta.iter_mut().zip(db) {
            *a += b;
        }
    }
    (ds, dgamma, dbeta)
}

impl<C: CheckpointStrategy> NormBackend for Autodiff<Flex, C> {
    fn add_layer_norm(
        x: FloatTensor<Self>,
        r: FloatTensor<Self>,
        gamma: FloatTensor<Self>,
        beta: FloatTensor<Self>,
        epsilon: f64,
    ) -> FloatTensor<Self> {
        let prep = AddLayerNorm
            .prepare::<C>([x.node(), r.node(), gamma.node(), beta.node()])
            .compute_bound()
            .stateful();
        let tracked = matches!(prep, OpsKind::Tracked(_));
        let (y, xhat, rstd) = forward(
            x.primitive(),
            r.primitive(),
            gamma.primitive(),
            beta.primitive(),
            epsilon,
            tracked,
        );
        match prep {
            OpsKind::Tracked(prep) => {
                prep.finish((xhat, rstd, contiguous_f32(gamma.primitive())), y)
            }
            OpsKind::UnTracked(prep) => prep.finish(y),
        }
    }
}

/// `norm.forward(x + r)` (a post-norm transformer's residual step): fused on the CPU backend
/// for f32 when `norm` has a shift and both inputs one shape, burn's ops otherwise. Every layer
/// norm of the model has eps [`LAYER_NORM_EPS`].
pub fn add_norm<const D: usize>(norm: &LayerNorm, x: Tensor<D>, r: Tensor<D>) -> Tensor<D> {
    let gamma = norm.gamma.val();
    let fused = on_flex(&x)
        && x.dims() == r.dims()
        && x.dims().last() == gamma.dims().first()
        && [x.dtype(), r.dtype(), gamma.dtype()] == [DType::F32; 3];
    match (&norm.beta, fused) {
        (Some(beta), true) if beta.val().dtype() == DType::F32 => {
            Tensor::from_dispatch(<Dispatch as NormBackend>::add_layer_norm(
                x.into_dispatch(),
                r.into_dispatch(),
                gamma.into_dispatch(),
                beta.val().into_dispatch(),
                LAYER_NORM_EPS,
            ))
        }
        _ => norm.forward(x + r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Module;
    use burn::tensor::{Distribution, TensorData};

    use crate::testing::{assert_close, values};

    /// The fused operation against burn's add and layer norm, forward and every gradient, with
    /// rows that fill several tasks and a part-filled last one.
    #[test]
    fn fused_add_norm_equals_burns_forward_and_backward() {
        let device = crate::backend::train_device();
        for &(rows, d) in &[(3usize, 8usize), (ROWS_PER_TASK * 2 + 5, 24), (70, 7)] {
            let norm = crate::blocks::layer_norm(d, &device);
            // Non-trivial scale and shift.
            let gamma = Tensor::<1>::random([d], Distribution::Uniform(0.5, 1.5), &device);
            let beta = Tensor::<1>::random([d], Distribution::Uniform(-0.5, 0.5), &device);
            let mut norm = norm;
            norm.gamma = burn::module::Param::from_tensor(gamma);
            norm.beta = Some(burn::module::Param::from_tensor(beta));
            let x = Tensor::<3>::random([1, rows, d], Distribution::Normal(0.3, 2.0), &device)
                .require_grad();
            let r = Tensor::<3>::random([1, rows, d], Distribution::Normal(0.0, 1.0), &device)
                .require_grad();
            // A weighted sum, so that every output's gradient differs.
            let w = Tensor::<3>::random([1, rows, d], Distribution::Normal(0.0, 1.0), &device);
            let ours = add_norm(&norm, x.clone(), r.clone());
            let theirs = norm.forward(x.clone() + r.clone());
            assert_close(
                "forward",
                &values(ours.clone()),
                &values(theirs.clone()),
                1e-5,
            );
            let g_ours = (ours * w.clone()).sum().backward();
            let g_theirs = (theirs * w).sum().backward();
            for (what, a, b) in [
                ("dx", x.grad(&g_ours), x.grad(&g_theirs)),
                ("dr", r.grad(&g_ours), r.grad(&g_theirs)),
            ] {
                assert_close(what, &values(a.unwrap()), &values(b.unwrap()), 1e-4);
            }
            let gamma = norm.gamma.val();
            let beta = norm.beta.as_ref().unwrap().val();
            for (what, a, b) in [
                ("dgamma", gamma.grad(&g_ours), gamma.grad(&g_theirs)),
                ("dbeta", beta.grad(&g_ours), beta.grad(&g_theirs)),
            ] {
                assert_close(what, &values(a.unwrap()), &values(b.unwrap()), 1e-4);
            }
        }
    }

    /// Without autodiff (stepping agents) the forward pass is the same numbers, and a frozen
    /// copy of the norm on the training device still gives its input gradients.
    #[test]
    fn inference_and_frozen_norms_take_the_fused_path_too() {
        let cpu = crate::backend::cpu();
        let norm = crate::blocks::layer_norm(16, &cpu);
        let x = Tensor::<2>::from_data(
            TensorData::new((0..64).map(|i| (i as f32 * 0.37).sin()).collect(), [4, 16]),
            &cpu,
        );
        let r = x.clone().mul_scalar(0.5);
        assert_close(
            "inference",
            &values(add_norm(&norm, x.clone(), r.clone())),
            &values(norm.forward(x.clone() + r.clone())),
            1e-5,
        );
        let device = crate::backend::train_device();
        let frozen = crate::blocks::layer_norm(16, &device).no_grad();
        let x = Tensor::<2>::from_data(x.into_data(), &device).require_grad();
        let grads = add_norm(
            &frozen,
            x.clone(),
            Tensor::from_data(r.into_data(), &device),
        )
        .powi_scalar(2)
        .sum()
        .backward();
        assert!(x.grad(&grads).is_some());
    }
}
