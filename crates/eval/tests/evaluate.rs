//! `evaluate` end to end on a tiny split built here: the oracle succeeds, the blind baselines
//! mostly do not, the files have VLN-CE's shape, and errors name what is wrong.

mod common;

use common::{fixture, no_progress, read};
use sasra_eval::{evaluate, AgentKind, EPISODES_FILE, PREDICTIONS_FILE, STATS_FILE};
use serde_json::Value;
use std::collections::BTreeSet;

const SEED: u64 = 7;

#[test]
fn oracle_succeeds_and_baselines_mostly_fail() {
    let fx = fixture(2, 4);
    let n = fx.episodes.len();
    let oracle = evaluate(&fx.options(AgentKind::Oracle, SEED, "oracle"), &no_progress).unwrap();
    let random = evaluate(&fx.options(AgentKind::Random, SEED, "random"), &no_progress).unwrap();
    let forward = evaluate(&fx.options(AgentKind::Forward, SEED, "fwd"), &no_progress).unwrap();
    for (name, s) in [
        ("oracle", &oracle),
        ("random", &random),
        ("forward", &forward),
    ] {
        eprintln!("{name} ({n} episodes, seed {SEED}): {s:?}");
    }
    assert_eq!(oracle.num_episodes, n);
    assert_eq!(oracle.mean.success, 1.0);
    assert!(oracle.mean.spl > 0.9, "{oracle:?}");
    assert!(oracle.mean.ndtw > 0.8, "{oracle:?}");
    assert!(oracle.mean.distance_to_goal < 0.5, "{oracle:?}");
    assert!(random.mean.success <= 0.25, "{random:?}");
    assert!(forward.mean.success <= 0.5, "{forward:?}");
    assert!(random.mean.ndtw < oracle.mean.ndtw && forward.mean.ndtw < oracle.mean.ndtw);
}

#[test]
fn files_have_vlnce_keys_and_one_entry_per_episode() {
    let fx = fixture(2, 3);
    let opts = fx.options(AgentKind::Forward, SEED, "out");
    let stats = evaluate(&opts, &no_progress).unwrap();
    let json: Value = serde_json::from_slice(&read(&opts.out_dir.join(STATS_FILE))).unwrap();
    let keys: BTreeSet<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    let expected = [
        "distance_to_goal",
        "success",
        "spl",
        "ndtw",
        "sdtw",
        "path_length",
        "oracle_success",
        "steps_taken",
        "num_episodes",
    ];
    assert_eq!(keys, expected.into_iter().collect());
    assert_eq!(json["num_episodes"], fx.episodes.len());

    let text = String::from_utf8(read(&opts.out_dir.join(EPISODES_FILE))).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let ids: Vec<u64> = lines
        .iter()
        .map(|l| l["episode_id"].as_u64().unwrap())
        .collect();
    let mut sorted = ids.clone();
    sorted.sort_unstable();
    assert_eq!(ids, sorted);
    assert_eq!(ids.len(), fx.episodes.len());

    let preds: Value = serde_json::from_slice(&read(&opts.out_dir.join(PREDICTIONS_FILE))).unwrap();
    let preds = preds.as_object().unwrap();
    assert_eq!(preds.len(), fx.episodes.len());
    for line in &lines {
        let steps = preds[&line["episode_id"].to_string()].as_array().unwrap();
        let actions = line["actions"].as_array().unwrap();
        assert_eq!(
            steps.len(),
            actions.len() + 1,
            "one entry after reset, one per action"
        );
        assert_eq!(
            line["steps_taken"].as_f64().unwrap() as usize,
            actions.len()
        );
        assert_eq!(
            actions.last().unwrap(),
            0,
            "the forward agent ends with STOP"
        );
        assert_eq!(steps.last().unwrap()["stop"], true);
        assert!(steps[..steps.len() - 1].iter().all(|s| s["stop"] == false));
        assert_eq!(steps[0]["position"].as_array().unwrap().len(), 3);
        assert!(steps[0]["heading"].is_f64());
    }
    assert!(
        stats.mean.steps_taken >= 38.0,
        "37 forwards and a STOP at least: {stats:?}"
    );
}

#[test]
fn rendering_every_sensor_changes_no_result() {
    let fx = fixture(1, 3);
    let blind = evaluate(&fx.options(AgentKind::Random, SEED, "blind"), &no_progress).unwrap();
    let seeing = sasra_eval::EvalOptions {
        render_all: true,
        ..fx.options(AgentKind::Random, SEED, "seeing")
    };
    assert_eq!(evaluate(&seeing, &no_progress).unwrap(), blind);
    assert_eq!(
        read(
            &fx.options(AgentKind::Random, SEED, "blind")
                .out_dir
                .join(EPISODES_FILE)
        ),
        read(&seeing.out_dir.join(EPISODES_FILE))
    );
}

#[test]
fn missing_scene_names_the_scene_and_the_episode() {
    let fx = fixture(1, 2);
    let mut episodes = fx.episodes.clone();
    episodes[1].scene_id = "house_9/house.json".into();
    let id = episodes[1].episode_id;
    fx.write_split(episodes);
    let err = evaluate(&fx.options(AgentKind::Oracle, SEED, "out"), &no_progress)
        .unwrap_err()
        .to_string();
    assert!(err.contains("house_9/house.json"), "{err}");
    assert!(err.contains(&format!("episode {id}")), "{err}");
}

#[test]
fn missing_ground_truth_names_the_file() {
    let fx = fixture(1, 1);
    std::fs::remove_file(fx.dir.path().join("val_tiny_gt.json.gz")).unwrap();
    let err = evaluate(&fx.options(AgentKind::Oracle, SEED, "out"), &no_progress)
        .unwrap_err()
        .to_string();
    assert!(err.contains("val_tiny_gt.json.gz"), "{err}");
}

#[test]
fn episode_without_goals_is_an_error_naming_it() {
    let fx = fixture(1, 1);
    let mut ep = fx.episodes[0].clone();
    ep.goals = None;
    let err = sasra_eval::episode_spec(&ep).unwrap_err().to_string();
    assert!(err.contains(&format!("episode {}", ep.episode_id)), "{err}");
    let spec = sasra_eval::episode_spec(&fx.episodes[0]).unwrap();
    let goal = fx.episodes[0].goals.as_ref().unwrap()[0].position;
    assert_eq!(spec.goal.as_dvec3().to_array(), goal);
}

/// Release throughput of the oracle, and the baselines on a larger split:
/// `cargo test --release -p sasra-eval --test evaluate -- --ignored --nocapture`.
#[test]
#[ignore]
fn oracle_throughput() {
    let fx = fixture(4, 25);
    let t = std::time::Instant::now();
    let s = evaluate(&fx.options(AgentKind::Oracle, SEED, "out"), &no_progress).unwrap();
    let secs = t.elapsed().as_secs_f64();
    eprintln!(
        "oracle: {} episodes in {secs:.2} s ({:.1} episodes/s, {} threads, scene loading \
         included): {s:?}",
        s.num_episodes,
        s.num_episodes as f64 / secs,
        rayon::current_num_threads()
    );
    for agent in [AgentKind::Random, AgentKind::Forward] {
        let s = evaluate(&fx.options(agent, SEED, agent.name()), &no_progress).unwrap();
        eprintln!("{}: {s:?}", agent.name());
    }
}
