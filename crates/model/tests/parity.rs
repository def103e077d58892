//! Parity with the PyTorch twin: every SASRA block, stepping, the training forward, the loss, two
//! clipped Adam steps and the SmallCnn backbones agree with PyTorch's own modules
//! (`nn.TransformerEncoder`, `nn.TransformerDecoder`, `nn.MultiheadAttention`, `nn.GRU`,
//! `torch.optim.Adam`) on the fixtures in `tests/data/parity/`; and Seq2Seq and CMA, rebuilt in
//! the twin from VLN-CE's `Seq2SeqNet` and `CMANet` (`nn.LSTM` over packed sequences, the 1x1
//! `nn.Conv1d` keys and values, `einsum` attention, the progress monitor), agree on the
//! fixtures in `tests/data/parity/seq2seq/` and `tests/data/parity/cma/`.
//!
//! Values produced by `tools/sasra_torch.py --write-parity` (SASRA: PyTorch 2.15; the
//! baselines: PyTorch 2.16; CPU):
//!
//! ```text
//! python3 tools/sasra_torch.py --write-parity crates/model/tests/data/parity
//! python3 tools/sasra_torch.py --write-parity crates/model/tests/data/parity --kinds seq2seq,cma
//! ```
//!
//! The twin writes the weights under burn-store's names and layouts (Linear weights
//! `[in, out]`, the GRU's packed `r, z, n` gates split into `reset_gate`, `update_gate`,
//! `new_gate`, `in_proj_weight` split into `query`, `key`, `value`), a `config.json` that
//! `ModelConfig` reads, and `cases.json`: the inputs and PyTorch's outputs.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use sasra_model::blocks::sinusoidal_values;
use sasra_model::burn::module::Module;
use sasra_model::burn::tensor::{Tensor, TensorData};
use sasra_model::config::{DEPTH_GRID, RGB_GRID};
use sasra_model::sasra::SasraNet;
use sasra_model::{
    backend, inflection_loss, load_checkpoint, Backbones, EpisodeBatch, EpisodeData, FrameFeatures,
    InstructionBatch, LrSchedule, Model, ModelConfig, StepObs, Trainer, TrainerConfig,
};
use serde_json::Value;

/// Every comparison: f32 on both sides and PyTorch and burn order their reductions differently,
/// so values of order 1 differ by a few ulps. Observed maxima: 7e-7 for the transformer blocks,
/// 1.5e-7 for the logits and the loss, 2.1e-6 for the logits after two Adam steps at lr 1e-2
/// (Adam's first steps move a weight by about `lr * sign(g)`, which amplifies rounding in the
/// smallest gradients). A 1e-3 change to one weight moves the outputs of its block by 2e-5 to
/// 8e-4, past this bound. The baselines: 6e-8 for the logits, 1.2e-7 for the losses, 6e-7 for
/// the logits after two Adam steps (see `a_perturbed_baseline_weight_breaks_parity` for what a
/// moved tensor does).
const TOL: f32 = 1e-5;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/parity")
        .join(name)
}

fn cases() -> &'static Value {
    static CASES: OnceLock<Value> = OnceLock::new();
    CASES.get_or_init(|| {
        let text = std::fs::read_to_string(fixture("cases.json")).expect("cases.json");
        serde_json::from_str(&text).expect("cases.json parses")
    })
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number") as f32)
        .collect()
}

fn ints<T: TryFrom<u64>>(v: &Value) -> Vec<T> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| {
            T::try_from(x.as_u64().expect("an integer"))
                .ok()
                .expect("in range")
        })
        .collect()
}

fn case(key: &str) -> Vec<f32> {
    floats(&cases()[key])
}

fn assert_close(what: &str, got: &[f32], want: &[f32], tol: f32) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let (i, diff) = got
        .iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs())
        .enumerate()
        .fold((0, 0f32), |best, (i, d)| {
            if d > best.1 || d.is_nan() {
                (i, d)
            } else {
                best
            }
        });
    println!("{what}: max |burn - torch| = {diff:e}");
    assert!(
        diff <= tol,
        "{what}: max |burn - torch| = {diff:e} at {i} (burn {}, torch {}), tolerance {tol:e}",
        got[i],
        want[i]
    );
}

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .convert::<f32>()
        .try_to_vec::<f32>()
        .expect("f32 values")
}

fn model() -> (Model, ModelConfig) {
    load_checkpoint(&fixture("checkpoint.safetensors")).expect("the fixture checkpoint loads")
}

fn net(model: &Model) -> &SasraNet {
    model.sasra.as_ref().expect("a sasra model")
}

fn episodes(cfg: &ModelConfig) -> Vec<EpisodeData> {
    episodes_of(cases(), cfg)
}

/// The fixture's episodes: features, previous and expert actions, and the maps and the
/// progress targets where the case holds them (SASRA's has maps, the baselines' progress).
fn episodes_of(cases: &Value, cfg: &ModelConfig) -> Vec<EpisodeData> {
    let optional = |e: &Value, key: &str| e.get(key).map(floats).unwrap_or_default();
    cases["episodes"]
        .as_array()
        .expect("episodes")
        .iter()
        .map(|e| {
            let expert_actions: Vec<u8> = ints(&e["expert_actions"]);
            EpisodeData {
                instruction: ints(&e["instruction"]),
                features: FrameFeatures {
                    frames: expert_actions.len(),
                    rgb_channels: cfg.rgb_channels,
                    depth_channels: cfg.depth_channels,
                    rgb: floats(&e["rgb"]),
                    depth: floats(&e["depth"]),
                },
                maps: optional(e, "maps"),
                prev_actions: ints(&e["prev_actions"]),
                progress: optional(e, "progress"),
                expert_actions,
            }
        })
        .collect()
}

/// The first step of each episode as block inputs: RGB `[2, C_r, 7, 7]`, depth `[2, C_d, 4, 4]`,
/// maps `[2, tokens, channels]`.
fn first_steps(cfg: &ModelConfig, eps: &[EpisodeData]) -> (Tensor<4>, Tensor<4>, Tensor<3>) {
    let device = backend::cpu();
    let (r, d, m) = (
        eps[0].features.rgb_len(),
        eps[0].features.depth_len(),
        cfg.map_tokens() * cfg.map_channels,
    );
    let rgb: Vec<f32> = eps
        .iter()
        .flat_map(|e| e.features.rgb[..r].to_vec())
        .collect();
    let depth: Vec<f32> = eps
        .iter()
        .flat_map(|e| e.features.depth[..d].to_vec())
        .collect();
    let maps: Vec<f32> = eps.iter().flat_map(|e| e.maps[..m].to_vec()).collect();
    (
        Tensor::from_data(
            TensorData::new(rgb, [2, cfg.rgb_channels, RGB_GRID, RGB_GRID]),
            &device,
        ),
        Tensor::from_data(
            TensorData::new(depth, [2, cfg.depth_channels, DEPTH_GRID, DEPTH_GRID]),
            &device,
        ),
        Tensor::from_data(
            TensorData::new(maps, [2, cfg.map_tokens(), cfg.map_channels]),
            &device,
        ),
    )
}

fn instructions(eps: &[EpisodeData]) -> Vec<&[u32]> {
    eps.iter().map(|e| e.instruction.as_slice()).collect()
}

#[test]
fn fixed_encodings_match() {
    let (_, cfg) = model();
    assert_close(
        "sinusoidal PE",
        &sinusoidal_values(5, cfg.hidden),
        &case("sinusoidal_5x16"),
        1e-6,
    );
    assert_close("GPE F(d)", &cfg.gpe_values(), &case("gpe_values"), 1e-6);
}

#[test]
fn language_encoder_matches() {
    let (model, cfg) = model();
    let eps = episodes(&cfg);
    let ins =
        InstructionBatch::new(&cfg, &instructions(&eps), &model.device()).expect("instructions");
    assert_close(
        "v",
        &values(net(&model).language_encoder.forward(&ins)),
        &case("v"),
        TOL,
    );
}

#[test]
fn slam_t_rgbd_and_late_fusion_match() {
    let (model, cfg) = model();
    let eps = episodes(&cfg);
    let device = model.device();
    let pad = InstructionBatch::new(&cfg, &instructions(&eps), &device)
        .expect("instructions")
        .pad_mask;
    let [_, words] = pad.dims();
    // The twin's v, so that each block is checked on its own.
    let v = Tensor::<3>::from_data(TensorData::new(case("v"), [2, words, cfg.hidden]), &device);
    let (rgb, depth, maps) = first_steps(&cfg, &eps);
    let net = net(&model);
    let slam_t = net.slam_t.as_ref().expect("SLAM-T");
    assert_close(
        "SLAM-T",
        &values(slam_t.forward(maps.clone(), v.clone(), pad.clone())),
        &case("slam_t"),
        TOL,
    );
    assert_close(
        "RGBD early fusion",
        &values(net.rgbd.fuse(rgb.clone(), depth.clone())),
        &case("rgbd_fuse"),
        TOL,
    );
    let rgbd = net
        .rgbd
        .forward(rgb.clone(), depth.clone(), v.clone(), pad.clone());
    assert_close("RGBD-linguistic", &values(rgbd), &case("rgbd"), TOL);
    assert_close(
        "V_e",
        &values(net.fuse(rgb, depth, Some(maps), v, pad)),
        &case("ve"),
        TOL,
    );
}

#[test]
fn stepping_matches() {
    let (model, cfg) = model();
    let eps = episodes(&cfg);
    let per_map = cfg.map_tokens() * cfg.map_channels;
    let mut state = model.begin(&instructions(&eps)).expect("begin");
    let want = cases()["stepped_pair"].as_array().expect("stepped_pair");
    for (t, want) in want.iter().enumerate() {
        let feats = FrameFeatures::concat(&[eps[0].features.frame(t), eps[1].features.frame(t)]);
        let maps = [
            &eps[0].maps[t * per_map..(t + 1) * per_map],
            &eps[1].maps[t * per_map..(t + 1) * per_map],
        ]
        .concat();
        let logits = model
            .step(
                &mut state,
                &feats,
                &maps,
                &[eps[0].prev_actions[t], eps[1].prev_actions[t]],
            )
            .expect("step");
        assert_close(
            &format!("two agents, step {t}"),
            logits.as_flattened(),
            &floats(want),
            TOL,
        );
    }
    let mut state = model.begin(&instructions(&eps)[..1]).expect("begin");
    let want = cases()["stepped_alone"].as_array().expect("stepped_alone");
    for (t, want) in want.iter().enumerate() {
        let maps = &eps[0].maps[t * per_map..(t + 1) * per_map];
        let logits = model
            .step(
                &mut state,
                &eps[0].features.frame(t),
                maps,
                &[eps[0].prev_actions[t]],
            )
            .expect("step");
        assert_close(
            &format!("one agent, step {t}"),
            logits.as_flattened(),
            &floats(want),
            TOL,
        );
    }
}

#[test]
fn training_forward_and_loss_match() {
    let (model, cfg) = model();
    let eps = episodes(&cfg);
    let batch = EpisodeBatch::new(&cfg, &eps, &model.device()).expect("batch");
    let logits = model.forward_episodes(&batch);
    assert_close(
        "logits [2, 5, 4]",
        &values(logits.clone()),
        &case("logits"),
        TOL,
    );
    let loss = values(inflection_loss(logits, &batch));
    assert_close(
        "loss",
        &loss,
        &[cases()["loss"].as_f64().expect("loss") as f32],
        TOL,
    );
}

#[test]
fn two_clipped_adam_steps_match() {
    let (model, cfg) = model();
    let eps = episodes(&cfg);
    let lr = cases()["train_lr"].as_f64().expect("train_lr");
    let trainer_cfg = TrainerConfig {
        lr,
        grad_clip_norm: Some(1.0),
        // The fixtures were written by the twin's Trainer: torch.optim.Adam(eps=1e-5).
        adam_eps: 1e-5,
        schedule: LrSchedule::Constant,
        ..TrainerConfig::default()
    };
    // A loaded checkpoint forked to the autodiff device: from_model puts it back into training.
    let mut trainer =
        Trainer::from_model(model.fork(&backend::train_device()), trainer_cfg).expect("trainer");
    let losses: Vec<f32> = (0..2)
        .map(|_| trainer.train_step(&eps).expect("train step"))
        .collect();
    assert_close(
        "losses before each step",
        &losses,
        &case("train_losses"),
        TOL,
    );
    let trained = trainer.inference_model();
    let batch = EpisodeBatch::new(&cfg, &eps, &trained.device()).expect("batch");
    assert_close(
        "logits after two steps",
        &values(trained.forward_episodes(&batch)),
        &case("trained_logits"),
        TOL,
    );
    let loss = trainer.loss(&eps).expect("loss");
    assert_close(
        "loss after two steps",
        &[loss],
        &[cases()["trained_loss"].as_f64().expect("loss") as f32],
        TOL,
    );
}

#[test]
fn small_cnn_backbones_match() {
    let (_, cfg) = model();
    let backbones = Backbones::new(&cfg, &backend::cpu(), 0)
        .and_then(|b| b.load(&fixture("backbones.safetensors")))
        .expect("the fixture backbones load");
    let rgb: Vec<u8> = ints(&cases()["backbone_rgb_u8"]);
    let depth = case("backbone_depth");
    let (rs, ds) = (
        cfg.rgb_size_px * cfg.rgb_size_px * 3,
        cfg.depth_size_px * cfg.depth_size_px,
    );
    let obs: Vec<StepObs> = (0..2)
        .map(|i| StepObs {
            rgb: &rgb[i * rs..(i + 1) * rs],
            depth: &depth[i * ds..(i + 1) * ds],
            map: &[],
        })
        .collect();
    let feats = backbones.encode_frames(&obs).expect("encode");
    assert_close("RGB features", &feats.rgb, &case("backbone_rgb_out"), TOL);
    assert_close(
        "depth features",
        &feats.depth,
        &case("backbone_depth_out"),
        TOL,
    );
}

/// The burn-store names and shapes of a tiny SASRA model and of its backbones, which the twin's
/// `burn_names` / `backbone_names` reproduce:
/// `cargo test -p sasra-model --test parity -- --ignored --nocapture print_tensor_names`.
#[test]
#[ignore = "prints the tensor names for tools/sasra_torch.py"]
fn print_tensor_names() {
    let cfg = ModelConfig::preset(
        sasra_model::ModelKind::Sasra,
        None,
        sasra_model::Preset::Tiny,
    )
    .expect("tiny");
    let dir = tempfile::tempdir().expect("temp dir");
    let model = cfg.init(&backend::cpu(), 0).expect("init");
    let weights = sasra_model::save_checkpoint(dir.path(), &model, &cfg).expect("save");
    let backbones = dir.path().join("backbones.safetensors");
    Backbones::new(&cfg, &backend::cpu(), 0)
        .expect("backbones")
        .save(&backbones)
        .expect("save");
    for path in [weights, backbones] {
        let bytes = std::fs::read(&path).expect("read");
        let len = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
        let header: Value = serde_json::from_slice(&bytes[8..8 + len]).expect("header");
        for (name, info) in header.as_object().expect("object") {
            println!("{name} {} {}", info["dtype"], info["shape"]);
        }
    }
}

/// The Rust side of the benchmark comparison with `python3 tools/sasra_torch.py --preset quick`:
/// `cargo test --release -p sasra-model --test parity -- --ignored --nocapture bench_quick`.
#[test]
#[ignore = "a benchmark, minutes in the test profile"]
fn bench_quick() {
    let report = sasra_model::bench_train(sasra_model::Preset::Quick).expect("bench");
    println!("{}", report.to_json_line());
}

/// Where a quick-preset training iteration goes, to set beside `tools/sasra_torch.py --profile`:
/// `cargo test --release -p sasra-model --test parity -- --ignored --nocapture profile_quick`.
#[test]
#[ignore = "a benchmark breakdown, minutes in the test profile"]
fn profile_quick() {
    use sasra_model::bench::{random_frames, BENCH_EPISODES, BENCH_STEPS};
    use std::time::Instant;
    let cfg = ModelConfig::preset(
        sasra_model::ModelKind::Sasra,
        None,
        sasra_model::Preset::Quick,
    )
    .expect("quick");
    let cpu = backend::cpu();
    let backbones = Backbones::new(&cfg, &cpu, 1).expect("backbones");
    let mut rng = sasra_model::SplitMix64::new(3);
    let frames = random_frames(&cfg, BENCH_EPISODES * BENCH_STEPS, &mut rng);
    let ms = |start: Instant| start.elapsed().as_secs_f64() * 1e3;
    let start = Instant::now();
    let eps: Vec<EpisodeData> = frames
        .chunks(BENCH_STEPS)
        .map(|ep| {
            let obs = sasra_model::bench::observations(ep);
            let expert: Vec<u8> = (0..BENCH_STEPS).map(|s| (s % 4) as u8).collect();
            EpisodeData {
                instruction: (0..60).map(|i| 2 + i as u32).collect(),
                features: backbones.encode_frames(&obs).expect("encode"),
                maps: obs.iter().flat_map(|o| o.map.iter().copied()).collect(),
                prev_actions: std::iter::once(0)
                    .chain(expert[..BENCH_STEPS - 1].iter().map(|a| a + 1))
                    .collect(),
                expert_actions: expert,
                progress: Vec::new(),
            }
        })
        .collect();
    println!("backbones, 8 x 20 frames: {:.0} ms", ms(start));
    let model = cfg.init(&cpu, 2).expect("init");
    let batch = EpisodeBatch::new(&cfg, &eps, &cpu).expect("batch");
    let net = net(&model);
    let v = net.language_encoder.forward(&batch.instructions);
    let idx = Tensor::<1, sasra_model::burn::tensor::Int>::zeros([cfg.branch_chunk], &cpu);
    let (v8, pad8) = (
        v.clone().select(0, idx.clone()),
        batch.instructions.pad_mask.clone().select(0, idx),
    );
    let (rgb8, depth8) = (
        batch.rgb.clone().narrow(0, 0, cfg.branch_chunk),
        batch.depth.clone().narrow(0, 0, cfg.branch_chunk),
    );
    let maps8 = batch
        .maps
        .clone()
        .expect("maps")
        .narrow(0, 0, cfg.branch_chunk);
    for _ in 0..2 {
        let start = Instant::now();
        let _ = values(net.slam_t.as_ref().expect("SLAM-T").forward(
            maps8.clone(),
            v8.clone(),
            pad8.clone(),
        ));
        let slam = ms(start);
        let start = Instant::now();
        let _ = values(
            net.rgbd
                .forward(rgb8.clone(), depth8.clone(), v8.clone(), pad8.clone()),
        );
        let rgbd = ms(start);
        let start = Instant::now();
        let _ = values(model.forward_episodes(&batch));
        println!("inference: SLAM-T chunk of 8 {slam:.1} ms, RGBD chunk {rgbd:.1} ms, forward_episodes {:.0} ms", ms(start));
    }
    let train = model.fork(&backend::train_device()).train();
    let batch = EpisodeBatch::new(&cfg, &eps, &train.device()).expect("batch");
    for _ in 0..2 {
        let start = Instant::now();
        let loss = inflection_loss(train.forward_episodes(&batch), &batch);
        let _ = values(loss.clone());
        let forward = ms(start);
        let start = Instant::now();
        let grads = loss.backward();
        println!(
            "autodiff: forward + loss {forward:.0} ms, backward {:.0} ms",
            ms(start)
        );
        drop(grads);
    }
    let mut trainer = Trainer::from_model(train, TrainerConfig::default()).expect("trainer");
    for _ in 0..2 {
        let start = Instant::now();
        trainer.train_step(&eps).expect("step");
        println!(
            "train_step (forward + backward + clipped Adam): {:.0} ms",
            ms(start)
        );
    }
}

/// The baselines' fixtures, `tests/data/parity/<kind>/`: VLN-CE's `Seq2SeqNet` and `CMANet`
/// rebuilt in the twin from VLN-CE's modules (`tools/sasra_torch.py --write-parity
/// crates/model/tests/data/parity --kinds seq2seq,cma`), CMA with its progress monitor.
struct Baseline {
    model: Model,
    cfg: ModelConfig,
    cases: Value,
}

fn baseline(kind: &str) -> Baseline {
    let dir = fixture(kind);
    let (model, cfg) = load_checkpoint(&dir.join("checkpoint.safetensors"))
        .unwrap_or_else(|e| panic!("the {kind} fixture checkpoint loads: {e}"));
    let text = std::fs::read_to_string(dir.join("cases.json")).expect("cases.json");
    let cases = serde_json::from_str(&text).expect("cases.json parses");
    Baseline { model, cfg, cases }
}

impl Baseline {
    fn case(&self, key: &str) -> Vec<f32> {
        floats(&self.cases[key])
    }

    fn scalar(&self, key: &str) -> f32 {
        self.cases[key].as_f64().expect(key) as f32
    }

    fn episodes(&self) -> Vec<EpisodeData> {
        episodes_of(&self.cases, &self.cfg)
    }
}

/// The logits `[B, T, 4]` of the valid steps only, episode-major (the twin steps through the
/// padding with zero features where ours holds zero projections; neither reaches the loss).
fn valid_logits(logits: Tensor<3>, lengths: &[usize]) -> Vec<f32> {
    let [_, t, a] = logits.dims();
    let all = values(logits);
    lengths
        .iter()
        .enumerate()
        .flat_map(|(b, &len)| all[b * t * a..(b * t + len) * a].to_vec())
        .collect()
}

fn baseline_forward_loss_and_stepping_match(kind: &str) {
    let f = baseline(kind);
    assert_eq!(
        f.model.num_trainable_params(),
        f.cases["params"].as_u64().expect("params") as usize,
        "{kind}: parameters of the twin"
    );
    let eps = f.episodes();
    let batch = EpisodeBatch::new(&f.cfg, &eps, &f.model.device()).expect("batch");
    let logits = f.model.forward_episodes(&batch);
    assert_close(
        &format!("{kind} logits of the valid steps"),
        &valid_logits(logits.clone(), &batch.lengths),
        &f.case("valid_logits"),
        TOL,
    );
    assert_close(
        &format!("{kind} action loss"),
        &values(inflection_loss(logits, &batch)),
        &[f.scalar("action_loss")],
        TOL,
    );
    let trainer = Trainer::from_model(
        f.model.clone().fork(&backend::train_device()),
        TrainerConfig::default(),
    )
    .expect("trainer");
    assert_close(
        &format!("{kind} loss (with the progress monitor where the model has one)"),
        &[trainer.loss(&eps).expect("loss")],
        &[f.scalar("loss")],
        TOL,
    );
    let mut state = f.model.begin(&instructions(&eps)).expect("begin");
    let want = f.cases["stepped_pair"].as_array().expect("stepped_pair");
    for (t, want) in want.iter().enumerate() {
        let feats = FrameFeatures::concat(&[eps[0].features.frame(t), eps[1].features.frame(t)]);
        let logits = f
            .model
            .step(
                &mut state,
                &feats,
                &[],
                &[eps[0].prev_actions[t], eps[1].prev_actions[t]],
            )
            .expect("step");
        assert_close(
            &format!("{kind} two agents, step {t}"),
            logits.as_flattened(),
            &floats(want),
            TOL,
        );
    }
}

fn baseline_adam_steps_match(kind: &str) {
    let f = baseline(kind);
    let eps = f.episodes();
    let trainer_cfg = TrainerConfig {
        lr: f.cases["train_lr"].as_f64().expect("train_lr"),
        grad_clip_norm: Some(1.0),
        // The fixtures were written by the twin's Trainer: torch.optim.Adam(eps=1e-5).
        adam_eps: 1e-5,
        schedule: LrSchedule::Constant,
        ..TrainerConfig::default()
    };
    let mut trainer =
        Trainer::from_model(f.model.clone().fork(&backend::train_device()), trainer_cfg)
            .expect("trainer");
    let losses: Vec<f32> = (0..2)
        .map(|_| trainer.train_step(&eps).expect("train step"))
        .collect();
    assert_close(
        &format!("{kind} losses before each step"),
        &losses,
        &f.case("train_losses"),
        TOL,
    );
    let trained = trainer.inference_model();
    let batch = EpisodeBatch::new(&f.cfg, &eps, &trained.device()).expect("batch");
    assert_close(
        &format!("{kind} logits after two steps"),
        &valid_logits(trained.forward_episodes(&batch), &batch.lengths),
        &f.case("trained_valid_logits"),
        TOL,
    );
    assert_close(
        &format!("{kind} loss after two steps"),
        &[trainer.loss(&eps).expect("loss")],
        &[f.scalar("trained_loss")],
        TOL,
    );
}

#[test]
fn seq2seq_matches_the_twin() {
    baseline_forward_loss_and_stepping_match("seq2seq");
}

#[test]
fn seq2seq_two_clipped_adam_steps_match() {
    baseline_adam_steps_match("seq2seq");
}

#[test]
fn cma_matches_vlnce_cmanet() {
    baseline_forward_loss_and_stepping_match("cma");
}

#[test]
fn cma_with_progress_monitor_two_clipped_adam_steps_match() {
    baseline_adam_steps_match("cma");
}

/// The fixtures can fail: every weight of one tensor shifted (by 1e-3 for most) moves the
/// logits of the valid steps past the tolerance, for a tensor of each kind of block.
#[test]
fn a_perturbed_baseline_weight_breaks_parity() {
    let mut within = Vec::new();
    // (kind, tensor, shift): the attention keys and queries move the logits least (a shift
    // common to every key of a query cancels in the softmax), so they get larger shifts.
    for (kind, tensor, shift) in [
        (
            "seq2seq",
            "seq2seq.instruction_lstm.cell_gate.input_transform.weight",
            1e-3,
        ),
        (
            "seq2seq",
            "seq2seq.gru.new_gate.input_transform.weight",
            1e-3,
        ),
        ("seq2seq", "seq2seq.rgb_linear.weight", 1e-3),
        (
            "cma",
            "cma.instruction_lstm.reverse.cell_gate.input_transform.weight",
            1e-3,
        ),
        ("cma", "cma.rgb_kv.weight", 1e-3),
        ("cma", "cma.depth_kv.weight", 1e-3),
        ("cma", "cma.rgb_spatial.weight", 1e-3),
        ("cma", "cma.depth_linear.weight", 1e-3),
        ("cma", "cma.fuse.weight", 1e-3),
        ("cma", "cma.gru2.update_gate.hidden_transform.weight", 1e-2),
        ("cma", "cma.text_k.weight", 3e-1),
        ("cma", "cma.state_q.weight", 1e-1),
    ] {
        let f = baseline(kind);
        let dir = tempfile::tempdir().expect("temp dir");
        let bytes = std::fs::read(fixture(kind).join("checkpoint.safetensors")).expect("read");
        let len = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
        let header: Value = serde_json::from_slice(&bytes[8..8 + len]).expect("header");
        let offsets = &header[tensor]["data_offsets"];
        let (start, end) = (
            offsets[0].as_u64().expect(tensor) as usize,
            offsets[1].as_u64().expect(tensor) as usize,
        );
        let mut moved = bytes.clone();
        for at in (8 + len + start..8 + len + end).step_by(4) {
            let w = f32::from_le_bytes(moved[at..at + 4].try_into().expect("4 bytes")) + shift;
            moved[at..at + 4].copy_from_slice(&w.to_le_bytes());
        }
        std::fs::write(dir.path().join("checkpoint.safetensors"), &moved).expect("write");
        std::fs::copy(
            fixture(kind).join("config.json"),
            dir.path().join("config.json"),
        )
        .expect("config");
        let (model, _) =
            load_checkpoint(&dir.path().join("checkpoint.safetensors")).expect("loads");
        let eps = f.episodes();
        let batch = EpisodeBatch::new(&f.cfg, &eps, &model.device()).expect("batch");
        let got = valid_logits(model.forward_episodes(&batch), &batch.lengths);
        let want = f.case("valid_logits");
        let diff = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        println!("{kind}: {tensor} moved by {shift:e}, max |burn - torch| = {diff:e}");
        if diff <= TOL {
            within.push(tensor);
        }
    }
    assert!(within.is_empty(), "moved, still within {TOL:e}: {within:?}");
}
