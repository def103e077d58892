//! Convolution, bias and ReLU in one operation on the CPU backend: im2col and `gemm`, forward
//! and backward, for the small CNN backbones ([`crate::SmallCnn`]) that every frame goes
//! through and that `sasra pretrain` trains.
//!
//! burn's Flex backend picks among several convolution paths by shape, converts to NHWC and
//! back, and records the ReLU and the bias as separate operations; its weight gradient goes
//! through a transposed layout and its input gradient through a transposed convolution. Here a
//! sample's output is one matrix product, `y_n = relu(W col(x_n) + b)`, with `W` the
//! `[out, in k k]` weight and `col(x_n)` its `[in k k, out_h out_w]` patch matrix, written
//! straight into the NCHW output; the backward pass is two more products per sample,
//! `dW += g_n col(x_n)^T` and `col(dx_n) = W^T g_n` (with `g = dy` where `y > 0`), the second
//! folded back into `dx_n`.
//!
//! Samples run in parallel; the weight and bias gradients are summed over fixed chunks of
//! [`SAMPLES_PER_TASK`] samples and then over the chunks in order, so the bits do not depend on
//! the number of threads. On any other device (a CUDA build) [`conv2d_relu`] is burn's
//! convolution followed by burn's ReLU.

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::CheckpointStrategy;
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::tensor::FloatTensor;
use burn::backend::{backend_extension, Autodiff, Backend, Dispatch, Flex};
use burn::nn::conv::Conv2d;
use burn::nn::PaddingConfig2d;
use burn::tensor::{activation, DType, Tensor};
use burn_flex::FlexTensor;
use rayon::prelude::*;

use crate::fused::{contiguous_f32, dims, f32_tensor, matmul_into, on_flex, sum};

/// Samples whose gradients one rayon task sums before the chunks are summed in order.
pub const SAMPLES_PER_TASK: usize = 4;

/// Convolution with bias, then ReLU, on the CPU backend.
#[backend_extension(Flex, Autodiff)]
pub trait ConvBackend: Backend {
    /// `relu(conv2d(x, weight, stride, padding) + bias)` for `x` `[n, c, h, w]`, `weight`
    /// `[o, c, k, k]` and `bias` `[o]`: `[n, o, out_h, out_w]`.
    fn conv2d_relu(
        x: FloatTensor<Self>,
        weight: FloatTensor<Self>,
        bias: FloatTensor<Self>,
        stride: usize,
        padding: usize,
    ) -> FloatTensor<Self>;
}

/// The sizes of one convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Geometry {
    samples: usize,
    channels: usize,
    height: usize,
    width: usize,
    out_channels: usize,
    kernel: usize,
    stride: usize,
    padding: usize,
    out_height: usize,
    out_width: usize,
}

impl Geometry {
    fn new(x: &[usize], w: &[usize], stride: usize, padding: usize) -> Self {
        assert!(
            x.len() == 4 && w.len() == 4 && x[1] == w[1] && w[2] == w[3] && stride > 0,
            "conv2d_relu: x {x:?} and weight {w:?} are not [n, c, h, w] and [o, c, k, k]"
        );
        let out = |side: usize| (side + 2 * padding).saturating_sub(w[2]) / stride + 1;
        Self {
            samples: x[0],
            channels: x[1],
            height: x[2],
            width: x[3],
            out_channels: w[0],
            kernel: w[2],
            stride,
            padding,
            out_height: out(x[2]),
            out_width: out(x[3]),
        }
    }

    /// Rows of the patch matrix: `c k k`.
    fn patch(&self) -> usize {
        self.channels * self.kernel * self.kernel
    }

    /// Output pixels per channel.
    fn pixels(&self) -> usize {
        self.out_height * self.out_width
    }

    fn input_len(&self) -> usize {
        self.channels * self.height * self.width
    }

    fn output_len(&self) -> usize {
        self.out_channels * self.pixels()
    }

    /// The input row of output row `out` at kernel offset `k` (`None` in the padding).
    #[inline]
    fn source(&self, out: usize, k: usize, side: usize) -> Option<usize> {
        (out * self.stride + k)
            .checked_sub(self.padding)
            .filter(|&i| i < side)
    }

    /// The output columns `lo..hi` whose input column at kernel offset `kx` is inside the
    /// image, and the input column of `lo`.
    #[inline]
    fn columns(&self, kx: usize) -> (usize, usize, usize) {
        let (s, p) = (self.stride, self.padding);
        let lo = p.saturating_sub(kx).div_ceil(s);
        let hi = (self.width + p)
            .saturating_sub(kx)
            .div_ceil(s)
            .min(self.out_width);
        if lo >= hi {
            return (0, 0, 0);
        }
        (lo, hi, lo * s + kx - p)
    }

    /// Columns of one phase of an input row: `ceil(w / s)`.
    fn phase_width(&self) -> usize {
        self.width.div_ceil(self.stride)
    }

    /// Length of a sample's input split into phases (see [`Geometry::phased`]).
    fn phased_len(&self) -> usize {
        self.channels * self.height * self.stride * self.phase_width()
    }

    /// A sample's input with each row split into its `s` phases (`row[q + s j]` goes to phase
    /// `q`, column `j`; `[c][y][q][j]`), so that every kernel offset reads a contiguous run:
    /// `x` itself at stride 1, else written into `buf`.
    fn phased<'a>(&self, x: &'a [f32], buf: &'a mut [f32]) -> &'a [f32] {
        let (s, pw) = (self.stride, self.phase_width());
        if s == 1 {
            return x;
        }
        for (row, out) in x.chunks_exact(self.width).zip(buf.chunks_exact_mut(s * pw)) {
            if s == 2 {
                let (even, odd) = out.split_at_mut(pw);
                for ((pair, e), o) in row.chunks_exact(2).zip(even.iter_mut()).zip(odd.iter_mut()) {
                    *e = pair[0];
                    *o = pair[1];
                }
                if row.len() % 2 == 1 {
                    even[pw - 1] = row[row.len() - 1];
                }
                continue;
            }
            for (q, phase) in out.chunks_exact_mut(pw).enumerate() {
                for (o, &v) in phase.iter_mut().zip(row[q..].iter().step_by(s)) {
                    *o = v;
                }
            }
        }
        buf
    }

    /// The contiguous run of a phased input (see [`Geometry::phased`]) that kernel offset
    /// `kx` reads for output columns `lo..hi` of input row `iy` of channel `c`: where it starts.
    #[inline]
    fn run_start(&self, c: usize, iy: usize, first: usize) -> usize {
        let (s, pw) = (self.stride, self.phase_width());
        ((c * self.height + iy) * s + first % s) * pw + first / s
    }

    /// `col[(c k + ky) k + kx][oy out_w + ox] = x[c][oy s + ky - p][ox s + kx - p]` (0 in the
    /// padding) for one sample, reading the phased input (`buf`: [`Geometry::phased_len`]).
    fn im2col(&self, x: &[f32], col: &mut [f32], buf: &mut [f32]) {
        let (k, p) = (self.kernel, self.pixels());
        let x = self.phased(x, buf);
        for c in 0..self.channels {
            for ky in 0..k {
                for kx in 0..k {
                    let row = &mut col[((c * k + ky) * k + kx) * p..][..p];
                    let (lo, hi, first) = self.columns(kx);
                    for (oy, out) in row.chunks_exact_mut(self.out_width).enumerate() {
                        let Some(iy) = self.source(oy, ky, self.height) else {
                            out.fill(0.0);
                            continue;
                        };
                        let start = self.run_start(c, iy, first);
                        zero_short(&mut out[..lo]);
                        copy_run(&mut out[lo..hi], &x[start..start + hi - lo]);
                        zero_short(&mut out[hi..]);
                    }
                }
            }
        }
    }

    /// The adjoint of [`Geometry::im2col`]: adds each patch-matrix entry back onto the input
    /// pixel it was read from, into `dx` (zero on entry), through the phased `buf`.
    fn col2im(&self, col: &[f32], dx: &mut [f32], buf: &mut [f32]) {
        let (k, p, s, pw) = (self.kernel, self.pixels(), self.stride, self.phase_width());
        let acc: &mut [f32] = if s == 1 { dx } else { buf };
        acc.fill(0.0);
        for c in 0..self.channels {
            for ky in 0..k {
                for kx in 0..k {
                    let row = &col[((c * k + ky) * k + kx) * p..][..p];
                    let (lo, hi, first) = self.columns(kx);
                    for (oy, out) in row.chunks_exact(self.out_width).enumerate() {
                        let Some(iy) = self.source(oy, ky, self.height) else {
                            continue;
                        };
                        let start = self.run_start(c, iy, first);
                        for (d, &g) in acc[start..start + hi - lo].iter_mut().zip(&out[lo..hi]) {
                            *d += g;
                        }
                    }
                }
            }
        }
        if s > 1 {
            for (row, phased) in dx
                .chunks_exact_mut(self.width)
                .zip(buf.chunks_exact(s * pw))
            {
                if s == 2 {
                    // The inverse of `phased`'s split, two pixels at a time.
                    let (even, odd) = phased.split_at(pw);
                    for ((pair, &e), &o) in row.chunks_exact_mut(2).zip(even).zip(odd) {
                        pair[0] = e;
                        pair[1] = o;
                    }
                    if row.len() % 2 == 1 {
                        row[row.len() - 1] = even[pw - 1];
                    }
                    continue;
                }
                for (q, phase) in phased.chunks_exact(pw).enumerate() {
                    for (d, &v) in row[q..].iter_mut().step_by(s).zip(phase) {
                        *d = v;
                    }
                }
            }
        }
    }
}

/// `dst = src` for the short runs of im2col (a row of a small image, often 7 to 56 values):
/// eight at a time and the tail as one overlapping block of eight, inline, rather than a call
/// to `memcpy` per run.
#[inline(always)]
fn copy_run(dst: &mut [f32], src: &[f32]) {
    let n = dst.len();
    debug_assert_eq!(n, src.len());
    if n < 8 {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = *s;
        }
        return;
    }
    for (d, s) in dst.chunks_exact_mut(8).zip(src.chunks_exact(8)) {
        let s: &[f32; 8] = s.try_into().expect("a block of eight");
        d.copy_from_slice(s);
    }
    if !n.is_multiple_of(8) {
        let d: &mut [f32; 8] = (&mut dst[n - 8..]).try_into().expect("a block of eight");
        let s: &[f32; 8] = src[n - 8..].try_into().expect("a block of eight");
        *d = *s;
    }
}

/// Zeroes the few padding columns at a row's ends (at most the padding's width).
#[inline(always)]
fn zero_short(dst: &mut [f32]) {
    for d in dst {
        *d = 0.0;
    }
}

/// The forward pass on contiguous f32 data.
fn forward(g: &Geometry, x: &[f32], w: &[f32], b: &[f32]) -> Vec<f32> {
    let (patch, pixels) = (g.patch(), g.pixels());
    let mut y = vec![0f32; g.samples * g.output_len()];
    if y.is_empty() {
        return y;
    }
    y.par_chunks_mut(g.output_len())
        .zip(x.par_chunks(g.input_len()))
        .for_each_init(
            || (vec![0f32; patch * pixels], vec![0f32; g.phased_len()]),
            |(col, buf), (y, x)| {
                g.im2col(x, col, buf);
                matmul_into(
                    (g.out_channels, pixels, patch),
                    w,
                    (patch, 1),
                    col,
                    (pixels, 1),
                    y,
                    false,
                );
                for (row, &bias) in y.chunks_exact_mut(pixels).zip(b) {
                    for v in row {
                        *v = (*v + bias).max(0.0);
                    }
                }
            },
        );
    y
}

/// The gradients of [`forward`] given its output `y` and the output's gradient `dy`: `dx`
/// (where asked for), `dw` and `db`.
fn backward(
    g: &Geometry,
    x: &[f32],
    w: &[f32],
    y: &[f32],
    dy: &[f32],
    need_dx: bool,
) -> (Option<Vec<f32>>, Vec<f32>, Vec<f32>) {
    let (patch, pixels, out_c) = (g.patch(), g.pixels(), g.out_channels);
    let (in_len, out_len) = (g.input_len(), g.output_len());
    let mut dx = vec![0f32; if need_dx { g.samples * in_len } else { 0 }];
    let tasks = g.samples.div_ceil(SAMPLES_PER_TASK);
    let dx_parts: Vec<Option<&mut [f32]>> = if need_dx && in_len > 0 {
        dx.chunks_mut(SAMPLES_PER_TASK * in_len).map(Some).collect()
    } else {
        (0..tasks).map(|_| None).collect()
    };
    let partials: Vec<(Vec<f32>, Vec<f32>)> = dx_parts
        .into_par_iter()
        .enumerate()
        .map(|(task, mut dx_part)| {
            let mut dw = vec![0f32; out_c * patch];
            let mut db = vec![0f32; out_c];
            let mut col = vec![0f32; patch * pixels];
            let mut grad = vec![0f32; out_len];
            let mut buf = vec![0f32; g.phased_len()];
            let first = task * SAMPLES_PER_TASK;
            for n in first..(first + SAMPLES_PER_TASK).min(g.samples) {
                let (yn, dyn_) = (&y[n * out_len..][..out_len], &dy[n * out_len..][..out_len]);
                for (((gr, yr), dr), db) in grad
                    .chunks_exact_mut(pixels)
                    .zip(yn.chunks_exact(pixels))
                    .zip(dyn_.chunks_exact(pixels))
                    .zip(db.iter_mut())
                {
                    for ((gr, &y), &d) in gr.iter_mut().zip(yr).zip(dr) {
                        *gr = if y > 0.0 { d } else { 0.0 };
                    }
                    *db += sum(gr);
                }
                g.im2col(&x[n * in_len..][..in_len], &mut col, &mut buf);
                // dw[o][r] += sum_p grad[o][p] col[r][p]
                matmul_into(
                    (out_c, patch, pixels),
                    &grad,
                    (pixels, 1),
                    &col,
                    (1, pixels),
                    &mut dw,
                    true,
                );
                if let Some(dx) = dx_part.as_deref_mut() {
                    // col(dx)[r][p] = sum_o w[o][r] grad[o][p]
                    matmul_into(
                        (patch, pixels, out_c),
                        w,
                        (1, patch),
                        &grad,
                        (pixels, 1),
                        &mut col,
                        false,
                    );
                    g.col2im(&col, &mut dx[(n - first) * in_len..][..in_len], &mut buf);
                }
            }
            (dw, db)
        })
        .collect();
    let mut dw = vec![0f32; out_c * patch];
    let mut db = vec![0f32; out_c];
    for (pw, pb) in &partials {
        dw.iter_mut().zip(pw).for_each(|(a, b)| *a += b);
        db.iter_mut().zip(pb).for_each(|(a, b)| *a += b);
    }
    (need_dx.then_some(dx), dw, db)
}

/// The forward pass on contiguous f32 tensors (see [`contiguous_f32`]), and its geometry.
fn forward_tensor(
    x: &FlexTensor,
    w: &FlexTensor,
    b: &FlexTensor,
    stride: usize,
    padding: usize,
) -> (FlexTensor, Geometry) {
    let g = Geometry::new(&dims(x), &dims(w), stride, padding);
    let y = forward(&g, x.storage(), w.storage(), b.storage());
    let shape = vec![g.samples, g.out_channels, g.out_height, g.out_width];
    (f32_tensor(y, shape), g)
}

impl ConvBackend for Flex {
    fn conv2d_relu(
        x: FloatTensor<Self>,
        weight: FloatTensor<Self>,
        bias: FloatTensor<Self>,
        stride: usize,
        padding: usize,
    ) -> FloatTensor<Self> {
        forward_tensor(
            &contiguous_f32(&x),
            &contiguous_f32(&weight),
            &contiguous_f32(&bias),
            stride,
            padding,
        )
        .0
    }
}

/// The backward step of [`ConvBackend::conv2d_relu`]; its state is `x`, the weight, the
/// output and the forward pass's geometry.
#[derive(Debug)]
struct Conv2dRelu;

impl Backward<Flex, 3> for Conv2dRelu {
    type State = (FlexTensor, FlexTensor, FlexTensor, Geometry);

    fn backward(self, ops: Ops<Self::State, 3>, grads: &mut Gradients, _: &mut Checkpointer) {
        let [node_x, node_w, node_b] = ops.parents;
        let dy = contiguous_f32(&grads.consume::<Flex>(&ops.node));
        let (x, w, y, g) = ops.state;
        let (dx, dw, db) = backward(
            &g,
            x.storage::<f32>(),
            w.storage::<f32>(),
            y.storage::<f32>(),
            dy.storage::<f32>(),
            node_x.is_some(),
        );
        if let (Some(node), Some(dx)) = (node_x, dx) {
            grads.register::<Flex>(node.id, f32_tensor(dx, dims(&x)));
        }
        if let Some(node) = node_w {
            grads.register::<Flex>(node.id, f32_tensor(dw, dims(&w)));
        }
        if let Some(node) = node_b {
            grads.register::<Flex>(node.id, f32_tensor(db, vec![g.out_channels]));
        }
    }
}

impl<C: CheckpointStrategy> ConvBackend for Autodiff<Flex, C> {
    fn conv2d_relu(
        x: FloatTensor<Self>,
        weight: FloatTensor<Self>,
        bias: FloatTensor<Self>,
        stride: usize,
        padding: usize,
    ) -> FloatTensor<Self> {
        let (xc, wc, bc) = (
            contiguous_f32(x.primitive()),
            contiguous_f32(weight.primitive()),
            contiguous_f32(bias.primitive()),
        );
        let (y, g) = forward_tensor(&xc, &wc, &bc, stride, padding);
        match Conv2dRelu
            .prepare::<C>([x.node(), weight.node(), bias.node()])
            .compute_bound()
            .stateful()
        {
            OpsKind::Tracked(prep) => prep.finish((xc, wc, y.clone(), g), y),
            OpsKind::UnTracked(prep) => prep.finish(y),
        }
    }
}

/// `relu(conv(x))`: fused on the CPU backend for f32 where `conv` has a bias, a square kernel,
/// one group, no dilation, equal strides and no or equal explicit padding on every side;
/// burn's convolution and ReLU otherwise.
pub fn conv2d_relu(conv: &Conv2d, x: Tensor<4>) -> Tensor<4> {
    let weight = conv.weight.val();
    let padding = match conv.padding {
        PaddingConfig2d::Valid => Some(0),
        PaddingConfig2d::Explicit(t, l, b, r) if t == l && t == b && t == r => Some(t),
        _ => None,
    };
    let [sy, sx] = conv.stride;
    let [ky, kx] = conv.kernel_size;
    let plain = conv.groups == 1 && conv.dilation == [1, 1] && sy == sx && ky == kx;
    let bias = conv.bias.as_ref().map(|b| b.val());
    match (bias, padding) {
        (Some(bias), Some(padding))
            if plain
                && on_flex(&x)
                && [x.dtype(), weight.dtype(), bias.dtype()] == [DType::F32; 3] =>
        {
            Tensor::from_dispatch(<Dispatch as ConvBackend>::conv2d_relu(
                x.into_dispatch(),
                weight.into_dispatch(),
                bias.into_dispatch(),
                sy,
                padding,
            ))
        }
        _ => activation::relu(conv.forward(x)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Module;
    use burn::nn::conv::Conv2dConfig;
    use burn::tensor::Distribution;

    use crate::testing::{assert_close, values};

    /// The fused operation against burn's convolution and ReLU, forward and every gradient,
    /// at shapes with odd sides, padding on some edges only and several chunks of samples.
    #[test]
    fn fused_conv_relu_equals_burns_forward_and_backward() {
        let device = crate::backend::train_device();
        for &(n, c, o, side, k, stride, pad) in &[
            (9, 3, 5, 13, 3, 2, 1),
            (5, 4, 6, 8, 3, 1, 1),
            (2, 2, 3, 7, 1, 1, 0),
            (3, 2, 4, 10, 3, 2, 0),
            (2, 2, 3, 5, 3, 3, 2),
            (2, 1, 2, 2, 3, 1, 2),
        ] {
            let conv = Conv2dConfig::new([c, o], [k, k])
                .with_stride([stride, stride])
                .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
                .init(&device);
            let x =
                Tensor::<4>::random([n, c, side, side], Distribution::Normal(0.0, 1.0), &device)
                    .require_grad();
            let ours = conv2d_relu(&conv, x.clone());
            let theirs = activation::relu(conv.forward(x.clone()));
            assert_eq!(
                ours.dims(),
                theirs.dims(),
                "shape at {side} k {k} s {stride}"
            );
            let weight = Tensor::<4>::random(theirs.dims(), Distribution::Default, &device);
            let (yo, yt) = (values(ours.clone()), values(theirs.clone()));
            assert!(
                yo.iter().any(|&v| v > 0.0) && yo.contains(&0.0),
                "both ReLU sides"
            );
            assert_close("forward", &yo, &yt, 1e-5);
            let go = (ours * weight.clone()).sum().backward();
            let gt = (theirs * weight).sum().backward();
            let grad_x = |g| values(x.grad(g).expect("x has a gradient"));
            let grad_w = |g| values(conv.weight.val().grad(g).expect("weight gradient"));
            let bias = conv.bias.as_ref().expect("bias").val();
            let grad_b = |g| values(bias.grad(g).expect("bias gradient"));
            assert_close("dx", &grad_x(&go), &grad_x(&gt), 1e-4);
            assert_close("dw", &grad_w(&go), &grad_w(&gt), 1e-4);
            assert_close("db", &grad_b(&go), &grad_b(&gt), 1e-4);
        }
    }

    /// Without autodiff (the frozen backbones) the same bits as under autodiff, and a frozen
    /// input (an image) gets no gradient while the weights still do.
    #[test]
    fn inference_matches_training_and_frozen_inputs_get_no_gradient() {
        let cpu = crate::backend::cpu();
        let train = crate::backend::train_device();
        let conv = Conv2dConfig::new([3, 4], [3, 3])
            .with_stride([2, 2])
            .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
            .init(&train);
        let x = Tensor::<4>::random([6, 3, 11, 11], Distribution::Default, &train);
        let trained = conv2d_relu(&conv, x.clone());
        let frozen = conv.clone().valid();
        let x_cpu = Tensor::<4>::from_data(x.to_data(), &cpu);
        assert_eq!(values(conv2d_relu(&frozen, x_cpu)), values(trained.clone()));
        let grads = trained.sum().backward();
        assert!(x.grad(&grads).is_none(), "the image is not a parameter");
        assert!(conv.weight.val().grad(&grads).is_some());
    }

    /// The weight and bias gradients are summed over fixed chunks of samples in order: the
    /// same bits on one thread as on three.
    #[test]
    fn gradients_do_not_depend_on_the_thread_count() {
        let device = crate::backend::train_device();
        let conv = Conv2dConfig::new([3, 5], [3, 3])
            .with_stride([2, 2])
            .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
            .init(&device);
        let x = Tensor::<4>::random([11, 3, 9, 9], Distribution::Normal(0.0, 1.0), &device);
        let grads_on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            pool.install(|| {
                let x = x.clone().require_grad();
                let g = conv2d_relu(&conv, x.clone()).sum().backward();
                let bias = conv.bias.as_ref().expect("bias").val();
                [
                    values(x.grad(&g).expect("dx")),
                    values(conv.weight.val().grad(&g).expect("dw")),
                    values(bias.grad(&g).expect("db")),
                ]
            })
        };
        assert_eq!(grads_on(1), grads_on(3));
    }
}
