//! Golden values from the real fastdtw 0.3.4 (pure Python) and VLN-CE's measure formulas.
//!
//! Regenerate with:
//!
//! ```sh
//! python3 -m venv /tmp/mvenv && /tmp/mvenv/bin/pip install numpy cython setuptools
//! pip download fastdtw==0.3.4 --no-deps --no-binary :all: -d /tmp/fdtw && cd /tmp/fdtw
//! tar xzf fastdtw-0.3.4.tar.gz && cd fastdtw-0.3.4
//! /tmp/mvenv/bin/python setup.py build_ext --inplace   # the compiled _fastdtw module
//! PYTHONPATH=$PWD /tmp/mvenv/bin/python /work/main/tools/metrics_reference.py \
//!     > /work/main/crates/metrics/tests/data/reference.json
//! ```
//!
//! `fast_r*` come from the pure-Python `fastdtw.fastdtw`, `compiled` from `fastdtw._fastdtw`.

use sasra_metrics::{
    dtw_with_path, episode_metrics, fastdtw, fastdtw_compiled_with_path, fastdtw_with_path,
    DtwResult, EpisodeMetrics, EpisodeTrace, MetricsConfig, MetricsError, Point,
};
use serde::Deserialize;

/// numpy's `norm` and our `mul_add` chain agree bit for bit on an FMA machine; this leaves room
/// for a BLAS that sums without FMA.
const REL_TOL: f64 = 1e-12;

#[derive(Deserialize)]
struct Reference {
    fastdtw_module: String,
    compiled_module: Option<String>,
    dtw: Vec<DtwCase>,
    episodes: Vec<EpisodeCase>,
}

#[derive(Deserialize)]
struct DtwCase {
    name: String,
    x: Vec<Point>,
    y: Vec<Point>,
    exact: Outcome,
    fast_r0: Outcome,
    fast_r1: Outcome,
    fast_r2: Outcome,
    fast_r3: Outcome,
    compiled: Option<Compiled>,
}

#[derive(Deserialize)]
struct Compiled {
    r1: Outcome,
    r2: Outcome,
    r3: Outcome,
}

#[derive(Deserialize)]
struct Outcome {
    distance: Option<f64>,
    path: Option<Vec<(usize, usize)>>,
    error: Option<String>,
}

#[derive(Deserialize)]
struct EpisodeCase {
    name: String,
    positions: Vec<Point>,
    distance_to_goal_m: Vec<f64>,
    stopped: bool,
    gt_locations: Vec<Point>,
    d0: f64,
    expected: EpisodeMetrics,
}

fn reference() -> Reference {
    let text = include_str!("data/reference.json");
    serde_json::from_str(text).expect("tests/data/reference.json parses")
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= REL_TOL * want.abs().max(1.0)
}

fn check(name: &str, what: &str, got: Result<DtwResult, MetricsError>, want: &Outcome) {
    match (got, want.distance) {
        (Ok(got), Some(distance)) => {
            assert!(
                close(got.distance, distance),
                "{name} {what}: {} vs {distance}",
                got.distance
            );
            if let Some(path) = &want.path {
                assert_eq!(&got.path, path, "{name} {what}: path");
            }
        }
        (Err(MetricsError::Unreachable { .. }), None) => {
            assert_eq!(want.error.as_deref(), Some("IndexError"), "{name} {what}");
        }
        (got, _) => panic!("{name} {what}: got {got:?}, python says {:?}", want.error),
    }
}

#[test]
fn reference_is_the_pure_python_fastdtw() {
    assert_eq!(reference().fastdtw_module, "fastdtw.fastdtw");
}

#[test]
fn exact_dtw_matches_fastdtw_dtw() {
    for case in reference().dtw {
        check(
            &case.name,
            "exact",
            dtw_with_path(&case.x, &case.y),
            &case.exact,
        );
    }
}

#[test]
fn fastdtw_matches_python_for_radius_0_to_3() {
    for case in reference().dtw {
        let outcomes = [&case.fast_r0, &case.fast_r1, &case.fast_r2, &case.fast_r3];
        for (radius, want) in outcomes.into_iter().enumerate() {
            let got = fastdtw_with_path(&case.x, &case.y, radius);
            check(&case.name, &format!("radius {radius}"), got, want);
        }
    }
}

#[test]
fn compiled_port_matches_fastdtw_extension() {
    let reference = reference();
    assert_eq!(
        reference.compiled_module.as_deref(),
        Some("fastdtw._fastdtw")
    );
    for case in reference.dtw {
        let compiled = case
            .compiled
            .expect("reference.json was made with the extension built");
        for (radius, want) in [(1, &compiled.r1), (2, &compiled.r2), (3, &compiled.r3)] {
            let got = fastdtw_compiled_with_path(&case.x, &case.y, radius);
            check(&case.name, &format!("compiled radius {radius}"), got, want);
        }
    }
}

#[test]
fn the_two_fastdtw_modules_disagree_on_some_cases() {
    let differ = reference()
        .dtw
        .iter()
        .filter_map(|c| Some((c.fast_r1.distance?, c.compiled.as_ref()?.r1.distance?)))
        .filter(|(python, compiled)| python != compiled)
        .count();
    assert!(
        differ >= 3,
        "only {differ} cases where the modules disagree at radius 1"
    );
}

#[test]
fn some_cases_show_fastdtw_is_not_exact() {
    let differ = reference()
        .dtw
        .iter()
        .filter(|c| {
            c.fast_r1
                .distance
                .zip(c.exact.distance)
                .is_some_and(|(f, e)| f > e + 1e-9)
        })
        .inspect(|c| {
            let got = fastdtw(&c.x, &c.y, 1).unwrap();
            assert!(close(got, c.fast_r1.distance.unwrap()), "{}", c.name);
        })
        .count();
    assert!(
        differ >= 5,
        "only {differ} cases where radius 1 is worse than exact"
    );
}

#[test]
fn episodes_match_vlnce_measures() {
    for case in reference().episodes {
        let trace = EpisodeTrace {
            positions: case.positions,
            distance_to_goal_m: case.distance_to_goal_m,
            stopped: case.stopped,
        };
        let got = episode_metrics(
            &trace,
            &case.gt_locations,
            case.d0,
            &MetricsConfig::default(),
        )
        .unwrap();
        let want = case.expected;
        let pairs = [
            (
                got.distance_to_goal,
                want.distance_to_goal,
                "distance_to_goal",
            ),
            (got.success, want.success, "success"),
            (got.spl, want.spl, "spl"),
            (got.ndtw, want.ndtw, "ndtw"),
            (got.sdtw, want.sdtw, "sdtw"),
            (got.path_length, want.path_length, "path_length"),
            (got.oracle_success, want.oracle_success, "oracle_success"),
            (got.steps_taken, want.steps_taken, "steps_taken"),
        ];
        for (g, w, key) in pairs {
            assert!(close(g, w), "{} {key}: {g} vs {w}", case.name);
        }
    }
}
