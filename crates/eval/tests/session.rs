//! A split stepped from outside ([`Stepper`]): the oracle's actions taken one at a time give
//! the same `episodes.jsonl` lines as `evaluate` with the oracle agent, and the refusals name
//! what is wrong.

mod common;

use common::{fixture, no_progress};
use sasra_env::{Action, EnvConfig, SensorSet};
use sasra_eval::{evaluate, read_episodes, AgentKind, EvalError, OpenSplit, Stepper};
use sasra_eval::{EPISODES_FILE, STATS_FILE};
use sasra_metrics::MetricsConfig;
use std::sync::Arc;

fn open(fx: &common::Fixture) -> Arc<OpenSplit> {
    Arc::new(
        OpenSplit::open(
            &fx.split(),
            None,
            &fx.scenes(),
            EnvConfig::default(),
            MetricsConfig::default(),
        )
        .unwrap(),
    )
}

#[test]
fn the_oracle_stepped_from_outside_gives_the_evaluators_lines() {
    let fx = fixture(2, 3);
    let opts = fx.options(AgentKind::Oracle, 0, "oracle");
    evaluate(&opts, &no_progress).unwrap();
    let expected = read_episodes(&opts.out_dir.join(EPISODES_FILE)).unwrap();

    let split = open(&fx);
    let mut lines = Vec::new();
    for index in 0..split.episodes().len() {
        let mut s = Stepper::start(&split, index, SensorSet::NONE).unwrap();
        assert_eq!(s.progress(), {
            let d0 = split.episodes()[index].file_geodesic_m.unwrap();
            (d0 - f64::from(s.distance_to_goal_m())) / d0
        });
        while !s.done() {
            let action = s.observations().expert_action;
            s.step(action).unwrap();
        }
        lines.push(s.line().unwrap());
    }
    // The evaluator writes lines in episode-id order; the fixture's file order is the same.
    assert_eq!(lines, expected);
    assert!(lines.iter().all(|l| l.metrics.success == 1.0));
    assert!(opts.out_dir.join(STATS_FILE).is_file());
}

#[test]
fn a_finished_episode_refuses_another_step_and_mid_episode_metrics_need_stop() {
    let fx = fixture(1, 1);
    let split = open(&fx);
    let mut s = Stepper::start(&split, 0, SensorSet::NONE).unwrap();
    s.step(Action::MoveForward).unwrap();
    let m = s.metrics().unwrap();
    assert_eq!((m.success, m.steps_taken), (0.0, 1.0));
    s.step(Action::Stop).unwrap();
    assert!(s.done());
    let err = s.step(Action::MoveForward).unwrap_err();
    assert!(
        matches!(err, EvalError::Env { episode_id, .. } if episode_id == 1),
        "{err}"
    );
    let past = Stepper::start(&split, 1, SensorSet::NONE).unwrap_err();
    assert!(past.to_string().contains("val_tiny"), "{past}");
}

#[test]
fn a_missing_scene_is_named_when_its_episode_starts() {
    let fx = fixture(1, 1);
    std::fs::remove_dir_all(fx.scenes()).unwrap();
    let split = open(&fx);
    let err = Stepper::start(&split, 0, SensorSet::NONE).unwrap_err();
    assert!(err.to_string().contains("house_0"), "{err}");
}
