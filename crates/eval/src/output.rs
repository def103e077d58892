//! What an evaluation writes: VLN-CE's stats JSON, one line per episode, and the leaderboard
//! predictions. Every final file is written beside its name and renamed over it.

use glam::{DQuat, DVec3};
use sasra_env::EpisodeRecord;
use sasra_metrics::{Aggregate, EpisodeMetrics};
use sasra_scene::Pose;
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::EvalError;

/// The aggregate under VLN-CE's keys, `json.dump(stats, f, indent=4)` style.
pub const STATS_FILE: &str = "stats.json";
/// One [`EpisodeLine`] per line, sorted by episode id.
pub const EPISODES_FILE: &str = "episodes.jsonl";
/// The leaderboard's `{episode_id: [{position, heading, stop}, ...]}`.
pub const PREDICTIONS_FILE: &str = "predictions.json";

/// One episode's results: its id, every VLN-CE metric (one JSON key each, as
/// [`EpisodeMetrics`] declares them), and the actions it took (Habitat's indices, STOP = 0 ...
/// TURN_RIGHT = 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeLine {
    pub episode_id: u64,
    #[serde(flatten)]
    pub metrics: EpisodeMetrics,
    pub actions: Vec<u8>,
}

/// The evaluated episodes of a finished evaluation's `episodes.jsonl`, in file order.
///
/// # Errors
/// [`EvalError::Io`] when it cannot be read, [`EvalError::EpisodeLine`] naming the first line
/// that is not an episode.
pub fn read_episodes(path: &std::path::Path) -> Result<Vec<EpisodeLine>, crate::EvalError> {
    let text = std::fs::read_to_string(path).map_err(crate::EvalError::io(path))?;
    text.lines()
        .enumerate()
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| crate::EvalError::EpisodeLine {
                path: path.to_path_buf(),
                line: i + 1,
                problem: e.to_string(),
            })
        })
        .collect()
}

impl EpisodeLine {
    pub fn new(episode_id: u64, m: &EpisodeMetrics, record: &EpisodeRecord) -> EpisodeLine {
        EpisodeLine {
            episode_id,
            metrics: *m,
            actions: record.actions.iter().map(|a| a.index() as u8).collect(),
        }
    }
}

/// One entry of the leaderboard predictions: VLN-CE's `VLNCEInferenceEnv.get_info`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictionStep {
    pub position: [f64; 3],
    /// Radians, [`heading_rad`].
    pub heading: f64,
    /// `task.is_stop_called`: true only on the entry after STOP.
    pub stop: bool,
}

/// The predictions of an episode as VLN-CE's inference writes them: one entry after reset,
/// then one after every action.
pub fn predictions(record: &EpisodeRecord) -> Vec<PredictionStep> {
    let last = record.poses.len() - 1;
    record
        .poses
        .iter()
        .enumerate()
        .map(|(i, pose)| PredictionStep {
            position: pose.position.as_dvec3().to_array(),
            heading: heading_rad(pose),
            stop: record.stopped && i == last,
        })
        .collect()
}

/// habitat's heading: `heading_vector = quaternion_rotate_vector(rotation.inverse(), [0, 0,
/// -1])`, then `cartesian_to_polar(-heading_vector[2], heading_vector[0])[1]`, i.e.
/// `atan2(v[0], -v[2])`. For a turn about +y it is the yaw, left positive.
///
/// ```
/// use sasra_scene::Pose;
/// let pose = Pose::from_yaw(glam::Vec3::ZERO, 0.5);
/// assert!((sasra_eval::heading_rad(&pose) - 0.5).abs() < 1e-6);
/// ```
pub fn heading_rad(pose: &Pose) -> f64 {
    let q = pose.rotation;
    let q = DQuat::from_xyzw(
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
        f64::from(q.w),
    );
    let v = q.inverse() * DVec3::NEG_Z;
    v.x.atan2(-v.z)
}

/// Writes `bytes` to `path` through `path.tmp` and a rename:
/// [`sasra_scene::write_atomic`], its error as ours (the file and the system's reason).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    sasra_scene::write_atomic(path, bytes).map_err(|e| match e {
        sasra_scene::SceneError::Io { path, source } => EvalError::Io { path, source },
        other => EvalError::Io {
            path: path.to_owned(),
            source: std::io::Error::other(other.to_string()),
        },
    })
}

pub(crate) fn pretty_json(value: &impl Serialize, indent: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(indent);
    let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
    // Serialising our own plain structs into memory cannot fail.
    value
        .serialize(&mut ser)
        .expect("in-memory JSON serialisation");
    out.push(b'\n');
    out
}

/// Writes `stats.json`, `episodes.jsonl` and `predictions.json`; `done` is sorted by id.
pub(crate) fn write_finals(
    out_dir: &Path,
    stats: &Aggregate,
    done: &[(EpisodeLine, Vec<PredictionStep>)],
) -> Result<(), EvalError> {
    let mut lines = Vec::new();
    for (line, _) in done {
        lines.extend(serde_json::to_vec(line).expect("in-memory JSON serialisation"));
        lines.push(b'\n');
    }
    write_atomic(&out_dir.join(EPISODES_FILE), &lines)?;
    let preds = Predictions(done);
    write_atomic(&out_dir.join(PREDICTIONS_FILE), &pretty_json(&preds, b"  "))?;
    write_atomic(&out_dir.join(STATS_FILE), &pretty_json(stats, b"    "))
}

/// The predictions map in the order of the episodes (ascending id), keys as strings.
struct Predictions<'a>(&'a [(EpisodeLine, Vec<PredictionStep>)]);

impl Serialize for Predictions<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (line, steps) in self.0 {
            map.serialize_entry(&line.episode_id.to_string(), steps)?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// An episode line and the stats hold every metric under its key, in the metrics' declared
    /// order, read back what they wrote, and refuse a line with a key too many or too few.
    #[test]
    fn lines_and_stats_carry_the_one_list_of_metrics() {
        let metrics = EpisodeMetrics::from_values(std::array::from_fn(|i| i as f64 + 0.5));
        let line = EpisodeLine {
            episode_id: 7,
            metrics,
            actions: vec![1, 0],
        };
        let json = serde_json::to_string(&line).unwrap();
        let mut keys = vec!["episode_id"];
        keys.extend(EpisodeMetrics::KEYS);
        keys.push("actions");
        let mut at = 0;
        for k in &keys {
            let found = json[at..]
                .find(&format!("\"{k}\":"))
                .unwrap_or_else(|| panic!("{k} in {json}"));
            at += found;
        }
        assert_eq!(serde_json::from_str::<EpisodeLine>(&json).unwrap(), line);
        let extra = json.replacen('{', "{\"bogus\":1,", 1);
        let err = serde_json::from_str::<EpisodeLine>(&extra).unwrap_err();
        assert!(err.to_string().contains("bogus"), "{err}");
        let missing = json.replacen("\"spl\":2.5,", "", 1);
        assert!(serde_json::from_str::<EpisodeLine>(&missing).is_err());

        let stats = sasra_metrics::aggregate(&[metrics]).unwrap();
        let text = String::from_utf8(pretty_json(&stats, b"    ")).unwrap();
        assert!(
            text.starts_with("{\n    \"distance_to_goal\": 0.5,\n"),
            "{text}"
        );
        assert!(text.ends_with("    \"num_episodes\": 1\n}\n"), "{text}");
        assert_eq!(serde_json::from_str::<Aggregate>(&text).unwrap(), stats);
    }

    #[test]
    fn heading_is_habitats_yaw_left_positive() {
        // Facing -x (a left turn of 90 deg from -z) is +pi/2; facing +x is -pi/2.
        for (yaw, expected) in [(FRAC_PI_2, FRAC_PI_2), (-FRAC_PI_2, -FRAC_PI_2), (PI, PI)] {
            let pose = Pose::from_yaw(Vec3::ZERO, yaw as f32);
            assert!((heading_rad(&pose).abs() - expected.abs()).abs() < 1e-6);
            assert!(expected == PI || (heading_rad(&pose) - expected).abs() < 1e-6);
        }
        // habitat reads the rotation's inverse: a quaternion and its negation agree.
        let q = Quat::from_rotation_y(0.3);
        let a = heading_rad(&Pose {
            position: Vec3::ZERO,
            rotation: q,
        });
        let b = heading_rad(&Pose {
            position: Vec3::ZERO,
            rotation: -q,
        });
        assert!((a - b).abs() < 1e-9 && (a - 0.3).abs() < 1e-6);
    }
}
