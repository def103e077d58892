//! Shapes, stepping == training forward, the loss, checkpoints, the ResNet loader.

mod common;

use common::{episode, max_abs_diff, tiny};
use sasra_model::blocks::LanguageEncoder;
use sasra_model::burn::tensor::{Tensor, TensorData};
use sasra_model::{
    backend, inflection_loss, load_checkpoint, save_checkpoint, Ablation, EpisodeBatch,
    InstructionBatch, MapPosition, Model, ModelConfig, ModelError, ModelKind, Preset, ResNet,
    RgbdLinguisticTransformer, SlamT, SplitMix64,
};

fn logits_by_stepping(model: &Model, episodes: &[sasra_model::EpisodeData]) -> Vec<Vec<[f32; 4]>> {
    logits_by_stepping_held(model, episodes, false)
}

/// [`logits_by_stepping`], with the step encoding held at t = 0 when `held`.
fn logits_by_stepping_held(
    model: &Model,
    episodes: &[sasra_model::EpisodeData],
    held: bool,
) -> Vec<Vec<[f32; 4]>> {
    episodes
        .iter()
        .map(|e| {
            let mut state = model.begin(&[&e.instruction]).expect("begin");
            if held {
                state.hold_step_encoding();
            }
            let per_map = model.config().map_tokens() * model.config().map_channels;
            (0..e.steps())
                .map(|t| {
                    let maps = &e.maps[t * per_map..(t + 1) * per_map];
                    model
                        .step(&mut state, &e.features.frame(t), maps, &[e.prev_actions[t]])
                        .expect("step")[0]
                })
                .collect()
        })
        .collect()
}

fn three_episodes(cfg: &ModelConfig) -> Vec<sasra_model::EpisodeData> {
    let mut rng = SplitMix64::new(11);
    vec![
        episode(
            cfg,
            vec![5, 9, 33, 7, 0, 0],
            vec![1, 1, 2, 1, 3, 0],
            &mut rng,
        ),
        episode(cfg, vec![12, 4], vec![2, 1, 0], &mut rng),
        episode(cfg, vec![8, 8, 8, 20, 21], vec![1, 3, 3, 1], &mut rng),
    ]
}

#[test]
fn blocks_have_the_documented_shapes() {
    let cfg = tiny(ModelKind::Sasra);
    let device = backend::cpu();
    let ins = InstructionBatch::new(&cfg, &[&[4, 5, 6, 0], &[7, 0, 0]], &device).expect("ins");
    assert_eq!(ins.tokens.dims(), [2, 3]);
    let lang = LanguageEncoder::new(&cfg, &device);
    let v = lang.forward(&ins);
    assert_eq!(v.dims(), [2, 3, cfg.hidden]);
    let slam = SlamT::new(&cfg, &device);
    let maps = Tensor::<3>::zeros([2, cfg.map_tokens(), cfg.map_channels], &device);
    assert_eq!(
        slam.forward(maps, v.clone(), ins.pad_mask.clone()).dims(),
        [2, 400, cfg.hidden]
    );
    let rgbd = RgbdLinguisticTransformer::new(&cfg, &device);
    let rgb = Tensor::<4>::zeros([2, cfg.rgb_channels, 7, 7], &device);
    let depth = Tensor::<4>::zeros([2, cfg.depth_channels, 4, 4], &device);
    assert_eq!(
        rgbd.forward(rgb, depth, v, ins.pad_mask).dims(),
        [2, 16, cfg.hidden]
    );

    let episodes = three_episodes(&cfg);
    assert_eq!(episodes[0].features.rgb.len(), 6 * cfg.rgb_channels * 49);
    assert_eq!(
        episodes[0].features.depth.len(),
        6 * cfg.depth_channels * 16
    );
    for kind in ModelKind::ALL {
        let cfg = tiny(kind);
        let model = cfg.init(&device, 1).expect("init");
        let batch = EpisodeBatch::new(&cfg, &episodes, &device).expect("batch");
        assert_eq!(
            model.forward_episodes(&batch).dims(),
            [3, 6, 4],
            "{}",
            kind.name()
        );
        assert!(model.num_trainable_params() > 0);
    }
}

#[test]
fn stepping_equals_the_training_forward() {
    let device = backend::cpu();
    let mut configs: Vec<ModelConfig> = ModelKind::ALL.iter().map(|&k| tiny(k)).collect();
    for ab in [Ablation::NoSm, Ablation::NoHad] {
        configs
            .push(ModelConfig::preset(ModelKind::Sasra, Some(ab), Preset::Tiny).expect("ablation"));
    }
    let mut two_layers = tiny(ModelKind::Sasra);
    two_layers.decoder_layers = 2;
    two_layers.branch_chunk = 5;
    configs.push(two_layers);
    configs.push(ModelConfig {
        progress_monitor: true,
        ..tiny(ModelKind::CmaSm)
    });
    for cfg in configs {
        let episodes = three_episodes(&cfg);
        let model = cfg.init(&device, 3).expect("init");
        let batch = EpisodeBatch::new(&cfg, &episodes, &device).expect("batch");
        let full = model
            .forward_episodes(&batch)
            .into_data()
            .try_to_vec::<f32>()
            .expect("data");
        let stepped = logits_by_stepping(&model, &episodes);
        for (b, ep) in stepped.iter().enumerate() {
            for (t, l) in ep.iter().enumerate() {
                let f = &full[(b * 6 + t) * 4..(b * 6 + t) * 4 + 4];
                let d = max_abs_diff(f, l);
                assert!(
                    d < 1e-4,
                    "{} {:?}: episode {b} step {t}: {f:?} vs {l:?}",
                    cfg.kind.name(),
                    cfg.ablation
                );
            }
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)]
fn several_agents_step_like_one() {
    let cfg = tiny(ModelKind::Sasra);
    let device = backend::cpu();
    let episodes = three_episodes(&cfg);
    let model = cfg.init(&device, 4).expect("init");
    let alone = logits_by_stepping(&model, &episodes);
    let ins: Vec<&[u32]> = episodes.iter().map(|e| e.instruction.as_slice()).collect();
    let mut state = model.begin(&ins).expect("begin");
    let per_map = cfg.map_tokens() * cfg.map_channels;
    for t in 0..3 {
        let feats = sasra_model::FrameFeatures::concat(
            &episodes
                .iter()
                .map(|e| e.features.frame(t))
                .collect::<Vec<_>>(),
        );
        let maps: Vec<f32> = episodes
            .iter()
            .flat_map(|e| e.maps[t * per_map..(t + 1) * per_map].iter().copied())
            .collect();
        let prev: Vec<u8> = episodes.iter().map(|e| e.prev_actions[t]).collect();
        let out = model.step(&mut state, &feats, &maps, &prev).expect("step");
        for b in 0..3 {
            assert!(max_abs_diff(&out[b], &alone[b][t]) < 1e-4);
        }
    }
}

#[test]
fn inflection_loss_by_hand() {
    // Episode A: expert [1, 1, 2, 2], weights [3.2, 1, 3.2, 1]; episode B: expert [0, 3]
    // (weights [3.2, 3.2]) padded to 4 steps. Logits put `a` on action 0, 0 elsewhere, so
    // CE = ln(e^a + 3) - a for label 0 and ln(e^a + 3) for the others.
    let cfg = tiny(ModelKind::Sasra);
    let device = backend::cpu();
    let mut rng = SplitMix64::new(1);
    let episodes = vec![
        episode(&cfg, vec![3], vec![1, 1, 2, 2], &mut rng),
        episode(&cfg, vec![4], vec![0, 3], &mut rng),
    ];
    let batch = EpisodeBatch::new(&cfg, &episodes, &device).expect("batch");
    let a = [[0.5f32, 1.0, 2.0, -1.0], [1.5, -0.5, 100.0, 100.0]];
    let mut logits = Vec::new();
    for row in a {
        for x in row {
            logits.extend_from_slice(&[x, 0.0, 0.0, 0.0]);
        }
    }
    let logits = Tensor::<3>::from_data(TensorData::new(logits, [2, 4, 4]), &device);
    let loss = inflection_loss(logits, &batch)
        .into_data()
        .try_to_vec::<f32>()
        .expect("data")[0];
    let ce = |x: f32, label0: bool| (x.exp() + 3.0).ln() - if label0 { x } else { 0.0 };
    let ep_a =
        (3.2 * ce(0.5, false) + ce(1.0, false) + 3.2 * ce(2.0, false) + ce(-1.0, false)) / 8.4;
    let ep_b = (3.2 * ce(1.5, true) + 3.2 * ce(-0.5, false)) / 6.4;
    let expected = (ep_a + ep_b) / 2.0;
    assert!((loss - expected).abs() < 1e-5, "{loss} vs {expected}");
}

#[test]
fn checkpoint_round_trip_gives_identical_logits() {
    let dir = tempfile::tempdir().expect("tempdir");
    let device = backend::cpu();
    let with_pm = ModelConfig {
        progress_monitor: true,
        ..tiny(ModelKind::Cma)
    };
    for cfg in [tiny(ModelKind::Sasra), tiny(ModelKind::CmaSm), with_pm] {
        let model = cfg.init(&device, 9).expect("init");
        let sub = dir
            .path()
            .join(format!("{}{}", cfg.kind.name(), cfg.progress_monitor));
        let path = save_checkpoint(&sub, &model, &cfg).expect("save");
        assert!(sub.join("config.json").is_file());
        let (loaded, loaded_cfg) = load_checkpoint(&path).expect("load");
        assert_eq!(loaded_cfg, cfg);
        let episodes = three_episodes(&cfg);
        let batch = EpisodeBatch::new(&cfg, &episodes, &device).expect("batch");
        let a = model
            .forward_episodes(&batch)
            .into_data()
            .try_to_vec::<f32>()
            .expect("a");
        let b = loaded
            .forward_episodes(&batch)
            .into_data()
            .try_to_vec::<f32>()
            .expect("b");
        assert_eq!(a, b);
    }
}

#[test]
fn the_same_weights_give_the_same_checkpoint_bytes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let cfg = tiny(ModelKind::Cma);
    let model = cfg.init(&backend::cpu(), 9).expect("init");
    let bytes: Vec<Vec<u8>> = (0..6)
        .map(|i| {
            let path =
                save_checkpoint(&dir.path().join(i.to_string()), &model, &cfg).expect("save");
            std::fs::read(path).expect("read")
        })
        .collect();
    assert!(
        bytes.iter().all(|b| b == &bytes[0]),
        "checkpoint bytes vary"
    );
    let len = u64::from_le_bytes(bytes[0][..8].try_into().unwrap()) as usize;
    assert_eq!((8 + len) % 8, 0, "the data is 8-byte aligned");
    assert!(load_checkpoint(&dir.path().join("0").join("checkpoint.safetensors")).is_ok());
}

#[test]
fn bad_checkpoints_are_clear_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let device = backend::cpu();
    let cfg = tiny(ModelKind::Sasra);
    let model = cfg.init(&device, 9).expect("init");
    let good = save_checkpoint(dir.path(), &model, &cfg).expect("save");
    let config_path = dir.path().join("config.json");
    let original = std::fs::read_to_string(&config_path).expect("read");

    // Wrong shape: the config asks for a wider model.
    let mut wide = cfg.clone();
    wide.ff = 48;
    std::fs::write(&config_path, serde_json::to_string(&wide).expect("json")).expect("write");
    let msg = load_checkpoint(&good).expect_err("shape error").to_string();
    assert!(
        msg.contains("checkpoint.safetensors") && msg.contains("shape") && msg.contains("pwff"),
        "{msg}"
    );

    // Another kind: tensors missing.
    let other = tiny(ModelKind::Seq2Seq);
    std::fs::write(&config_path, serde_json::to_string(&other).expect("json")).expect("write");
    let msg = load_checkpoint(&good)
        .expect_err("missing error")
        .to_string();
    assert!(msg.contains("missing") && msg.contains("seq2seq."), "{msg}");

    // Bad JSON and unknown fields name the file and the field.
    std::fs::write(&config_path, "{\"hidden\": 32,").expect("write");
    let err = load_checkpoint(&good).expect_err("json error");
    assert!(
        matches!(err, ModelError::Json { .. }) && err.to_string().contains("config.json"),
        "{err}"
    );
    std::fs::write(&config_path, original.replace("\"hidden\"", "\"hiden\"")).expect("write");
    let msg = load_checkpoint(&good).expect_err("field error").to_string();
    assert!(msg.contains("hiden"), "{msg}");
    std::fs::write(
        &config_path,
        original.replace("\"heads\": 2", "\"heads\": 3"),
    )
    .expect("write");
    let msg = load_checkpoint(&good)
        .expect_err("invalid error")
        .to_string();
    assert!(msg.contains("heads"), "{msg}");

    // A corrupt weights file.
    std::fs::write(&config_path, &original).expect("write");
    std::fs::write(&good, b"not a safetensors file").expect("write");
    let msg = load_checkpoint(&good)
        .expect_err("corrupt error")
        .to_string();
    assert!(msg.contains("checkpoint.safetensors"), "{msg}");
    // No file at all.
    assert!(load_checkpoint(&dir.path().join("nope/checkpoint.safetensors")).is_err());
}

#[test]
fn resnet_loads_torchvision_layout_safetensors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let device = backend::cpu();
    let path = dir.path().join("resnet.safetensors");
    let small = |seed| {
        device.seed(seed);
        use sasra_model::burn::module::Module;
        ResNet::new(3, 4, [1, 2, 1, 1], &device).valid()
    };
    let a = small(1);
    a.save_torchvision(&path).expect("save");
    let bytes = std::fs::read(&path).expect("read");
    let header = String::from_utf8_lossy(&bytes[..bytes.len().min(20000)]).into_owned();
    for name in [
        "conv1.weight",
        "bn1.weight",
        "bn1.running_var",
        "layer1.0.conv1.weight",
        "layer2.0.downsample.0.weight",
        "layer2.0.downsample.1.bias",
    ] {
        assert!(
            header.contains(&format!("\"{name}\"")),
            "{name} in the file"
        );
    }
    let b = small(2).load_torchvision(&path).expect("load");
    let x = Tensor::<4>::random(
        [2, 3, 64, 64],
        sasra_model::burn::tensor::Distribution::Default,
        &device,
    );
    let ya = a
        .features(x.clone())
        .into_data()
        .try_to_vec::<f32>()
        .expect("a");
    let yb = b.features(x).into_data().try_to_vec::<f32>().expect("b");
    assert_eq!(ya.len(), 2 * 128 * 2 * 2);
    assert!(max_abs_diff(&ya, &yb) < 1e-6);
    // A file for another architecture names the offending tensor.
    let other = dir.path().join("other.safetensors");
    {
        device.seed(3);
        ResNet::new(3, 8, [1, 1, 1, 1], &device)
            .save_torchvision(&other)
            .expect("save other");
    }
    let msg = small(4)
        .load_torchvision(&other)
        .expect_err("mismatch")
        .to_string();
    assert!(
        msg.contains("other.safetensors") && msg.contains("shape"),
        "{msg}"
    );
}

/// The parameter counts the README quotes. SASRA at the quick preset has 1,187,668 trainable
/// parameters, the number the PyTorch twin gives for its own modules
/// (`python3 tools/sasra_torch.py --params --preset quick`); at the parity fixtures' config, as
/// many as the twin wrote into `tests/data/parity/checkpoint.safetensors`.
#[test]
fn parameter_counts_are_the_twins() {
    // `python3 tools/sasra_torch.py --params --preset quick --model M`.
    for (kind, params) in [
        (ModelKind::Sasra, 1_187_668),
        // Seq2Seq without the previous action (VLN-CE's default); with it, 268,564.
        (ModelKind::Seq2Seq, 256_116),
        // Our earlier CMA (before it was built as VLN-CE's CMANet) had 406,324.
        (ModelKind::Cma, 448_564),
    ] {
        let quick = ModelConfig::preset(kind, None, Preset::Quick).unwrap();
        assert_eq!(quick.num_trainable_params().unwrap(), params, "{kind:?}");
    }
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/parity");
    for dir in [base.clone(), base.join("seq2seq"), base.join("cma")] {
        fixture_params_match(&dir);
    }
}

/// The parameters of the model a fixture's config.json builds are the tensors of its
/// checkpoint, which the twin wrote.
fn fixture_params_match(dir: &std::path::Path) {
    let cfg: ModelConfig =
        serde_json::from_slice(&std::fs::read(dir.join("config.json")).unwrap()).unwrap();
    let bytes = std::fs::read(dir.join("checkpoint.safetensors")).unwrap();
    let header_len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + header_len]).unwrap();
    let in_file: usize = header
        .as_object()
        .unwrap()
        .iter()
        .filter(|(name, _)| *name != "__metadata__")
        .map(|(_, t)| {
            t["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|d| d.as_u64().unwrap() as usize)
                .product::<usize>()
        })
        .sum();
    assert_eq!(
        cfg.num_trainable_params().unwrap(),
        in_file,
        "{}",
        dir.display()
    );
}

/// The map branch's pooled output for `maps` and for its left-right mirror, and for a quarter
/// turn of it: `(mirror difference, rotation difference)`, the largest absolute differences.
fn map_branch_symmetry(cfg: &ModelConfig) -> (f32, f32) {
    let device = backend::cpu();
    let n = cfg.map_tokens_per_side;
    let c = cfg.map_channels;
    let mut rng = SplitMix64::new(3);
    let maps: Vec<f32> = (0..2 * n * n * c)
        .map(|_| (rng.next_f32() < 0.2) as u8 as f32)
        .collect();
    let moved = |to: &dyn Fn(usize, usize) -> (usize, usize)| {
        let mut out = vec![0.0; maps.len()];
        for b in 0..2 {
            for r in 0..n {
                for col in 0..n {
                    let (r2, c2) = to(r, col);
                    let src = (b * n * n + r * n + col) * c;
                    let dst = (b * n * n + r2 * n + c2) * c;
                    out[dst..dst + c].copy_from_slice(&maps[src..src + c]);
                }
            }
        }
        out
    };
    let mirror = moved(&|r, col| (r, n - 1 - col));
    let turn = moved(&|r, col| (col, n - 1 - r));
    let ins = InstructionBatch::new(cfg, &[&[4, 5, 6, 0], &[7, 9, 0]], &device).expect("ins");
    // Seeded weights (the model's own init), so the figures below are the same every run.
    let net = cfg.init(&device, 0).expect("init").sasra.expect("sasra");
    let v = net.language_encoder.forward(&ins);
    let slam = net.slam_t.expect("slam-t");
    let pooled = |m: &[f32]| -> Vec<f32> {
        let t = Tensor::<3>::from_data(TensorData::new(m.to_vec(), [2, n * n, c]), &device);
        slam.forward(t, v.clone(), ins.pad_mask.clone())
            .mean_dim(1)
            .into_data()
            .try_to_vec::<f32>()
            .unwrap()
    };
    let base = pooled(&maps);
    (
        max_abs_diff(&base, &pooled(&mirror)),
        max_abs_diff(&base, &pooled(&turn)),
    )
}

/// The paper's Gaussian positional encoding depends on a token's distance from the agent only,
/// so SLAM-T's pooled output cannot tell a map from its mirror or its quarter turn; the
/// direction-aware option (`map_position = directional`) can.
#[test]
fn only_the_directional_map_encoding_tells_left_from_right() {
    let gaussian = tiny(ModelKind::Sasra);
    assert_eq!(gaussian.map_position, MapPosition::Gaussian);
    let (mirror, turn) = map_branch_symmetry(&gaussian);
    assert!(mirror < 1e-5 && turn < 1e-5, "{mirror} {turn}");

    let directional = ModelConfig {
        map_position: MapPosition::Directional,
        ..gaussian
    };
    let (mirror, turn) = map_branch_symmetry(&directional);
    assert!(mirror > 1e-4 && turn > 1e-4, "{mirror} {turn}");
}

/// The timer control: with its step encoding held, SASRA's first step is unchanged (step 0's
/// encoding either way) and its later ones differ; the same model's stepping without the hold
/// still equals its training forward (checked above). Models without the decoder's
/// transformer read no step encoding and do not change.
#[test]
fn holding_the_step_encoding_changes_sasra_after_its_first_step_only() {
    for (kind, ablation, changes) in [
        (ModelKind::Sasra, None, true),
        (ModelKind::Sasra, Some(Ablation::NoHad), false),
        (ModelKind::Cma, None, false),
    ] {
        let cfg = ModelConfig::preset(kind, ablation, Preset::Tiny).unwrap();
        let model = cfg.init(&backend::cpu(), 4).unwrap();
        let e = &three_episodes(&cfg)[..1];
        let free = logits_by_stepping_held(&model, e, false).remove(0);
        let held = logits_by_stepping_held(&model, e, true).remove(0);
        assert_eq!(free[0], held[0], "{kind:?} {ablation:?}: step 0");
        let later = max_abs_diff(free[1..].as_flattened(), held[1..].as_flattened());
        if changes {
            assert!(
                later > 1e-4,
                "{kind:?}: held clock changed nothing ({later})"
            );
        } else {
            assert_eq!(later, 0.0, "{kind:?} {ablation:?} has no clock");
        }
    }
}
