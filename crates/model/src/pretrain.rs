//! Pretraining the visual encoders on targets the simulator gives for free (`sasra pretrain`):
//! the paper's RGB and depth ResNet-50s learned ImageNet categories and DD-PPO point-goal
//! navigation; ours learn the in-simulator analogues, then are frozen as the paper's are.
//!
//! - RGB: which mpcat40 classes appear in each cell of its 7 x 7 feature grid (a patch-level
//!   segmentation, read by a 1 x 1 convolution over the grid), and the type of the room the
//!   agent stands in (a linear layer over the pooled grid).
//! - Depth: the navigable layout of the 4 m x 4 m square in front of the agent as 8 x 8 cells,
//!   and the free distance along five headings (both linear layers over the 4 x 4 grid).
//!
//! The heads are discarded after pretraining; only [`PretrainNet::backbones`] is kept.

use std::path::Path;

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Linear, LinearConfig};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::{log_softmax, sigmoid, softmax};
use burn::tensor::{Device, Tensor, TensorData};

use crate::config::{DEPTH_GRID, RGB_GRID};
use crate::data::StepObs;
use crate::train::{load_optimizer_state, save_optimizer_state};
use crate::{seeded, tensor_to_vec, Backbones, ModelConfig, ModelError};

/// Classes a patch can hold (mpcat40).
pub const PATCH_CLASSES: usize = 40;
/// Cells of the RGB feature grid.
pub const PATCH_CELLS: usize = RGB_GRID * RGB_GRID;
/// Room types (`sasra_scene::RoomType`).
pub const ROOM_TYPES: usize = 8;
/// Cells per side of the layout ahead of the agent.
pub const LAYOUT_SIDE: usize = 8;
/// Cells of the layout ahead.
pub const LAYOUT_CELLS: usize = LAYOUT_SIDE * LAYOUT_SIDE;
/// Headings of the free-distance rays.
pub const RAYS: usize = 5;

/// What one frame should make the heads say.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTargets {
    /// `[class][cell]` (cell = `row * 7 + col`, row 0 at the top of the image): 1 where the
    /// class covers enough of the cell.
    pub patch: Vec<f32>,
    /// The room type the agent stands in; `None` in a doorway (no loss).
    pub room: Option<usize>,
    /// `[row][col]`, row 0 farthest ahead, col 0 leftmost: 1 where the cell is navigable.
    pub layout: Vec<f32>,
    /// Free distance along each heading, divided by the rays' reach (0..1).
    pub rays: Vec<f32>,
}

/// The heads' outputs as probabilities (and the rays' distances, 0..1), frame-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Predictions {
    /// `[frame][class][cell]`.
    pub patch: Vec<f32>,
    /// `[frame][room type]`, a softmax.
    pub room: Vec<f32>,
    /// `[frame][cell]`.
    pub layout: Vec<f32>,
    /// `[frame][ray]`.
    pub rays: Vec<f32>,
}

/// Each head's loss for one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Losses {
    pub patch: f32,
    pub room: f32,
    pub layout: f32,
    pub rays: f32,
}

impl Losses {
    pub fn total(&self) -> f32 {
        self.patch + self.room + self.layout + self.rays
    }
}

/// The two encoders with the pretraining heads on top.
#[derive(Module, Debug)]
pub struct PretrainNet {
    pub backbones: Backbones,
    /// `C_r -> 40` per cell of the RGB grid.
    pub patch_head: Conv2d,
    /// Pooled `C_r -> 8`.
    pub room_head: Linear,
    /// `C_d * 16 -> 64`.
    pub layout_head: Linear,
    /// `C_d * 16 -> 5`.
    pub ray_head: Linear,
    /// Whether the encoders learn (pretraining) or stay at their random weights (the probe).
    #[module(skip)]
    pub train_encoders: bool,
}

impl PretrainNet {
    /// The backbones a run of seed `seed` would draw (trainable, or frozen for the
    /// random-feature probe), with fresh heads drawn from the seed too.
    pub fn new(
        cfg: &ModelConfig,
        device: &Device,
        seed: u64,
        train_encoders: bool,
    ) -> Result<Self, ModelError> {
        let backbones = if train_encoders {
            Backbones::trainable(cfg, device, seed)?
        } else {
            Backbones::new(cfg, device, seed)?
        };
        let (cr, cd) = (
            cfg.rgb_channels,
            cfg.depth_channels * DEPTH_GRID * DEPTH_GRID,
        );
        let heads = seeded(device, seed ^ 0x9e37_79b9_7f4a_7c15, || {
            (
                Conv2dConfig::new([cfg.rgb_channels, PATCH_CLASSES], [1, 1]).init(device),
                LinearConfig::new(cr, ROOM_TYPES).init(device),
                LinearConfig::new(cd, LAYOUT_CELLS).init(device),
                LinearConfig::new(cd, RAYS).init(device),
            )
        });
        Ok(Self {
            backbones,
            patch_head: heads.0,
            room_head: heads.1,
            layout_head: heads.2,
            ray_head: heads.3,
            train_encoders,
        })
    }

    /// Logits of the patch, room and layout heads, and the rays' pre-sigmoid outputs.
    fn forward(&self, rgb: Tensor<4>, depth: Tensor<4>) -> [Tensor<2>; 4] {
        let (fr, fd) = self.backbones.forward(rgb, depth);
        let n = fr.dims()[0];
        let patch = self
            .patch_head
            .forward(fr.clone())
            .reshape([n, PATCH_CLASSES * PATCH_CELLS]);
        let pooled = fr
            .mean_dim(3)
            .mean_dim(2)
            .reshape([n, self.room_head.weight.dims()[0]]);
        let room = self.room_head.forward(pooled);
        let flat = fd.reshape([n, self.layout_head.weight.dims()[0]]);
        let layout = self.layout_head.forward(flat.clone());
        let rays = self.ray_head.forward(flat);
        [patch, room, layout, rays]
    }
}

/// `mean(max(x, 0) - x y + log(1 + exp(-|x|)))`: binary cross-entropy on logits, stable.
fn bce(logits: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    let pos = logits.clone().clamp_min(0.0);
    let soft = logits.clone().abs().neg().exp().add_scalar(1.0).log();
    (pos - logits * target + soft).mean()
}

/// Trains a [`PretrainNet`] with Adam on batches of frames.
pub struct PretrainTrainer {
    net: PretrainNet,
    optim: ModuleOptimizer,
    lr: f64,
}

impl std::fmt::Debug for PretrainTrainer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PretrainTrainer")
            .field("lr", &self.lr)
            .finish()
    }
}

impl PretrainTrainer {
    /// Trains `net` (moved to the autodiff version of its device; frozen encoders stay frozen).
    pub fn new(net: PretrainNet, lr: f64) -> Self {
        Self {
            net: net.train(),
            optim: AdamConfig::new().init(),
            lr,
        }
    }

    fn tensors(
        &self,
        frames: &[StepObs],
        device: &Device,
    ) -> Result<(Tensor<4>, Tensor<4>), ModelError> {
        if frames.is_empty() {
            return Err(ModelError::input("frames", "an empty batch"));
        }
        self.net.backbones.input_tensors(frames, device)
    }

    /// One Adam step on a batch; returns each head's loss before the step.
    ///
    /// # Errors
    /// An empty batch, frames or targets of the wrong sizes.
    pub fn step(
        &mut self,
        frames: &[StepObs],
        targets: &[FrameTargets],
    ) -> Result<Losses, ModelError> {
        let n = frames.len();
        if targets.len() != n {
            return Err(ModelError::input(
                "targets",
                format!("{} targets for {n} frames", targets.len()),
            ));
        }
        let device = self
            .net
            .backbones
            .devices()
            .into_iter()
            .next()
            .unwrap_or_else(crate::backend::train_device);
        let (rgb, depth) = self.tensors(frames, &device)?;
        let flat = |what: &'static str, len: usize, pick: &dyn Fn(&FrameTargets) -> &[f32]| {
            let mut v = Vec::with_capacity(n * len);
            for t in targets {
                let x = pick(t);
                if x.len() != len {
                    return Err(ModelError::input(
                        what,
                        format!("{} values, expected {len}", x.len()),
                    ));
                }
                v.extend_from_slice(x);
            }
            Ok(Tensor::<2>::from_data(
                TensorData::new(v, [n, len]),
                &device,
            ))
        };
        let patch_t = flat("patch", PATCH_CLASSES * PATCH_CELLS, &|t| &t.patch)?;
        let layout_t = flat("layout", LAYOUT_CELLS, &|t| &t.layout)?;
        let rays_t = flat("rays", RAYS, &|t| &t.rays)?;
        let mut room_hot = vec![0f32; n * ROOM_TYPES];
        let mut with_room = 0usize;
        for (i, t) in targets.iter().enumerate() {
            if let Some(r) = t.room {
                if r >= ROOM_TYPES {
                    return Err(ModelError::input(
                        "room",
                        format!("type {r}, expected < {ROOM_TYPES}"),
                    ));
                }
                room_hot[i * ROOM_TYPES + r] = 1.0;
                with_room += 1;
            }
        }
        let room_t = Tensor::<2>::from_data(TensorData::new(room_hot, [n, ROOM_TYPES]), &device);
        let [patch, room, layout, rays] = self.net.forward(rgb, depth);
        let l_patch = bce(patch, patch_t);
        let l_layout = bce(layout, layout_t);
        let diff = sigmoid(rays) - rays_t;
        let l_rays = (diff.clone() * diff).mean();
        let l_room = (log_softmax(room, 1) * room_t)
            .sum()
            .neg()
            .div_scalar(with_room.max(1) as f32);
        let total = l_patch.clone() + l_room.clone() + l_layout.clone() + l_rays.clone();
        let value = |t: Tensor<1>| -> Result<f32, ModelError> {
            Ok(tensor_to_vec(t)?.first().copied().unwrap_or(f32::NAN))
        };
        let losses = Losses {
            patch: value(l_patch)?,
            room: value(l_room)?,
            layout: value(l_layout)?,
            rays: value(l_rays)?,
        };
        let grads = GradientsParams::from_grads(total.backward(), &self.net);
        self.net = self.optim.step(self.lr, self.net.clone(), grads);
        Ok(losses)
    }

    /// The heads' outputs for a batch (no gradients).
    ///
    /// # Errors
    /// An empty batch or frames of the wrong sizes.
    pub fn predict(&self, frames: &[StepObs]) -> Result<Predictions, ModelError> {
        let net = self.net.valid();
        let device = net
            .backbones
            .devices()
            .into_iter()
            .next()
            .unwrap_or_else(crate::backend::cpu);
        let (rgb, depth) = self.tensors(frames, &device)?;
        let [patch, room, layout, rays] = net.forward(rgb, depth);
        Ok(Predictions {
            patch: tensor_to_vec(sigmoid(patch))?,
            room: tensor_to_vec(softmax(room, 1))?,
            layout: tensor_to_vec(sigmoid(layout))?,
            rays: tensor_to_vec(sigmoid(rays))?,
        })
    }

    /// The encoders, frozen, as `sasra train --backbones` reads them.
    pub fn backbones(&self) -> Backbones {
        self.net.valid().backbones.no_grad()
    }

    /// Writes the whole net's weights and Adam's state into `dir` (`net.safetensors`,
    /// `optimizer.bpk`).
    ///
    /// # Errors
    /// A file that cannot be written.
    pub fn save(&self, dir: &Path) -> Result<(), ModelError> {
        crate::checkpoint::save_module_weights(&self.net.valid(), &dir.join(NET_FILE))?;
        save_optimizer_state(&self.optim, &self.net, &dir.join(OPTIMIZER_FILE))
    }

    /// Restores what [`PretrainTrainer::save`] wrote for this same net.
    ///
    /// # Errors
    /// A missing or foreign file, naming it.
    pub fn load(&mut self, dir: &Path) -> Result<(), ModelError> {
        let mut net = self.net.valid();
        crate::checkpoint::load_module_weights(&mut net, &dir.join(NET_FILE))?;
        let net = if !self.net.train_encoders {
            PretrainNet {
                backbones: net.backbones.no_grad(),
                ..net
            }
        } else {
            net
        };
        self.net = net.train();
        let optim = std::mem::replace(&mut self.optim, AdamConfig::new().init());
        self.optim = load_optimizer_state(optim, &self.net, &dir.join(OPTIMIZER_FILE))?;
        Ok(())
    }
}

/// The net's weights in a checkpoint directory.
pub const NET_FILE: &str = "net.safetensors";
/// Adam's state in a checkpoint directory.
pub const OPTIMIZER_FILE: &str = "optimizer.bpk";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{backend, ModelKind, Preset};

    #[test]
    fn pretraining_learns_moves_the_encoders_and_the_probe_leaves_them() {
        let cfg = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).unwrap();
        let (rs, ds) = (cfg.rgb_size_px, cfg.depth_size_px);
        let mut rng = lcg(7);
        let rgb: Vec<Vec<u8>> = (0..4)
            .map(|_| (0..rs * rs * 3).map(|_| (rng() % 256) as u8).collect())
            .collect();
        let depth: Vec<Vec<f32>> = (0..4)
            .map(|_| {
                (0..ds * ds)
                    .map(|_| (rng() % 1000) as f32 / 1000.0)
                    .collect()
            })
            .collect();
        let obs: Vec<StepObs> = (0..4)
            .map(|i| StepObs {
                rgb: &rgb[i],
                depth: &depth[i],
                map: &[],
            })
            .collect();
        let targets: Vec<FrameTargets> = (0..4)
            .map(|i| FrameTargets {
                patch: (0..PATCH_CLASSES * PATCH_CELLS)
                    .map(|_| (rng() % 2) as f32)
                    .collect(),
                room: (i != 3).then_some(i),
                layout: (0..LAYOUT_CELLS).map(|_| (rng() % 2) as f32).collect(),
                rays: (0..RAYS).map(|_| (rng() % 100) as f32 / 100.0).collect(),
            })
            .collect();
        for learn in [true, false] {
            let net = PretrainNet::new(&cfg, &backend::cpu(), 3, learn).unwrap();
            let mut t = PretrainTrainer::new(net, 1e-2);
            let before = t.backbones().encode_frames(&obs).unwrap();
            let first = t.step(&obs, &targets).unwrap().total();
            let mut last = first;
            for _ in 0..40 {
                last = t.step(&obs, &targets).unwrap().total();
            }
            assert!(last < 0.8 * first, "learn {learn}: loss {first} -> {last}");
            let after = t.backbones().encode_frames(&obs).unwrap();
            if learn {
                assert_ne!(before, after, "pretraining must change the encoders");
            } else {
                assert_eq!(
                    before, after,
                    "the probe must leave the encoders as they were"
                );
            }
            let p = t.predict(&obs).unwrap();
            assert_eq!(p.patch.len(), 4 * PATCH_CLASSES * PATCH_CELLS);
            assert_eq!(p.room.len(), 4 * ROOM_TYPES);
            let sum: f32 = p.room[..ROOM_TYPES].iter().sum();
            assert!((sum - 1.0).abs() < 1e-4, "room probabilities sum to {sum}");
        }
        let net = PretrainNet::new(&cfg, &backend::cpu(), 3, true).unwrap();
        let mut t = PretrainTrainer::new(net, 1e-2);
        assert!(
            t.step(&obs, &targets[..3]).is_err(),
            "targets must match the frames"
        );
    }

    /// A small LCG for test inputs (the model crate depends on none of ours).
    fn lcg(seed: u64) -> impl FnMut() -> u64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            s >> 33
        }
    }
}
