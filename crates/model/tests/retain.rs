//! Stepping a batch of agents and dropping each as its episode ends gives every agent the
//! logits it gets when stepped alone, for every model kind, whole or in chunks.

mod common;

use common::{episode, max_abs_diff, tiny};
use sasra_model::{
    backend, Ablation, EpisodeData, FrameFeatures, Model, ModelConfig, ModelKind, Preset,
    SplitMix64,
};

/// Episodes of 6, 3 and 4 steps: the middle agent is dropped first, then the last.
fn episodes(cfg: &ModelConfig) -> Vec<EpisodeData> {
    let mut rng = SplitMix64::new(21);
    vec![
        episode(cfg, vec![5, 9, 33, 7, 0], vec![1, 1, 2, 1, 3, 0], &mut rng),
        episode(cfg, vec![12, 4], vec![2, 1, 0], &mut rng),
        episode(cfg, vec![8, 8, 8, 20, 21, 6], vec![1, 3, 3, 0], &mut rng),
    ]
}

fn map_of(model: &Model, e: &EpisodeData, t: usize) -> Vec<f32> {
    let per_map = model.config().map_tokens() * model.config().map_channels;
    if e.maps.is_empty() {
        return Vec::new();
    }
    e.maps[t * per_map..(t + 1) * per_map].to_vec()
}

fn alone(model: &Model, e: &EpisodeData) -> Vec<[f32; 4]> {
    let mut state = model.begin(&[&e.instruction]).expect("begin");
    (0..e.steps())
        .map(|t| {
            let map = map_of(model, e, t);
            model
                .step(&mut state, &e.features.frame(t), &map, &[e.prev_actions[t]])
                .expect("step")[0]
        })
        .collect()
}

/// Steps all episodes together, dropping each after its last step: logits per episode.
fn together(model: &Model, episodes: &[EpisodeData]) -> Vec<Vec<[f32; 4]>> {
    let ins: Vec<&[u32]> = episodes.iter().map(|e| e.instruction.as_slice()).collect();
    let mut state = model.begin(&ins).expect("begin");
    let mut live: Vec<usize> = (0..episodes.len()).collect();
    let mut out = vec![Vec::new(); episodes.len()];
    for t in 0.. {
        let rows: Vec<usize> = (0..live.len())
            .filter(|&r| episodes[live[r]].steps() > t)
            .collect();
        if rows.is_empty() {
            break;
        }
        state.retain(&rows).expect("retain");
        live = rows.iter().map(|&r| live[r]).collect();
        assert_eq!(state.agents(), live.len());
        let feats = FrameFeatures::concat(
            &live
                .iter()
                .map(|&i| episodes[i].features.frame(t))
                .collect::<Vec<_>>(),
        );
        let maps: Vec<f32> = live
            .iter()
            .flat_map(|&i| map_of(model, &episodes[i], t))
            .collect();
        let prev: Vec<u8> = live.iter().map(|&i| episodes[i].prev_actions[t]).collect();
        let logits = model.step(&mut state, &feats, &maps, &prev).expect("step");
        for (&i, l) in live.iter().zip(logits) {
            out[i].push(l);
        }
    }
    out
}

#[test]
fn dropping_finished_agents_keeps_the_others_logits() {
    let device = backend::cpu();
    let mut configs: Vec<ModelConfig> = ModelKind::ALL.iter().map(|&k| tiny(k)).collect();
    for ab in [Ablation::NoSm, Ablation::NoHad] {
        configs
            .push(ModelConfig::preset(ModelKind::Sasra, Some(ab), Preset::Tiny).expect("ablation"));
    }
    let mut two_layers = tiny(ModelKind::Sasra);
    two_layers.decoder_layers = 2;
    configs.push(two_layers);
    // A step runs its state-independent branches `branch_chunk` agents at a time.
    for kind in [ModelKind::Sasra, ModelKind::CmaSm] {
        let mut chunked = tiny(kind);
        chunked.branch_chunk = 2;
        configs.push(chunked);
    }
    for cfg in configs {
        let model = cfg.init(&device, 7).expect("init");
        let episodes = episodes(&cfg);
        let batched = together(&model, &episodes);
        for (b, e) in episodes.iter().enumerate() {
            let single = alone(&model, e);
            assert_eq!(batched[b].len(), e.steps());
            for (t, (x, y)) in batched[b].iter().zip(&single).enumerate() {
                assert!(
                    max_abs_diff(x, y) < 1e-4,
                    "{} {:?}: episode {b} step {t}: {x:?} vs {y:?}",
                    cfg.kind.name(),
                    cfg.ablation
                );
            }
        }
    }
}

#[test]
fn retain_refuses_rows_the_state_does_not_hold() {
    let cfg = tiny(ModelKind::Sasra);
    let model = cfg.init(&backend::cpu(), 1).expect("init");
    let mut state = model.begin(&[&[4, 5], &[6], &[7, 8, 9]]).expect("begin");
    for rows in [&[][..], &[1, 0], &[0, 0], &[2, 3]] {
        let err = state.retain(rows).expect_err("refused").to_string();
        assert!(err.contains("rows"), "{rows:?}: {err}");
    }
    assert_eq!(state.agents(), 3);
    state.retain(&[0, 2]).expect("retain");
    assert_eq!(state.agents(), 2);
}
