//! [`Model`]: one of the agents, run by stepping ([`Model::begin`] / [`Model::step`]) or over
//! whole episodes for training ([`Model::forward_episodes`]); both give the same logits.

use burn::module::{Module, Param};
use burn::nn::Embedding;
use burn::tensor::{Bool, Device, Int, Tensor, TensorData};

use crate::baselines::{CmaNet, Seq2SeqNet};
use crate::config::{ModelKind, DEPTH_GRID, RGB_GRID};
use crate::data::{check_maps, check_prev_actions, EpisodeBatch, FrameFeatures, InstructionBatch};
use crate::glove::WordEmbeddings;
use crate::sasra::{flatten_step, DecoderCache, FuseMemory, SasraNet};
use crate::{seeded, tensor_to_vec, ModelConfig, ModelError};

/// One agent (SASRA, an ablation, or a baseline) as a burn module. Exactly one of the
/// networks is present; parameter paths start with its field name (`sasra.slam_t.…`,
/// `seq2seq.gru.…`, `cma.gru1.…`). Built by [`ModelConfig::init`]; the device decides the
/// backend (see [`crate::backend`]).
#[derive(Module, Debug)]
pub struct Model {
    /// The SASRA network (kind `sasra`, with or without an ablation).
    pub sasra: Option<SasraNet>,
    /// The Seq2Seq network (kinds `seq2seq`, `seq2seq-sm`).
    pub seq2seq: Option<Seq2SeqNet>,
    /// The CMA network (kinds `cma`, `cma-sm`).
    pub cma: Option<CmaNet>,
    #[module(skip)]
    cfg: ModelConfig,
}

/// The per-episode state of stepping agents: the encoded instructions, the recurrent state and
/// the decoder's cache of past steps (never recomputed).
#[derive(Clone, Debug)]
pub struct RolloutState {
    agents: usize,
    t: usize,
    /// The hybrid action decoder reads the sinusoidal encoding of step 0 at every step
    /// ([`RolloutState::hold_step_encoding`]).
    step_encoding_held: bool,
    inner: Rollout,
}

// One state per rollout, never stored in bulk: the size difference does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Rollout {
    Sasra {
        /// `v` projected once for the step's two cross-attentions.
        memory: FuseMemory,
        v_pad: Tensor<2, Bool>,
        hidden: Tensor<2>,
        cache: DecoderCache,
    },
    Seq2Seq {
        instruction: Tensor<2>,
        hidden: Option<Tensor<2>>,
    },
    Cma {
        words: Tensor<3>,
        words_pad: Tensor<2, Bool>,
        hidden: Option<(Tensor<2>, Tensor<2>)>,
    },
}

impl RolloutState {
    /// Number of agents stepped together.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// Steps taken so far.
    pub fn steps(&self) -> usize {
        self.t
    }

    /// From now on SASRA's hybrid action decoder adds the sinusoidal encoding of step 0 to its
    /// state at every step, instead of that of the step reached: the decoder loses the clock
    /// the GRU baselines never had (its causal attention still sees how many states came
    /// before). An evaluation-time control (does SASRA stop by counting steps?); training
    /// never holds it. No effect on models without the decoder's transformer.
    pub fn hold_step_encoding(&mut self) {
        self.step_encoding_held = true;
    }

    /// Keeps only the agents at `rows` (indices among the current agents, strictly
    /// ascending): the others have finished. Every tensor of the state (the encoded
    /// instructions, the recurrent state, the decoder's cache) keeps those rows, so the kept
    /// agents step on as if the others were still there.
    ///
    /// # Errors
    /// `rows` empty, not ascending, or naming an agent the state does not hold.
    pub fn retain(&mut self, rows: &[usize]) -> Result<(), ModelError> {
        check_rows(rows, self.agents)?;
        if rows.len() == self.agents {
            return Ok(());
        }
        let ids: Vec<i64> = rows.iter().map(|&r| r as i64).collect();
        let idx = |device: &Device| {
            Tensor::<1, Int>::from_data(TensorData::new(ids.clone(), [ids.len()]), device)
        };
        match &mut self.inner {
            Rollout::Sasra {
                memory,
                v_pad,
                hidden,
                cache,
            } => {
                let idx = idx(&hidden.device());
                *memory = memory.select(&idx);
                *v_pad = v_pad.clone().select(0, idx.clone());
                *hidden = hidden.clone().select(0, idx.clone());
                cache.select(&idx);
            }
            Rollout::Seq2Seq {
                instruction,
                hidden,
            } => {
                let idx = idx(&instruction.device());
                *instruction = instruction.clone().select(0, idx.clone());
                if let Some(h) = hidden {
                    *h = h.clone().select(0, idx);
                }
            }
            Rollout::Cma {
                words,
                words_pad,
                hidden,
            } => {
                let idx = idx(&words.device());
                *words = words.clone().select(0, idx.clone());
                *words_pad = words_pad.clone().select(0, idx.clone());
                if let Some((h1, h2)) = hidden {
                    *h1 = h1.clone().select(0, idx.clone());
                    *h2 = h2.clone().select(0, idx);
                }
            }
        }
        self.agents = rows.len();
        Ok(())
    }
}

/// `rows` is a non-empty, strictly ascending list of indices below `agents`.
fn check_rows(rows: &[usize], agents: usize) -> Result<(), ModelError> {
    if rows.is_empty() {
        return Err(ModelError::input("rows", "no agents to keep"));
    }
    if rows.windows(2).any(|w| w[0] >= w[1]) {
        return Err(ModelError::input(
            "rows",
            format!("{rows:?} is not strictly ascending"),
        ));
    }
    match rows.last() {
        Some(&last) if last >= agents => Err(ModelError::input(
            "rows",
            format!("agent {last} of a state of {agents} agents"),
        )),
        _ => Ok(()),
    }
}

impl Model {
    pub(crate) fn new(cfg: &ModelConfig, device: &Device, seed: u64) -> Result<Self, ModelError> {
        cfg.validate()?;
        let model = seeded(device, seed, || {
            let sm = matches!(cfg.kind, ModelKind::Seq2SeqSm | ModelKind::CmaSm);
            Self {
                sasra: (cfg.kind == ModelKind::Sasra).then(|| SasraNet::new(cfg, device)),
                seq2seq: matches!(cfg.kind, ModelKind::Seq2Seq | ModelKind::Seq2SeqSm)
                    .then(|| Seq2SeqNet::new(cfg, sm, device)),
                cma: matches!(cfg.kind, ModelKind::Cma | ModelKind::CmaSm)
                    .then(|| CmaNet::new(cfg, sm, device)),
                cfg: cfg.clone(),
            }
        });
        Ok(if cfg.freeze_word_embeddings {
            model.freeze_embedding()
        } else {
            model
        }
        .with_stable_ids())
    }

    /// Gives every parameter an id derived from its path (FNV-1a of `sasra.slam_t.…`) instead of
    /// burn's random one, so that an optimizer state saved by one process ([`crate::Trainer`]'s
    /// `save_optimizer`) finds its parameters in a model built by another.
    fn with_stable_ids(self) -> Self {
        struct StableIds(Vec<String>);
        impl burn::module::ModuleMapper for StableIds {
            fn enter_module(&mut self, name: &str, _container_type: &str) {
                self.0.push(name.to_owned());
            }
            fn exit_module(&mut self, _name: &str, _container_type: &str) {
                self.0.pop();
            }
            fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
                let path = self.0.join(".");
                let id = crate::fnv1a(path.as_bytes());
                let (_, value, mapper) = param.consume();
                Param::from_mapped_value(burn::module::ParamId::from(id), value, mapper)
            }
        }
        self.map(&mut StableIds(Vec::new()))
    }

    /// The resolved config.
    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// The device the parameters live on.
    pub fn device(&self) -> Device {
        self.devices()
            .into_iter()
            .next()
            .unwrap_or_else(crate::backend::cpu)
    }

    /// The word-embedding table `[vocab_size, word_embed_dim]`.
    pub fn word_embedding(&self) -> &Embedding {
        match (&self.sasra, &self.seq2seq, &self.cma) {
            (Some(s), _, _) => &s.language_encoder.embedding,
            (_, Some(s), _) => &s.embedding,
            (_, _, Some(c)) => &c.embedding,
            _ => unreachable!("a model always holds one network"),
        }
    }

    fn map_embedding(mut self, f: impl FnOnce(Embedding) -> Embedding) -> Self {
        if let Some(s) = self.sasra.as_mut() {
            s.language_encoder.embedding = f(s.language_encoder.embedding.clone());
        } else if let Some(s) = self.seq2seq.as_mut() {
            s.embedding = f(s.embedding.clone());
        } else if let Some(c) = self.cma.as_mut() {
            c.embedding = f(c.embedding.clone());
        }
        self
    }

    fn freeze_embedding(self) -> Self {
        self.map_embedding(|e| e.no_grad())
    }

    /// Replaces the word embeddings with a table (GloVe, [`crate::load_word_embeddings`]);
    /// frozen when `freeze_word_embeddings` is set.
    pub fn with_word_embeddings(self, table: &WordEmbeddings) -> Result<Self, ModelError> {
        let cfg = &self.cfg;
        if table.rows != cfg.vocab_size || table.dim != cfg.word_embed_dim {
            return Err(ModelError::input(
                "word embeddings",
                format!(
                    "{} x {}, the model wants {} x {} (vocab_size x word_embed_dim)",
                    table.rows, table.dim, cfg.vocab_size, cfg.word_embed_dim
                ),
            ));
        }
        let device = self.device();
        let freeze = cfg.freeze_word_embeddings;
        let weight = Tensor::<2>::from_data(
            TensorData::new(table.values.clone(), [table.rows, table.dim]),
            &device,
        );
        Ok(self
            .map_embedding(|mut e| {
                e.weight = Param::from_tensor(weight);
                if freeze {
                    e.no_grad()
                } else {
                    e
                }
            })
            .with_stable_ids())
    }

    /// Parameters the optimizer updates (a frozen word-embedding table excluded).
    pub fn num_trainable_params(&self) -> usize {
        let frozen = if self.cfg.freeze_word_embeddings {
            self.cfg.vocab_size * self.cfg.word_embed_dim
        } else {
            0
        };
        self.num_params() - frozen
    }

    /// Starts a rollout of `instructions.len()` agents: encodes each instruction once, zero
    /// recurrent state, empty decoder history.
    pub fn begin(&self, instructions: &[&[u32]]) -> Result<RolloutState, ModelError> {
        if instructions.is_empty() {
            return Err(ModelError::input("instructions", "no agents"));
        }
        let device = self.device();
        let ins = InstructionBatch::new(&self.cfg, instructions, &device)?;
        let inner = match (&self.sasra, &self.seq2seq, &self.cma) {
            (Some(net), _, _) => {
                let v = net.language_encoder.forward(&ins);
                Rollout::Sasra {
                    cache: net.decoder.begin(&v),
                    memory: net.project_memory(v),
                    v_pad: ins.pad_mask,
                    hidden: Tensor::zeros([instructions.len(), self.cfg.hidden], &device),
                }
            }
            (_, Some(net), _) => Rollout::Seq2Seq {
                instruction: net.encode_instruction(&ins),
                hidden: None,
            },
            (_, _, Some(net)) => Rollout::Cma {
                words: net.encode_instruction(&ins),
                words_pad: ins.pad_mask,
                hidden: None,
            },
            _ => unreachable!("a model always holds one network"),
        };
        Ok(RolloutState {
            agents: instructions.len(),
            t: 0,
            step_encoding_held: false,
            inner,
        })
    }

    /// One step of every agent: backbone features of this step (`feats.frames == agents`),
    /// maps `[agent][token][channel]` (may be empty for models without a map), previous actions
    /// (0 = start, 1 + a). Returns the 4 logits per agent.
    pub fn step(
        &self,
        state: &mut RolloutState,
        feats: &FrameFeatures,
        maps: &[f32],
        prev_actions: &[u8],
    ) -> Result<Vec<[f32; 4]>, ModelError> {
        let n = state.agents;
        let cfg = &self.cfg;
        if feats.frames != n {
            return Err(ModelError::input(
                "features",
                format!("{} frames for {n} agents", feats.frames),
            ));
        }
        feats.check(cfg)?;
        check_maps(cfg, maps, n)?;
        if prev_actions.len() != n {
            return Err(ModelError::input(
                "prev_actions",
                format!("{} for {n} agents", prev_actions.len()),
            ));
        }
        check_prev_actions(prev_actions)?;
        if state.t >= cfg.max_steps {
            return Err(ModelError::input(
                "step",
                format!("more than max_steps = {}", cfg.max_steps),
            ));
        }
        let device = self.device();
        let (rgb, depth) = feature_tensors(cfg, feats, &device);
        let maps = cfg.uses_map().then(|| {
            Tensor::<3>::from_data(
                TensorData::new(maps.to_vec(), [n, cfg.map_tokens(), cfg.map_channels]),
                &device,
            )
        });
        let prev_ids: Vec<i64> = prev_actions.iter().map(|&a| a as i64).collect();
        let prev = Tensor::<2, Int>::from_data(TensorData::new(prev_ids, [n, 1]), &device);
        let t = state.t;
        // The step whose encoding SASRA's decoder reads (0 throughout when held).
        let clock = if state.step_encoding_held { 0 } else { t };
        let logits = match (&mut state.inner, &self.sasra, &self.seq2seq, &self.cma) {
            (
                Rollout::Sasra {
                    memory,
                    v_pad,
                    hidden,
                    cache,
                },
                Some(net),
                _,
                _,
            ) => {
                let ve = in_chunks(n, cfg.branch_chunk, |s, len| {
                    net.fuse_projected(
                        rgb.clone().narrow(0, s, len),
                        depth.clone().narrow(0, s, len),
                        maps.clone().map(|m| m.narrow(0, s, len)),
                        memory.narrow(s, len),
                        v_pad.clone().narrow(0, s, len),
                    )
                });
                net.decoder
                    .step(ve.unsqueeze_dim::<3>(1), prev, hidden, clock, cache, v_pad)
            }
            (
                Rollout::Seq2Seq {
                    instruction,
                    hidden,
                },
                _,
                Some(net),
                _,
            ) => {
                let visual = in_chunks(n, cfg.branch_chunk, |s, len| {
                    net.visual(
                        rgb.clone().narrow(0, s, len),
                        depth.clone().narrow(0, s, len),
                        maps.clone().map(|m| m.narrow(0, s, len)),
                    )
                })
                .unsqueeze_dim::<3>(1);
                let (logits, h) = net.decode(instruction.clone(), visual, prev, hidden.take());
                *hidden = Some(flatten_step(h));
                flatten_step(logits)
            }
            (
                Rollout::Cma {
                    words,
                    words_pad,
                    hidden,
                },
                _,
                _,
                Some(net),
            ) => {
                let visual = in_chunks(n, cfg.branch_chunk, |s, len| {
                    net.visual(
                        rgb.clone().narrow(0, s, len),
                        depth.clone().narrow(0, s, len),
                        maps.clone().map(|m| m.narrow(0, s, len)),
                    )
                })
                .unsqueeze_dim::<3>(1);
                let out = net.decode(
                    words.clone(),
                    words_pad.clone(),
                    visual,
                    prev,
                    hidden.take(),
                );
                *hidden = Some((out.h1, out.h2));
                flatten_step(out.logits)
            }
            _ => {
                return Err(ModelError::input(
                    "state",
                    "a rollout state from another model kind",
                ))
            }
        };
        state.t += 1;
        let values = tensor_to_vec(logits)?;
        Ok(values
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect())
    }

    /// Whole episodes (teacher forcing): logits `[B, T, 4]`, padded steps included (mask them
    /// with the batch's weights). The instruction is encoded once per episode; the
    /// state-independent branches run over the valid steps in chunks of `branch_chunk`.
    pub fn forward_episodes(&self, batch: &EpisodeBatch) -> Tensor<3> {
        self.forward_training(batch).0
    }

    /// [`Model::forward_episodes`], with the progress monitor's predictions `[B, T]` when the
    /// model has one (`progress_monitor`, CMA only).
    pub fn forward_training(&self, batch: &EpisodeBatch) -> (Tensor<3>, Option<Tensor<2>>) {
        let ins = &batch.instructions;
        match (&self.sasra, &self.seq2seq, &self.cma) {
            (Some(net), _, _) => {
                let v = net.language_encoder.forward(ins);
                let ve = self.per_sample(batch, |rgb, depth, maps, idx| {
                    let v_s = v.clone().select(0, idx.clone());
                    let pad_s = ins.pad_mask.clone().select(0, idx);
                    net.fuse(rgb, depth, maps, v_s, pad_s)
                });
                let logits =
                    net.decoder
                        .forward(ve, batch.prev_actions.clone(), v, ins.pad_mask.clone());
                (logits, None)
            }
            (_, Some(net), _) => {
                let instruction = net.encode_instruction(ins);
                let visual =
                    self.per_sample(batch, |rgb, depth, maps, _| net.visual(rgb, depth, maps));
                let logits = net
                    .decode(instruction, visual, batch.prev_actions.clone(), None)
                    .0;
                (logits, None)
            }
            (_, _, Some(net)) => {
                let words = net.encode_instruction(ins);
                let visual =
                    self.per_sample(batch, |rgb, depth, maps, _| net.visual(rgb, depth, maps));
                let out = net.decode(
                    words,
                    ins.pad_mask.clone(),
                    visual,
                    batch.prev_actions.clone(),
                    None,
                );
                (out.logits, out.progress)
            }
            _ => unreachable!("a model always holds one network"),
        }
    }

    /// Runs `f` over the valid steps in chunks (inputs: RGB, depth, maps of the chunk, and the
    /// episode index of each sample) and lays the results out as `[B, T, features]`, zeros in
    /// the padding.
    fn per_sample(
        &self,
        batch: &EpisodeBatch,
        f: impl Fn(Tensor<4>, Tensor<4>, Option<Tensor<3>>, Tensor<1, Int>) -> Tensor<2>,
    ) -> Tensor<3> {
        let device = batch.rgb.device();
        let episode_of: Vec<i64> = batch
            .lengths
            .iter()
            .enumerate()
            .flat_map(|(b, &len)| std::iter::repeat_n(b as i64, len))
            .collect();
        let valid = episode_of.len();
        let chunk = self.cfg.branch_chunk;
        let mut parts = Vec::new();
        let mut start = 0;
        while start < valid {
            let len = chunk.min(valid - start);
            let idx = Tensor::<1, Int>::from_data(
                TensorData::new(episode_of[start..start + len].to_vec(), [len]),
                &device,
            );
            let maps = batch.maps.as_ref().map(|m| m.clone().narrow(0, start, len));
            parts.push(f(
                batch.rgb.clone().narrow(0, start, len),
                batch.depth.clone().narrow(0, start, len),
                maps,
                idx,
            ));
            start += len;
        }
        let flat = Tensor::cat(parts, 0);
        scatter_steps(flat, &batch.lengths, batch.steps)
    }
}

/// `f(start, len)` over the agents `0..n` in chunks of `chunk`, concatenated along the batch:
/// the state-independent branches of a step, run as training runs them (`branch_chunk`
/// samples at a time), so a large batch's attention scores over the 400 map tokens stay
/// small enough for the heap rather than being mapped fresh from the kernel at every step.
fn in_chunks(n: usize, chunk: usize, f: impl Fn(usize, usize) -> Tensor<2>) -> Tensor<2> {
    let chunk = chunk.max(1);
    if n <= chunk {
        return f(0, n);
    }
    let parts = (0..n)
        .step_by(chunk)
        .map(|start| f(start, chunk.min(n - start)))
        .collect();
    Tensor::cat(parts, 0)
}

/// `[valid, E]` (episode-major valid steps) -> `[B, T, E]` with zeros in the padding.
fn scatter_steps(flat: Tensor<2>, lengths: &[usize], steps: usize) -> Tensor<3> {
    let [_, e] = flat.dims();
    let device = flat.device();
    let mut offset = 0;
    let mut episodes = Vec::with_capacity(lengths.len());
    for &len in lengths {
        let mut x = flat.clone().narrow(0, offset, len);
        if len < steps {
            x = Tensor::cat(vec![x, Tensor::zeros([steps - len, e], &device)], 0);
        }
        episodes.push(x);
        offset += len;
    }
    Tensor::stack(episodes, 0)
}

/// Plain features -> RGB `[n, C_r, 7, 7]` and depth `[n, C_d, 4, 4]` tensors.
pub(crate) fn feature_tensors(
    cfg: &ModelConfig,
    feats: &FrameFeatures,
    device: &Device,
) -> (Tensor<4>, Tensor<4>) {
    let n = feats.frames;
    (
        Tensor::from_data(
            TensorData::new(feats.rgb.clone(), [n, cfg.rgb_channels, RGB_GRID, RGB_GRID]),
            device,
        ),
        Tensor::from_data(
            TensorData::new(
                feats.depth.clone(),
                [n, cfg.depth_channels, DEPTH_GRID, DEPTH_GRID],
            ),
            device,
        ),
    )
}
