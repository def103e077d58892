//! The frozen visual backbones (SPEC section 7, "Backbones"): RGB `[3, S, S]` -> `[C_r, 7, 7]`,
//! depth `[1, S, S]` -> `[C_d, 4, 4]`. Never in the optimizer; their weights are random
//! (drawn from the seed) unless loaded from a safetensors file ([`Backbones::load`]).

use std::path::Path;

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{AdaptiveAvgPool2d, AdaptiveAvgPool2dConfig};
use burn::nn::PaddingConfig2d;
use burn::tensor::{Device, Tensor, TensorData};

use crate::config::{BackboneKind, DEPTH_GRID, RGB_GRID};
use crate::conv::conv2d_relu;
use crate::data::{FrameFeatures, StepObs};
use crate::resnet::{DepthResNet, ResNet};
use crate::{seeded, tensor_to_vec, ModelConfig, ModelError};

/// A small strided CNN: three 3x3 stride-2 convolutions (padding 1) with ReLU (each one fused
/// operation on the CPU, [`conv2d_relu`]), then adaptive average pooling to a `grid x grid`
/// map. `[batch, in, S, S]` -> `[batch, out, grid, grid]`.
#[derive(Module, Debug)]
pub struct SmallCnn {
    /// `in -> width`.
    pub conv1: Conv2d,
    /// `width -> 2 width`.
    pub conv2: Conv2d,
    /// `2 width -> out`.
    pub conv3: Conv2d,
    /// Adaptive average pool to the output grid.
    pub pool: AdaptiveAvgPool2d,
}

impl SmallCnn {
    /// Builds the CNN.
    pub fn new(
        in_channels: usize,
        width: usize,
        out_channels: usize,
        grid: usize,
        device: &Device,
    ) -> Self {
        let conv = |i, o| {
            Conv2dConfig::new([i, o], [3, 3])
                .with_stride([2, 2])
                .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                .init(device)
        };
        Self {
            conv1: conv(in_channels, width),
            conv2: conv(width, 2 * width),
            conv3: conv(2 * width, out_channels),
            pool: AdaptiveAvgPool2dConfig::new([grid, grid]).init(),
        }
    }

    /// `[batch, in, S, S]` -> `[batch, out, grid, grid]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let x = conv2d_relu(&self.conv1, x);
        let x = conv2d_relu(&self.conv2, x);
        let x = conv2d_relu(&self.conv3, x);
        self.pool.forward(x)
    }
}

/// Both frozen backbones. Parameter paths: `small_rgb.*` / `small_depth.*` (SmallCnn) or
/// `resnet_rgb.*` (torchvision ResNet-50 names below it: `conv1`, `bn1`, `layer1.0.conv1`, ...)
/// and `resnet_depth.*`.
#[derive(Module, Debug)]
pub struct Backbones {
    /// SmallCnn on RGB (3 -> 16 -> 32 -> C_r, pooled to 7 x 7).
    pub small_rgb: Option<SmallCnn>,
    /// SmallCnn on depth (1 -> 8 -> 16 -> C_d, pooled to 4 x 4).
    pub small_depth: Option<SmallCnn>,
    /// ResNet-50 on RGB (ImageNet-normalised input).
    pub resnet_rgb: Option<ResNet>,
    /// ResNet-50 on depth with a 1x1 compression to C_d.
    pub resnet_depth: Option<DepthResNet>,
    #[module(skip)]
    cfg: ModelConfig,
}

/// ImageNet channel means and standard deviations (torchvision's normalisation).
const IMAGENET_MEAN: [f32; 3] = [0.485, 0.456, 0.406];
const IMAGENET_STD: [f32; 3] = [0.229, 0.224, 0.225];

impl Backbones {
    /// Random (seeded) backbones for the config, in inference mode, without gradients.
    pub fn new(cfg: &ModelConfig, device: &Device, seed: u64) -> Result<Self, ModelError> {
        Ok(Self::trainable(cfg, device, seed)?.no_grad().valid())
    }

    /// The same random (seeded) backbones as [`Backbones::new`], with their parameters
    /// trainable: what `sasra pretrain` starts from.
    pub fn trainable(cfg: &ModelConfig, device: &Device, seed: u64) -> Result<Self, ModelError> {
        cfg.validate()?;
        let b = seeded(device, seed, || {
            let small = cfg.backbone == BackboneKind::SmallCnn;
            let resnet = cfg.backbone == BackboneKind::ResNet50;
            Self {
                small_rgb: small.then(|| SmallCnn::new(3, 16, cfg.rgb_channels, RGB_GRID, device)),
                small_depth: small
                    .then(|| SmallCnn::new(1, 8, cfg.depth_channels, DEPTH_GRID, device)),
                resnet_rgb: resnet.then(|| ResNet::resnet50(3, device)),
                resnet_depth: resnet.then(|| DepthResNet::new(cfg.depth_channels, device)),
                cfg: cfg.clone(),
            }
        });
        Ok(b)
    }

    /// The config the backbones were built for.
    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// Loads the backbones' weights from a safetensors file written by [`Backbones::save`]
    /// (or converted with the same names); errors name the file and the tensor.
    pub fn load(mut self, path: &Path) -> Result<Self, ModelError> {
        crate::checkpoint::load_module_weights(&mut self, path)?;
        Ok(self.no_grad().valid())
    }

    /// ResNet-50 backbones (the config's `backbone` must be `resnet50`) with weights in
    /// torchvision's layout: the RGB trunk from `rgb` (`resnet50().state_dict()` converted to
    /// safetensors, e.g. ImageNet's weights), the depth trunk and its 1x1 compression from
    /// `depth` ([`DepthResNet::load_torchvision`]). A backbone without a file keeps its seeded
    /// random weights. Errors name the file and the tensor as torchvision names it.
    pub fn load_torchvision(
        mut self,
        rgb: Option<&Path>,
        depth: Option<&Path>,
    ) -> Result<Self, ModelError> {
        if self.cfg.backbone != BackboneKind::ResNet50 {
            return Err(ModelError::config(
                "backbone",
                "must be resnet50 to load torchvision's layout",
            ));
        }
        if let Some(path) = rgb {
            self.resnet_rgb = self
                .resnet_rgb
                .take()
                .map(|r| r.load_torchvision(path))
                .transpose()?;
        }
        if let Some(path) = depth {
            self.resnet_depth = self
                .resnet_depth
                .take()
                .map(|d| d.load_torchvision(path))
                .transpose()?;
        }
        Ok(self.no_grad().valid())
    }

    /// Saves the weights to a safetensors file (atomically).
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        crate::checkpoint::save_module_weights(self, path)
    }

    fn device(&self) -> Device {
        self.devices()
            .into_iter()
            .next()
            .unwrap_or_else(crate::backend::cpu)
    }

    /// Runs both backbones over a run of frames (any batch size; no gradients).
    pub fn encode_frames(&self, frames: &[StepObs]) -> Result<FrameFeatures, ModelError> {
        let cfg = &self.cfg;
        let n = frames.len();
        if n == 0 {
            return Ok(FrameFeatures {
                rgb_channels: cfg.rgb_channels,
                depth_channels: cfg.depth_channels,
                ..Default::default()
            });
        }
        let (rgb, depth) = self.input_tensors(frames, &self.device())?;
        let (fr, fd) = self.forward(rgb, depth);
        Ok(FrameFeatures {
            frames: n,
            rgb_channels: cfg.rgb_channels,
            depth_channels: cfg.depth_channels,
            rgb: tensor_to_vec(fr)?,
            depth: tensor_to_vec(fd)?,
        })
    }

    /// The backbones' inputs for a non-empty run of frames on `device`: RGB `[n, 3, S, S]`
    /// (0..1, or ImageNet-normalised for ResNet-50) and depth `[n, 1, S, S]`.
    ///
    /// # Errors
    /// A frame whose images are not the config's sizes.
    pub fn input_tensors(
        &self,
        frames: &[StepObs],
        device: &Device,
    ) -> Result<(Tensor<4>, Tensor<4>), ModelError> {
        let cfg = &self.cfg;
        let (rs, ds) = (cfg.rgb_size_px, cfg.depth_size_px);
        let n = frames.len();
        let mut rgb = Vec::with_capacity(n * 3 * rs * rs);
        let mut depth = Vec::with_capacity(n * ds * ds);
        let imagenet = cfg.backbone == BackboneKind::ResNet50;
        for f in frames {
            if f.rgb.len() != rs * rs * 3 {
                return Err(ModelError::input(
                    "rgb",
                    format!("{} bytes, expected {rs} x {rs} x 3", f.rgb.len()),
                ));
            }
            if f.depth.len() != ds * ds {
                return Err(ModelError::input(
                    "depth",
                    format!("{} values, expected {ds} x {ds}", f.depth.len()),
                ));
            }
            for c in 0..3 {
                for p in 0..rs * rs {
                    let x = f.rgb[p * 3 + c] as f32 / 255.0;
                    rgb.push(if imagenet {
                        (x - IMAGENET_MEAN[c]) / IMAGENET_STD[c]
                    } else {
                        x
                    });
                }
            }
            depth.extend_from_slice(f.depth);
        }
        let rgb = Tensor::<4>::from_data(TensorData::new(rgb, [n, 3, rs, rs]), device);
        let depth = Tensor::<4>::from_data(TensorData::new(depth, [n, 1, ds, ds]), device);
        Ok((rgb, depth))
    }

    /// Tensors in, tensors out: RGB `[n, 3, S, S]`, depth `[n, 1, S, S]` ->
    /// (`[n, C_r, 7, 7]`, `[n, C_d, 4, 4]`).
    pub fn forward(&self, rgb: Tensor<4>, depth: Tensor<4>) -> (Tensor<4>, Tensor<4>) {
        let fr = match (&self.small_rgb, &self.resnet_rgb) {
            (Some(cnn), _) => cnn.forward(rgb),
            (None, Some(resnet)) => AdaptiveAvgPool2dConfig::new([RGB_GRID, RGB_GRID])
                .init()
                .forward(resnet.features(rgb)),
            (None, None) => unreachable!("a backbone is always built"),
        };
        let fd = match (&self.small_depth, &self.resnet_depth) {
            (Some(cnn), _) => cnn.forward(depth),
            (None, Some(resnet)) => resnet.forward(depth),
            (None, None) => unreachable!("a backbone is always built"),
        };
        (fr, fd)
    }
}
