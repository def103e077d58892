//! DAgger's collection executes and labels the right actions: with beta = 1 it is the
//! teacher-forcing trajectory, byte for byte; with beta = 0 it executes the policy's sampled
//! actions and labels every step with the expert's action from where the agent then stands.
//! A collection that swapped the two (executing the expert, labelling with the policy) fails
//! both halves.

use sasra_agent::{collect_episode, env_config_for, map_config_for};
use sasra_data::read_dataset;
use sasra_env::{Action, Env, EnvConfig, EpisodeSpec, World};
use sasra_episodes::{generate_benchmark, Preset as BenchPreset};
use sasra_eval::{episode_spec, load_worlds};
use sasra_map::MapConfig;
use sasra_model::{backend, Backbones, ModelConfig, ModelKind, Preset};
use sasra_protocol::collect_dagger_episode;
use sasra_scene::Rng;
use std::sync::Arc;

struct Setup {
    _dir: tempfile::TempDir,
    specs: Vec<EpisodeSpec>,
    worlds: std::collections::BTreeMap<String, Arc<World>>,
    env: EnvConfig,
}

fn setup(model: &ModelConfig) -> Setup {
    let dir = tempfile::tempdir().unwrap();
    generate_benchmark(&BenchPreset::Tiny.config(), 0, dir.path(), &|_, _, _| {}).unwrap();
    let data = read_dataset(&dir.path().join("train/train.json.gz")).unwrap();
    let specs: Vec<EpisodeSpec> = data
        .episodes
        .iter()
        .take(3)
        .map(|e| episode_spec(e).unwrap())
        .collect();
    let env = env_config_for(model, &EnvConfig::default());
    let refs: Vec<&EpisodeSpec> = specs.iter().collect();
    let worlds = load_worlds(&refs, &dir.path().join("scenes"), &env).unwrap();
    Setup {
        _dir: dir,
        specs,
        worlds,
        env,
    }
}

#[test]
fn beta_one_is_teacher_forcing_and_beta_zero_executes_the_policy_labelled_by_the_expert() {
    let cfg = ModelConfig::preset(ModelKind::Sasra, None, Preset::Tiny).unwrap();
    let model = cfg.init(&backend::cpu(), 3).unwrap();
    let backbones = Backbones::new(&cfg, &backend::cpu(), 3).unwrap();
    let map = map_config_for(&cfg, &MapConfig::default()).unwrap();
    let s = setup(&cfg);
    let mut disagreements = 0;
    for spec in &s.specs {
        let world = &s.worlds[&spec.scene_id];
        let expert = collect_episode(world, &s.env, spec, &cfg, &map, &backbones).unwrap();
        let mut rng = Rng::new(spec.episode_id);
        let beta_one =
            collect_dagger_episode(world, &s.env, spec, &model, &map, &backbones, 1.0, &mut rng)
                .unwrap();
        assert_eq!(
            beta_one, expert,
            "episode {}: beta = 1 is not the teacher-forcing trajectory",
            spec.episode_id
        );

        let mut rng = Rng::new(spec.episode_id);
        let policy =
            collect_dagger_episode(world, &s.env, spec, &model, &map, &backbones, 0.0, &mut rng)
                .unwrap();
        // The actions executed: prev_actions[t + 1] = 1 + the action taken at step t.
        let executed: Vec<u8> = policy.prev_actions[1..].iter().map(|p| p - 1).collect();
        assert_eq!(
            policy.prev_actions[0], 0,
            "the first step follows no action"
        );
        // Replay them: at every step the label is the expert's action from where the agent
        // stands after the policy's own actions.
        let mut env = Env::new(Arc::clone(world), s.env.clone());
        let mut obs = env.reset(spec).unwrap();
        for (t, &label) in policy.expert_actions.iter().enumerate() {
            assert_eq!(
                obs.expert_action.index() as u8,
                label,
                "episode {} step {t}: the label is not the expert's action from the agent's place",
                spec.episode_id
            );
            let Some(&a) = executed.get(t) else { break };
            disagreements += usize::from(a != label);
            let next = env.step(Action::from_index(a as usize).unwrap()).unwrap();
            obs = next.observations;
        }
    }
    // An untrained policy's samples differ from the expert somewhere: were the executed actions
    // the labels (expert and policy swapped), there would be no disagreement at all.
    assert!(
        disagreements > 0,
        "beta = 0 executed the expert's actions in every step"
    );
}
