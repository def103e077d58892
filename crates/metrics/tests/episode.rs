//! Hand-computed episode metrics: each expected value follows from VLN-CE's formula by hand.

use sasra_metrics::{
    aggregate, episode_metrics, DtwMode, EpisodeMetrics, EpisodeTrace, MetricsConfig, MetricsError,
    Point,
};

/// A walk along -z in 0.25 m steps, `n` steps, with the goal `goal_z` metres down the axis.
fn straight(n: usize, goal_z: f64, stopped: bool) -> EpisodeTrace {
    let positions: Vec<Point> = (0..=n).map(|k| [0.0, 0.0, -0.25 * k as f64]).collect();
    let distance_to_goal_m = positions.iter().map(|p| (goal_z + p[2]).abs()).collect();
    EpisodeTrace {
        positions,
        distance_to_goal_m,
        stopped,
    }
}

fn metrics(trace: &EpisodeTrace, gt: &[Point], d0: f64) -> EpisodeMetrics {
    episode_metrics(trace, gt, d0, &MetricsConfig::default()).unwrap()
}

fn ends_at(distance: f64, stopped: bool) -> EpisodeTrace {
    EpisodeTrace {
        positions: vec![[0.0; 3], [0.0, 0.0, -0.25]],
        distance_to_goal_m: vec![distance + 0.25, distance],
        stopped,
    }
}

#[test]
fn straight_walk_has_its_length_and_steps() {
    // 8 steps of 0.25 m: TL = 2.0 m; STOP is the 9th action and leaves the position alone.
    let mut trace = straight(8, 4.0, true);
    trace.positions.push([0.0, 0.0, -2.0]);
    trace.distance_to_goal_m.push(2.0);
    let m = metrics(&trace, &trace.positions.clone(), 4.0);
    assert_eq!(m.path_length, 2.0);
    assert_eq!(m.steps_taken, 9.0);
    assert_eq!(m.distance_to_goal, 2.0);
    assert_eq!((m.success, m.spl), (1.0, 1.0));
}

#[test]
fn success_is_strictly_inside_three_metres() {
    assert_eq!(metrics(&ends_at(2.9, true), &[[0.0; 3]], 3.15).success, 1.0);
    assert_eq!(metrics(&ends_at(3.0, true), &[[0.0; 3]], 3.25).success, 0.0);
}

#[test]
fn never_stopping_is_a_failure_even_at_the_goal() {
    let m = metrics(&ends_at(0.5, false), &[[0.0; 3]], 0.75);
    assert_eq!(
        (m.success, m.spl, m.sdtw, m.oracle_success),
        (0.0, 0.0, 0.0, 1.0)
    );
}

#[test]
fn oracle_success_counts_a_pass_within_three_metres() {
    // Reaches 2.75 m at step 1, then walks away and stops at 4.0 m.
    let trace = EpisodeTrace {
        positions: vec![[0.0; 3], [0.0, 0.0, -0.25], [0.0, 0.0, 1.0]],
        distance_to_goal_m: vec![3.0, 2.75, 4.0],
        stopped: true,
    };
    let m = metrics(&trace, &[[0.0; 3]], 3.0);
    assert_eq!((m.oracle_success, m.success), (1.0, 0.0));
}

#[test]
fn oracle_success_counts_the_reset_position() {
    let trace = EpisodeTrace {
        positions: vec![[0.0; 3], [0.0, 0.0, 1.0]],
        distance_to_goal_m: vec![2.5, 3.5],
        stopped: false,
    };
    assert_eq!(metrics(&trace, &[[0.0; 3]], 2.5).oracle_success, 1.0);
}

#[test]
fn spl_divides_by_the_longer_of_d0_and_path_length() {
    // TL = 2.0 m. Longer than d0 = 1.5 m: SPL = 1.5 / 2.0. Shorter than d0 = 2.5: SPL = 1.
    let trace = straight(8, 2.5, true);
    assert_eq!(metrics(&trace, &[[0.0; 3]], 1.5).spl, 0.75);
    assert_eq!(metrics(&trace, &[[0.0; 3]], 2.5).spl, 1.0);
}

#[test]
fn ndtw_of_the_reference_path_is_one() {
    let trace = straight(6, 1.5, true);
    let m = metrics(&trace, &trace.positions.clone(), 1.5);
    assert_eq!((m.ndtw, m.sdtw), (1.0, 1.0));
}

#[test]
fn turns_add_no_point_to_ndtw() {
    // Two turns in place repeat [0, 0, 0]; the locations are still the start and one step.
    let trace = EpisodeTrace {
        positions: vec![[0.0; 3], [0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]],
        distance_to_goal_m: vec![1.0, 1.0, 1.0, 0.0],
        stopped: false,
    };
    let gt = [[0.0; 3], [1.0, 0.0, 0.0]];
    assert_eq!(metrics(&trace, &gt, 1.0).ndtw, 1.0);
}

#[test]
fn ndtw_of_a_parallel_path_by_hand() {
    // Agent 3 points 1 m beside a 3-point gt: DTW = 3 * 1.0, nDTW = exp(-3 / (3 * 3)).
    let gt: Vec<Point> = (0..3).map(|k| [0.0, 0.0, -(k as f64)]).collect();
    let agent: Vec<Point> = gt.iter().map(|p| [1.0, 0.0, p[2]]).collect();
    let trace = EpisodeTrace {
        positions: agent,
        distance_to_goal_m: vec![5.0; 3],
        stopped: true,
    };
    for dtw in [DtwMode::Exact, DtwMode::Fast { radius: 1 }] {
        let config = MetricsConfig {
            dtw,
            ..MetricsConfig::default()
        };
        let m = episode_metrics(&trace, &gt, 5.0, &config).unwrap();
        assert_eq!(m.ndtw, (-1.0f64 / 3.0).exp());
        assert_eq!(m.sdtw, 0.0);
    }
}

#[test]
fn a_single_position_episode_takes_no_steps() {
    let trace = EpisodeTrace {
        positions: vec![[0.0; 3]],
        distance_to_goal_m: vec![4.0],
        stopped: false,
    };
    let m = metrics(&trace, &[[0.0; 3], [0.0, 0.0, -3.0]], 4.0);
    // DTW = 0 + 3 (the start matched to both gt points): nDTW = exp(-3 / 6).
    assert_eq!(
        (m.steps_taken, m.path_length, m.ndtw),
        (0.0, 0.0, (-0.5f64).exp())
    );
}

#[test]
fn bad_inputs_are_errors() {
    let good = straight(2, 1.0, true);
    let config = MetricsConfig::default();
    let gt = [[0.0; 3]];
    let mut nan = good.clone();
    nan.positions[1][2] = f64::NAN;
    assert!(matches!(
        episode_metrics(&nan, &gt, 1.0, &config),
        Err(MetricsError::NonFinite {
            field: "positions",
            index: 1,
            ..
        })
    ));
    let mut short = good.clone();
    short.distance_to_goal_m.pop();
    assert!(matches!(
        episode_metrics(&short, &gt, 1.0, &config),
        Err(MetricsError::LengthMismatch {
            positions: 3,
            distances: 2
        })
    ));
    let mut inf = good.clone();
    inf.distance_to_goal_m[0] = f64::INFINITY;
    assert!(matches!(
        episode_metrics(&inf, &gt, 1.0, &config),
        Err(MetricsError::NonFinite { .. })
    ));
    let empty = EpisodeTrace {
        positions: vec![],
        distance_to_goal_m: vec![],
        stopped: true,
    };
    assert_eq!(
        episode_metrics(&empty, &gt, 1.0, &config),
        Err(MetricsError::EmptyTrace)
    );
    assert_eq!(
        episode_metrics(&good, &[], 1.0, &config),
        Err(MetricsError::EmptyGroundTruth)
    );
    assert!(matches!(
        episode_metrics(&good, &gt, 0.0, &config),
        Err(MetricsError::InvalidStartDistance { .. })
    ));
    let bad_radius = MetricsConfig {
        success_distance_m: f64::NAN,
        ..config
    };
    assert!(matches!(
        episode_metrics(&good, &gt, 1.0, &bad_radius),
        Err(MetricsError::InvalidSuccessDistance { .. })
    ));
}

#[test]
fn metrics_serialise_under_vlnce_keys_in_order() {
    let m = metrics(&straight(8, 2.5, true), &[[0.0; 3]], 2.5);
    let json = serde_json::to_string(&m).unwrap();
    let keys = [
        "distance_to_goal",
        "success",
        "spl",
        "ndtw",
        "sdtw",
        "path_length",
        "oracle_success",
        "steps_taken",
    ];
    let positions: Vec<usize> = keys
        .iter()
        .map(|k| json.find(&format!("\"{k}\"")).unwrap())
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{json}");
    assert!(json.contains("\"steps_taken\":8.0"), "{json}");
}

#[test]
fn aggregate_means_every_key_and_counts_episodes() {
    let a = metrics(&straight(8, 2.5, true), &[[0.0; 3]], 2.5);
    let b = metrics(&ends_at(3.0, true), &[[0.0; 3]], 3.25);
    let mean = aggregate(&[a, b]).unwrap();
    assert_eq!(mean.mean.success, 0.5);
    assert_eq!(mean.mean.steps_taken, 4.5);
    assert_eq!(mean.mean.path_length, (2.0 + 0.25) / 2.0);
    assert_eq!(mean.num_episodes, 2);
    let json = serde_json::to_string(&mean).unwrap();
    assert!(json.starts_with("{\"distance_to_goal\":") && json.ends_with("\"num_episodes\":2}"));
    assert_eq!(aggregate(&[]), Err(MetricsError::NoEpisodes));
}

#[test]
fn every_dtw_mode_gives_one_on_the_reference_path() {
    let trace = straight(12, 3.0, true);
    for dtw in [
        DtwMode::Exact,
        DtwMode::Fast { radius: 1 },
        DtwMode::FastCompiled { radius: 1 },
    ] {
        let config = MetricsConfig {
            dtw,
            ..MetricsConfig::default()
        };
        let m = episode_metrics(&trace, &trace.positions.clone(), 3.0, &config).unwrap();
        assert_eq!(m.ndtw, 1.0, "{dtw:?}");
    }
}

#[test]
fn config_reads_from_json_with_defaults() {
    let config: MetricsConfig =
        serde_json::from_str(r#"{"dtw": {"fast_compiled": {"radius": 2}}}"#).unwrap();
    assert_eq!(config.success_distance_m, 3.0);
    assert_eq!(config.dtw, DtwMode::FastCompiled { radius: 2 });
    assert!(serde_json::from_str::<MetricsConfig>(r#"{"succes_distance_m": 3.0}"#).is_err());
}
