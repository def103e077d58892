//! Each model learns a small task: on 4 synthetic episodes whose expert actions are a function
//! of the instruction and the step index, training drives the loss far down and greedy stepping
//! reproduces the expert's actions.

mod common;

use common::{episode, tiny};
use sasra_model::{
    backend, Ablation, EpisodeData, ModelConfig, ModelKind, Preset, SplitMix64, Trainer,
    TrainerConfig,
};

fn task(cfg: &ModelConfig) -> Vec<EpisodeData> {
    let mut rng = SplitMix64::new(21);
    vec![
        episode(cfg, vec![10, 11, 12], vec![1, 1, 2, 1, 1, 0], &mut rng),
        episode(cfg, vec![20, 21], vec![3, 1, 1, 3, 1, 0], &mut rng),
        episode(cfg, vec![30, 31, 32, 33], vec![2, 2, 1, 1, 0], &mut rng),
        episode(cfg, vec![40], vec![1, 3, 1, 2, 1, 1, 0], &mut rng),
    ]
}

fn learns(mut cfg: ModelConfig) {
    cfg.map_tokens_per_side = 10;
    cfg.gpe_width_cells = 10.0;
    let episodes = task(&cfg);
    let train_cfg = TrainerConfig {
        lr: 3e-3,
        ..TrainerConfig::default()
    };
    let mut trainer = Trainer::new(&cfg, train_cfg, &backend::train_device(), 7).expect("trainer");
    let first = trainer.train_step(&episodes).expect("step");
    let mut last = first;
    for _ in 0..400 {
        last = trainer.train_step(&episodes).expect("step");
        if last < 0.005 * first {
            break;
        }
    }
    let name = format!("{} {:?}", cfg.kind.name(), cfg.ablation);
    assert!(last < 0.2 * first, "{name}: loss {first} -> {last}");
    let model = trainer.inference_model();
    let per_map = cfg.map_tokens() * cfg.map_channels;
    for (i, e) in episodes.iter().enumerate() {
        let mut state = model.begin(&[&e.instruction]).expect("begin");
        let mut prev = 0u8;
        let mut actions = Vec::new();
        for t in 0..e.steps() {
            let logits = model
                .step(
                    &mut state,
                    &e.features.frame(t),
                    &e.maps[t * per_map..(t + 1) * per_map],
                    &[prev],
                )
                .expect("step")[0];
            let a = (0..4)
                .max_by(|&x, &y| logits[x].total_cmp(&logits[y]))
                .unwrap_or(0) as u8;
            actions.push(a);
            prev = a + 1;
        }
        assert_eq!(
            actions, e.expert_actions,
            "{name}: episode {i} (loss {first} -> {last})"
        );
    }
}

#[test]
fn sasra_learns() {
    learns(tiny(ModelKind::Sasra));
}

#[test]
fn sasra_no_had_learns() {
    learns(
        ModelConfig::preset(ModelKind::Sasra, Some(Ablation::NoHad), Preset::Tiny).expect("cfg"),
    );
}

#[test]
fn sasra_no_sm_learns() {
    learns(ModelConfig::preset(ModelKind::Sasra, Some(Ablation::NoSm), Preset::Tiny).expect("cfg"));
}

#[test]
fn seq2seq_learns() {
    learns(tiny(ModelKind::Seq2Seq));
}

#[test]
fn cma_learns() {
    learns(tiny(ModelKind::Cma));
}

#[test]
fn seq2seq_sm_learns() {
    learns(tiny(ModelKind::Seq2SeqSm));
}

#[test]
fn cma_sm_learns() {
    learns(tiny(ModelKind::CmaSm));
}

#[test]
fn cma_with_the_progress_monitor_learns() {
    learns(ModelConfig {
        progress_monitor: true,
        ..tiny(ModelKind::Cma)
    });
}
