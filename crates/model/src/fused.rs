//! Fused CPU kernels for the operations whose autodiff burn would otherwise build from many
//! small ones.
//!
//! burn's autodiff has no softmax of its own: it records `max`, `sub`, `exp`, `sum`, `div`
//! (and replays `exp`, scalar, in the backward pass), about fifteen sweeps over the attention
//! scores, the largest tensors of a training step (SLAM-T's 400 x 400 per head). Here softmax
//! is one operation on the Flex backend: the forward one sweep per row with a vectorised
//! [`exp`], the backward one per row, `dx = y * (dy - sum(dy * y))`, with `y` kept from the
//! forward.
//!
//! The operations go through burn's backend-extension mechanism ([`FusedBackend`], for Flex and
//! autodiff over Flex). On any other device (a CUDA build) [`softmax_last`] is burn's own
//! softmax, so the model runs everywhere; only the CPU path is fused.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{unary, Backward, Ops, OpsKind};
use burn::backend::ops::ActivationOps;
use burn::backend::tensor::FloatTensor;
use burn::backend::{backend_extension, Autodiff, Backend, Dispatch, DispatchDevice, Flex};
use burn::tensor::{activation, Bool, Bytes, DType, Tensor, TensorData};
use burn_flex::{FlexTensor, Layout};
use multiversion::multiversion;
use rayon::prelude::*;

/// Rows of a softmax handed to one rayon task.
const ROWS_PER_TASK: usize = 64;

/// Operations the model runs fused on the CPU backend.
#[backend_extension(Flex, Autodiff)]
pub trait FusedBackend: Backend {
    /// Softmax over the last dimension.
    fn fused_softmax_last(x: FloatTensor<Self>) -> FloatTensor<Self>;
}

impl FusedBackend for Flex {
    fn fused_softmax_last(x: FloatTensor<Self>) -> FloatTensor<Self> {
        if x.dtype() != DType::F32 {
            let rank = x.layout().shape().num_dims();
            return <Flex as ActivationOps<Flex>>::softmax(x, rank - 1);
        }
        map_rows(&[&x], |o, [x]| softmax_row(x, o))
    }
}

/// A new contiguous f32 tensor shaped like `inputs[0]` (all of one shape), filled row by row
/// (rows along the last dimension, in parallel chunks): `f(out_row, [input rows])`.
fn map_rows<const N: usize>(
    inputs: &[&FlexTensor; N],
    f: impl Fn(&mut [f32], [&[f32]; N]) + Sync,
) -> FlexTensor {
    let shape = inputs[0].layout().shape().clone();
    let row = shape.last().copied().unwrap_or(1).max(1);
    let contiguous = inputs.map(|t| t.to_contiguous());
    let data = contiguous.each_ref().map(|t| t.storage::<f32>());
    let mut out = vec![0f32; data[0].len()];
    out.par_chunks_mut(ROWS_PER_TASK * row)
        .enumerate()
        .for_each(|(chunk, o)| {
            let start = chunk * ROWS_PER_TASK * row;
            for (r, o) in o.chunks_exact_mut(row).enumerate() {
                let at = start + r * row;
                f(o, data.map(|d| &d[at..at + row]));
            }
        });
    FlexTensor::new(
        Bytes::from_elems(out),
        Layout::contiguous(shape),
        DType::F32,
    )
}

/// One row: `o = exp(x - max) / sum`, with [`exp`] (Flex's softmax calls the scalar libm
/// `expf` per element, the largest single cost of a training step before this). Compiled
/// twice, for the baseline x86-64 (4 lanes) and for AVX2 (8 lanes), chosen at run time; Rust
/// never fuses a multiply and an add, so both give the same bits.
#[multiversion(targets("x86_64+avx2+fma"))]
fn softmax_row(x: &[f32], o: &mut [f32]) {
    let mut lanes = [f32::NEG_INFINITY; 8];
    let chunks = x.chunks_exact(8);
    let mut max = chunks
        .remainder()
        .iter()
        .fold(f32::NEG_INFINITY, |m, &v| m.max(v));
    for c in chunks {
        for i in 0..8 {
            lanes[i] = lanes[i].max(c[i]);
        }
    }
    max = lanes.iter().fold(max, |m, &v| m.max(v));
    for (o, &x) in o.iter_mut().zip(x) {
        *o = exp(x - max);
    }
    let inv = 1.0 / sum(o);
    for o in o.iter_mut() {
        *o *= inv;
    }
}

/// `e^x` for f32 in a form the compiler vectorises (Cephes' `expf`: `x = n ln 2 + r`, a
/// degree-7 polynomial for `e^r`, `2^n` by building the exponent bits), within 2 ulp of libm
/// over the normal range; 0 below -87 (where `e^x` leaves the normal range: masked scores).
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    // 1.5 * 2^23: adding it rounds to an integer held in the low mantissa bits.
    const ROUND: f32 = 12_582_912.0;
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    let xc = x.clamp(-87.0, 88.0);
    let t = xc * LOG2E + ROUND;
    let n = t - ROUND;
    let bits = t.to_bits().wrapping_sub(ROUND.to_bits()) as i32;
    let r = xc - n * LN2_HI - n * LN2_LO;
    let p = ((((1.987_569_1e-4 * r + 1.398_2e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r
        + 0.166_666_65)
        * r
        + 0.5;
    let y = p * r * r + r + 1.0;
    let scaled = y * f32::from_bits(((bits + 127) << 23) as u32);
    if x < -87.0 {
        0.0
    } else {
        scaled
    }
}

/// `sum(a)` with eight partial sums (so that it vectorises).
pub(crate) fn sum(a: &[f32]) -> f32 {
    sum_of(a, a, |x, _| x)
}

/// The backward step of [`FusedBackend::fused_softmax_last`]; its state is the output `y`.
#[derive(Debug)]
struct SoftmaxLast;

impl Backward<Flex, 1> for SoftmaxLast {
    type State = FlexTensor;

    fn backward(self, ops: Ops<Self::State, 1>, grads: &mut Gradients, _: &mut Checkpointer) {
        let y = ops.state;
        unary::<Flex, _>(ops.parents, ops.node, grads, |dy| softmax_backward(&y, &dy));
    }
}

impl<C: CheckpointStrategy> FusedBackend for Autodiff<Flex, C> {
    fn fused_softmax_last(x: FloatTensor<Self>) -> FloatTensor<Self> {
        let input = x.primitive().clone();
        match SoftmaxLast
            .prepare::<C>([x.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => {
                let y = Flex::fused_softmax_last(input);
                prep.finish(y.clone(), y)
            }
            OpsKind::UnTracked(prep) => prep.finish(Flex::fused_softmax_last(input)),
        }
    }
}

/// `dx = y * (dy - sum_last(dy * y))` row by row, for f32 (other types go through Flex ops).
fn softmax_backward(y: &FlexTensor, dy: &FlexTensor) -> FlexTensor {
    if y.dtype() != DType::F32 || dy.dtype() != DType::F32 {
        use burn::backend::ops::FloatTensorOps;
        let last = y.layout().shape().num_dims() - 1;
        let dyy = Flex::float_mul(dy.clone(), y.clone());
        let sum = Flex::float_sum_dim(dyy.clone(), last);
        return Flex::float_sub(dyy, Flex::float_mul(y.clone(), sum));
    }
    map_rows(&[y, dy], |o, [y, dy]| {
        let dot = dot(y, dy);
        for ((o, &y), &dy) in o.iter_mut().zip(y).zip(dy) {
            *o = y * (dy - dot);
        }
    })
}

/// `sum(a * b)` with eight partial sums.
pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    sum_of(a, b, |x, y| x * y)
}

/// `sum(a * a)` with eight partial sums.
pub(crate) fn sum_of_squares(a: &[f32]) -> f32 {
    sum_of(a, a, |x, _| x * x)
}

/// `sum_i f(a_i, b_i)` over equal-length slices, with eight partial sums (so that it
/// vectorises; a plain float sum cannot be reordered by the compiler).
#[inline(always)]
fn sum_of(a: &[f32], b: &[f32], f: impl Fn(f32, f32) -> f32) -> f32 {
    let mut acc = [0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(&x, &y)| f(x, y))
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += f(x[i], y[i]);
        }
    }
    acc.iter().sum::<f32>() + tail
}

/// `t` contiguous (a clone where it already is), as the fused kernels read it; only f32
/// reaches them (their callers take burn's path for any other type).
pub(crate) fn contiguous_f32(t: &FlexTensor) -> FlexTensor {
    assert_eq!(t.dtype(), DType::F32, "fused kernels: f32 tensors only");
    t.to_contiguous()
}

/// A contiguous f32 tensor of `shape` holding `data`.
pub(crate) fn f32_tensor(data: Vec<f32>, shape: Vec<usize>) -> FlexTensor {
    FlexTensor::new(
        Bytes::from_elems(data),
        Layout::contiguous(burn::tensor::Shape::from(shape)),
        DType::F32,
    )
}

/// `t`'s shape.
pub(crate) fn dims(t: &FlexTensor) -> Vec<usize> {
    t.layout().shape().iter().copied().collect()
}

/// Whether `x` lives on Flex (with or without autodiff), where the fused kernels run.
pub(crate) fn on_flex<const D: usize>(x: &Tensor<D>) -> bool {
    matches!(
        x.device().without_autodiff().as_dispatch(),
        DispatchDevice::Flex(_)
    )
}

/// Softmax over the last dimension: fused on the CPU backend, burn's softmax elsewhere.
pub fn softmax_last<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    if on_flex(&x) {
        Tensor::from_dispatch(<Dispatch as FusedBackend>::fused_softmax_last(
            x.into_dispatch(),
        ))
    } else {
        activation::softmax(x, D - 1)
    }
}

/// Attention without autodiff on the CPU (stepping agents, never training): per (batch, head)
/// one task computes `scores = q k^T`, fills the masked keys' scores with `fill`, takes the
/// softmax of each row and multiplies by `v`, in a buffer of one head's scores that stays in
/// cache. burn's path materialises every head's scores at once (20 MB for SLAM-T's 400 x 400
/// per head at 8 agents) and sweeps them four times. The arithmetic is the same: the same
/// `gemm` kernels, the same [`softmax_row`].
///
/// `q` `[batch, heads, queries, d_k]` (already scaled), `k` and `v` `[batch, heads, len, d_k]`,
/// `key_pad` `[batch, len]` (true = masked). Returns the context `[batch, queries, heads * d_k]`,
/// or `None` where this path does not apply (an autodiff or non-Flex device, or a tensor that
/// is not f32), for the caller to take burn's.
pub fn attention_inference(
    q: &Tensor<4>,
    k: &Tensor<4>,
    v: &Tensor<4>,
    key_pad: Option<&Tensor<2, Bool>>,
    fill: f32,
) -> Option<Tensor<3>> {
    if !on_flex(q) || q.device().is_autodiff() {
        return None;
    }
    let [b, heads, nq, dk] = q.dims();
    let [_, _, len, _] = k.dims();
    let f32s = |t: &Tensor<4>| t.clone().into_data().try_into_vec::<f32>().ok();
    let (qd, kd, vd) = (f32s(q)?, f32s(k)?, f32s(v)?);
    let pad = match key_pad {
        Some(p) => p.clone().into_data().try_into_vec::<bool>().ok()?,
        None => vec![false; b * len],
    };
    let heads_out: Vec<Vec<f32>> = (0..b * heads)
        .into_par_iter()
        .map(|bh| {
            let (qh, kh, vh) = (
                &qd[bh * nq * dk..(bh + 1) * nq * dk],
                &kd[bh * len * dk..(bh + 1) * len * dk],
                &vd[bh * len * dk..(bh + 1) * len * dk],
            );
            let masked = &pad[(bh / heads) * len..(bh / heads + 1) * len];
            let mut scores = vec![0f32; nq * len];
            matmul_into((nq, len, dk), qh, (dk, 1), kh, (1, dk), &mut scores, false);
            let mut row = vec![0f32; len];
            for s in scores.chunks_exact_mut(len) {
                for (x, &m) in s.iter_mut().zip(masked) {
                    if m {
                        *x = fill;
                    }
                }
                row.copy_from_slice(s);
                softmax_row(&row, s);
            }
            let mut out = vec![0f32; nq * dk];
            matmul_into(
                (nq, dk, len),
                &scores,
                (len, 1),
                vh,
                (dk, 1),
                &mut out,
                false,
            );
            out
        })
        .collect();
    let hidden = heads * dk;
    let mut context = vec![0f32; b * nq * hidden];
    for (bh, out) in heads_out.iter().enumerate() {
        let (batch, head) = (bh / heads, bh % heads);
        for (i, o) in out.chunks_exact(dk).enumerate() {
            let at = (batch * nq + i) * hidden + head * dk;
            context[at..at + dk].copy_from_slice(o);
        }
    }
    Some(Tensor::from_data(
        TensorData::new(context, [b, nq, hidden]),
        &q.device(),
    ))
}

/// `dst = lhs * rhs`, or `dst += lhs * rhs` with `accumulate`, for `(m, n, k)`: `m x k` by
/// `k x n` matrices given by their (row, column) strides, into a row-major `m x n` `dst`, with
/// the `gemm` crate (burn's own matmul kernel) on the calling thread. Empty products leave `dst` as it is (or zero it).
pub(crate) fn matmul_into(
    (m, n, k): (usize, usize, usize),
    lhs: &[f32],
    (lhs_rs, lhs_cs): (usize, usize),
    rhs: &[f32],
    (rhs_rs, rhs_cs): (usize, usize),
    dst: &mut [f32],
    accumulate: bool,
) {
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    let last = |rs: usize, cs: usize, rows: usize, cols: usize| (rows - 1) * rs + (cols - 1) * cs;
    assert!(
        dst.len() >= m * n
            && lhs.len() > last(lhs_rs, lhs_cs, m, k)
            && rhs.len() > last(rhs_rs, rhs_cs, k, n),
        "matmul: slices too short for their strides"
    );
    // SAFETY: the assertion above keeps every element that gemm reads (`lhs`: rows `< m`,
    // columns `< k`; `rhs`: rows `< k`, columns `< n`) and writes (`dst`: `m x n` row-major)
    // inside its slice; `dst` is borrowed mutably, so it aliases neither input.
    #[allow(unsafe_code)]
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            lhs.as_ptr(),
            lhs_cs as isize,
            lhs_rs as isize,
            rhs.as_ptr(),
            rhs_cs as isize,
            rhs_rs as isize,
            if accumulate { 1.0 } else { 0.0 },
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Distribution, TensorData};

    fn values<const D: usize>(x: Tensor<D>) -> Vec<f32> {
        crate::tensor_to_vec(x).expect("f32")
    }

    fn assert_close(what: &str, a: &[f32], b: &[f32]) {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() <= 1e-6, "{what}[{i}]: {x} vs {y}");
        }
    }

    #[test]
    fn fused_softmax_equals_burns_forward_and_backward() {
        // Rows of 13 (not a multiple of 8, for the dot product's tail) and some masked scores.
        for device in [crate::backend::cpu(), crate::backend::train_device()] {
            let mut x = Tensor::<3>::random([3, 70, 13], Distribution::Normal(0.0, 3.0), &device);
            x = x.clone().mask_fill(x.clone().greater_elem(4.0), -1.0e4);
            let weight = Tensor::<3>::random([3, 70, 13], Distribution::Default, &device);
            let ours = softmax_last(x.clone());
            let theirs = activation::softmax(x.clone(), 2);
            assert_close("forward", &values(ours.clone()), &values(theirs.clone()));
            if !device.is_autodiff() {
                continue;
            }
            let grad = |y: Tensor<3>, x: &Tensor<3>| {
                let grads = (y * weight.clone()).sum().backward();
                values(x.grad(&grads).expect("x has a gradient"))
            };
            let x_ours = x.clone().detach().require_grad();
            let x_theirs = x.detach().require_grad();
            let g_ours = grad(softmax_last(x_ours.clone()), &x_ours);
            let g_theirs = grad(activation::softmax(x_theirs.clone(), 2), &x_theirs);
            assert!(g_ours.iter().any(|&g| g.abs() > 1e-3), "a real gradient");
            assert_close("backward", &g_ours, &g_theirs);
        }
    }

    #[test]
    fn inference_attention_equals_burns_ops_and_keeps_to_inference() {
        // Lengths that are not multiples of the kernels' tiles, some keys masked in each row.
        let device = crate::backend::cpu();
        let (b, heads, nq, len, dk) = (3, 2, 9, 13, 4);
        let q = Tensor::<4>::random([b, heads, nq, dk], Distribution::Normal(0.0, 1.0), &device);
        let k = Tensor::<4>::random([b, heads, len, dk], Distribution::Normal(0.0, 1.0), &device);
        let v = Tensor::<4>::random([b, heads, len, dk], Distribution::Normal(0.0, 1.0), &device);
        let pad = Tensor::<2>::random([b, len], Distribution::Default, &device).greater_elem(0.7);
        let fill = -1.0e4;
        let ours = attention_inference(&q, &k, &v, Some(&pad), fill).expect("the CPU path");
        let scores = q
            .clone()
            .matmul(k.clone().transpose())
            .mask_fill(pad.clone().reshape([b, 1, 1, len]), fill);
        let theirs = softmax_last(scores)
            .matmul(v.clone())
            .swap_dims(1, 2)
            .reshape([b, nq, heads * dk]);
        assert_close("context", &values(ours), &values(theirs));
        let unmasked = attention_inference(&q, &k, &v, None, fill).expect("the CPU path");
        let plain = softmax_last(q.clone().matmul(k.clone().transpose()))
            .matmul(v.clone())
            .swap_dims(1, 2)
            .reshape([b, nq, heads * dk]);
        assert_close("unmasked", &values(unmasked), &values(plain));
        // Never under autodiff: training takes burn's ops, whose gradients it needs.
        let train = crate::backend::train_device();
        let on = |t: &Tensor<4>| Tensor::<4>::from_data(t.to_data(), &train);
        assert!(attention_inference(&on(&q), &on(&k), &on(&v), None, fill).is_none());
    }

    #[test]
    fn exp_is_within_two_ulp_of_libm() {
        let mut worst = 0f32;
        let mut x = -87.0f32;
        while x < 88.0 {
            let (ours, libm) = (exp(x), x.exp());
            worst = worst.max((ours - libm).abs() / libm);
            x += 0.000_97;
        }
        assert!(worst < 2.5e-7, "relative error {worst}");
        assert_eq!(exp(-1.0e4), 0.0);
        assert_eq!(exp(-87.5), 0.0);
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn rows_sum_to_one_and_order_is_kept() {
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![1.0f32, 2.0, 3.0, -1.0e4, 0.0, 0.0], [2, 3]),
            &crate::backend::cpu(),
        );
        let y = values(softmax_last(x));
        assert!((y[..3].iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(y[0] < y[1] && y[1] < y[2]);
        assert_eq!(y[3], 0.0);
        assert!((y[4] - 0.5).abs() < 1e-6 && (y[5] - 0.5).abs() < 1e-6);
    }
}
