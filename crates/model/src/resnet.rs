//! torchvision's ResNet-50 (bottleneck blocks [3, 4, 6, 3], widths 64..512, expansion 4) with
//! torchvision's parameter names (`conv1`, `bn1`, `layer1.0.conv1`, ..., `layer4.2.bn3`;
//! `downsample.0` / `downsample.1` are stored as `downsample.conv` / `downsample.bn` and
//! remapped on load), loading converted weights from safetensors via burn-store.
//! `[batch, in, 224, 224]` -> `[batch, 2048, 7, 7]`.

use std::path::Path;

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{AdaptiveAvgPool2d, AdaptiveAvgPool2dConfig, MaxPool2d, MaxPool2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, PaddingConfig2d, Relu};
use burn::store::{
    ApplyError, BurnToPyTorchAdapter, ModuleSnapshot, PyTorchToBurnAdapter, SafetensorsStore,
};
use burn::tensor::{Device, Tensor};

use crate::config::DEPTH_GRID;
use crate::ModelError;

fn conv(i: usize, o: usize, k: usize, stride: usize, pad: usize, device: &Device) -> Conv2d {
    Conv2dConfig::new([i, o], [k, k])
        .with_stride([stride, stride])
        .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
        .with_bias(false)
        .init(device)
}

fn bn(c: usize, device: &Device) -> BatchNorm {
    BatchNormConfig::new(c).init(device)
}

/// torchvision's `downsample` (1x1 strided conv + batch norm).
#[derive(Module, Debug)]
pub struct Downsample {
    /// torchvision `downsample.0`.
    pub conv: Conv2d,
    /// torchvision `downsample.1`.
    pub bn: BatchNorm,
}

/// torchvision's `Bottleneck` (stride on the 3x3 conv, as torchvision v1.5).
#[derive(Module, Debug)]
pub struct Bottleneck {
    /// 1x1 `in -> width`.
    pub conv1: Conv2d,
    /// Batch norm.
    pub bn1: BatchNorm,
    /// 3x3 `width -> width`, strided.
    pub conv2: Conv2d,
    /// Batch norm.
    pub bn2: BatchNorm,
    /// 1x1 `width -> 4 width`.
    pub conv3: Conv2d,
    /// Batch norm.
    pub bn3: BatchNorm,
    /// The shortcut's projection when the shape changes.
    pub downsample: Option<Downsample>,
    /// ReLU.
    pub relu: Relu,
}

impl Bottleneck {
    fn new(inp: usize, width: usize, stride: usize, device: &Device) -> Self {
        let out = width * 4;
        Self {
            conv1: conv(inp, width, 1, 1, 0, device),
            bn1: bn(width, device),
            conv2: conv(width, width, 3, stride, 1, device),
            bn2: bn(width, device),
            conv3: conv(width, out, 1, 1, 0, device),
            bn3: bn(out, device),
            downsample: (stride != 1 || inp != out).then(|| Downsample {
                conv: conv(inp, out, 1, stride, 0, device),
                bn: bn(out, device),
            }),
            relu: Relu::new(),
        }
    }

    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let identity = match &self.downsample {
            Some(d) => d.bn.forward(d.conv.forward(x.clone())),
            None => x.clone(),
        };
        let y = self.relu.forward(self.bn1.forward(self.conv1.forward(x)));
        let y = self.relu.forward(self.bn2.forward(self.conv2.forward(y)));
        let y = self.bn3.forward(self.conv3.forward(y));
        self.relu.forward(y + identity)
    }
}

/// torchvision's ResNet trunk (no `avgpool` / `fc`): `[batch, in, H, W]` ->
/// `[batch, 32 base, H / 32, W / 32]`.
#[derive(Module, Debug)]
pub struct ResNet {
    /// 7x7 stride-2 stem conv.
    pub conv1: Conv2d,
    /// Stem batch norm.
    pub bn1: BatchNorm,
    /// 3x3 stride-2 max pool.
    pub maxpool: MaxPool2d,
    /// Stage 1 (stride 1).
    pub layer1: Vec<Bottleneck>,
    /// Stage 2 (stride 2).
    pub layer2: Vec<Bottleneck>,
    /// Stage 3 (stride 2).
    pub layer3: Vec<Bottleneck>,
    /// Stage 4 (stride 2).
    pub layer4: Vec<Bottleneck>,
    /// ReLU.
    pub relu: Relu,
}

impl ResNet {
    /// A ResNet with bottleneck `blocks` per stage and stem width `base` (ResNet-50: 64,
    /// [3, 4, 6, 3]); output channels `32 * base`.
    pub fn new(in_channels: usize, base: usize, blocks: [usize; 4], device: &Device) -> Self {
        let mut inp = base;
        let mut stage = |width: usize, n: usize, stride: usize| {
            (0..n)
                .map(|i| {
                    let b = Bottleneck::new(inp, width, if i == 0 { stride } else { 1 }, device);
                    inp = width * 4;
                    b
                })
                .collect::<Vec<_>>()
        };
        let layer1 = stage(base, blocks[0], 1);
        let layer2 = stage(base * 2, blocks[1], 2);
        let layer3 = stage(base * 4, blocks[2], 2);
        let layer4 = stage(base * 8, blocks[3], 2);
        Self {
            conv1: conv(in_channels, base, 7, 2, 3, device),
            bn1: bn(base, device),
            maxpool: MaxPool2dConfig::new([3, 3])
                .with_strides([2, 2])
                .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                .init(),
            layer1,
            layer2,
            layer3,
            layer4,
            relu: Relu::new(),
        }
    }

    /// torchvision's ResNet-50 trunk.
    pub fn resnet50(in_channels: usize, device: &Device) -> Self {
        Self::new(in_channels, 64, [3, 4, 6, 3], device)
    }

    /// The final feature map, `[batch, 32 base, H / 32, W / 32]`.
    pub fn features(&self, x: Tensor<4>) -> Tensor<4> {
        let x = self.relu.forward(self.bn1.forward(self.conv1.forward(x)));
        let mut x = self.maxpool.forward(x);
        for b in self
            .layer1
            .iter()
            .chain(&self.layer2)
            .chain(&self.layer3)
            .chain(&self.layer4)
        {
            x = b.forward(x);
        }
        x
    }

    /// Loads a torchvision-layout safetensors file (e.g. converted from `resnet50()`'s
    /// `state_dict()`; `fc.*` and `num_batches_tracked` are ignored). Returns the module in
    /// inference mode. Errors name the file and the tensor, as the file names it.
    pub fn load_torchvision(self, path: &Path) -> Result<Self, ModelError> {
        load_torchvision_layout(self, path, Layout::Trunk)
    }

    /// Saves in torchvision's layout (the inverse of [`ResNet::load_torchvision`]).
    pub fn save_torchvision(&self, path: &Path) -> Result<(), ModelError> {
        let mut store = SafetensorsStore::from_file(path)
            .with_to_adapter(BurnToPyTorchAdapter)
            .with_key_remapping(r"downsample\.conv\.", "downsample.0.")
            .with_key_remapping(r"downsample\.bn\.", "downsample.1.");
        self.save_into(&mut store)
            .map_err(|e| ModelError::Checkpoint {
                path: path.to_path_buf(),
                message: e.to_string(),
            })
    }
}

/// A parameter's name in torchvision's layout from its path here: `downsample.conv` /
/// `downsample.bn` are torchvision's `downsample.0` / `downsample.1`, and batch norm's
/// `gamma` / `beta` its `weight` / `bias` (the only `gamma` and `beta` in a ResNet).
fn torchvision_name(path: &str) -> String {
    let path = path.strip_prefix("trunk.").unwrap_or(path);
    let name = path
        .replace("downsample.conv.", "downsample.0.")
        .replace("downsample.bn.", "downsample.1.");
    if let Some(stem) = name.strip_suffix(".gamma") {
        format!("{stem}.weight")
    } else if let Some(stem) = name.strip_suffix(".beta") {
        format!("{stem}.bias")
    } else {
        name
    }
}

/// What a torchvision-layout file is loaded into.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// A [`ResNet`]: the file's names are its own.
    Trunk,
    /// A [`DepthResNet`]: the file's trunk names go below `trunk.`; `compress.weight` and
    /// `compress.bias` are optional (the module keeps its own where the file has none).
    Depth,
}

/// Loads torchvision's layout into `module` (see [`Layout`]): every trunk tensor must be in the
/// file with its shape; `fc.*` and the batch-norm counters are ignored; anything else is an
/// error naming the file and the tensor as the file names it.
fn load_torchvision_layout<M: Module>(
    mut module: M,
    path: &Path,
    layout: Layout,
) -> Result<M, ModelError> {
    crate::checkpoint::check_safetensors(path)?;
    let mut store = SafetensorsStore::from_file(path)
        .with_from_adapter(PyTorchToBurnAdapter)
        .with_key_remapping(r"downsample\.0\.", "downsample.conv.")
        .with_key_remapping(r"downsample\.1\.", "downsample.bn.");
    if layout == Layout::Depth {
        store = store.with_key_remapping(r"^(conv1|bn1|layer[1-4])\.", "trunk.${1}.");
    }
    let store = &mut store.validate(false).allow_partial(true);
    let result = module
        .load_from(store)
        .map_err(|e| ModelError::Checkpoint {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let optional = |name: &str| layout == Layout::Depth && name.starts_with("compress.");
    let errors: Vec<ApplyError> = result.errors.iter().map(torchvision_error).collect();
    let missing: Vec<(String, String)> = result
        .missing
        .iter()
        .filter(|(name, _)| !optional(name))
        .map(|(name, container)| (torchvision_name(name), container.clone()))
        .collect();
    let unused: Vec<String> = result
        .unused
        .iter()
        .filter(|n| !n.starts_with("fc.") && !n.ends_with("num_batches_tracked"))
        .map(|n| torchvision_name(n))
        .collect();
    crate::checkpoint::check_apply(path, &errors, &missing, &unused)?;
    Ok(module.no_grad().valid())
}

/// burn-store's diagnostic with the tensor named as torchvision names it.
fn torchvision_error(e: &ApplyError) -> ApplyError {
    let mut e = e.clone();
    match &mut e {
        ApplyError::ShapeMismatch { path, .. }
        | ApplyError::DTypeMismatch { path, .. }
        | ApplyError::AdapterError { path, .. }
        | ApplyError::LoadError { path, .. } => *path = torchvision_name(path),
    }
    e
}

/// A depth ResNet-50 (one input channel) with a 1x1 compression conv to `C_d` + ReLU and
/// adaptive average pooling to 4 x 4 (DD-PPO-like): `[batch, 1, S, S]` -> `[batch, C_d, 4, 4]`.
#[derive(Module, Debug)]
pub struct DepthResNet {
    /// The trunk.
    pub trunk: ResNet,
    /// 1x1 `2048 -> C_d`.
    pub compress: Conv2d,
    /// Pool to 4 x 4.
    pub pool: AdaptiveAvgPool2d,
    /// ReLU.
    pub relu: Relu,
}

impl DepthResNet {
    /// Builds the depth backbone.
    pub fn new(depth_channels: usize, device: &Device) -> Self {
        Self {
            trunk: ResNet::resnet50(1, device),
            compress: Conv2dConfig::new([2048, depth_channels], [1, 1]).init(device),
            pool: AdaptiveAvgPool2dConfig::new([DEPTH_GRID, DEPTH_GRID]).init(),
            relu: Relu::new(),
        }
    }

    /// Loads a depth ResNet-50 in torchvision's layout (`conv1.weight` of shape
    /// `[64, 1, 7, 7]`, the rest as `resnet50()` names it), and the 1x1 compression from
    /// `compress.weight` `[C_d, 2048, 1, 1]` and `compress.bias` `[C_d]` where the file holds
    /// them (otherwise the module keeps its own, seeded ones). Returns the module in inference
    /// mode; errors name the file and the tensor.
    pub fn load_torchvision(self, path: &Path) -> Result<Self, ModelError> {
        load_torchvision_layout(self, path, Layout::Depth)
    }

    /// `[batch, 1, S, S]` -> `[batch, C_d, 4, 4]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        self.pool.forward(
            self.relu
                .forward(self.compress.forward(self.trunk.features(x))),
        )
    }
}
