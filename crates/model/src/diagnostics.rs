//! What teacher forcing has taught a model, measured on whole expert trajectories: the
//! probability it gives STOP at the step where the expert stops, and how often its most likely
//! action is the expert's, for each action. Low under teacher forcing means the model has not
//! fitted the data (underfitting); high here but no STOP when the agent acts means it drifts
//! off the expert's states (exposure bias), which DAgger addresses.

use burn::tensor::activation::softmax;
use serde::{Deserialize, Serialize};

use crate::data::{EpisodeBatch, EpisodeData};
use crate::{tensor_to_vec, Model, ModelError};

/// The actions in VLN-CE's order, as the diagnostics name them.
pub const ACTION_NAMES: [&str; 4] = ["STOP", "MOVE_FORWARD", "TURN_LEFT", "TURN_RIGHT"];

/// Teacher-forced diagnostics over a set of expert trajectories (the model reads the expert's
/// previous actions and observations at every step).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Trajectories measured.
    pub episodes: usize,
    /// Steps measured.
    pub steps: usize,
    /// The mean over the episodes of the model's probability of STOP at the expert's STOP step
    /// (the last step of a trajectory whose last label is STOP).
    pub stop_prob_at_stop: f64,
    /// The share of those episodes whose most likely action at the STOP step is STOP.
    pub stop_recall: f64,
    /// The mean probability of STOP at the steps where the expert does not stop.
    pub stop_prob_elsewhere: f64,
    /// The share of steps whose most likely action is the expert's.
    pub accuracy: f64,
    /// The same for the steps of each expert action; `None` where the trajectories hold no
    /// step with that label.
    pub accuracy_per_action: PerAction,
}

/// A value for each action, named as VLN-CE names them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerAction {
    #[serde(rename = "STOP")]
    pub stop: Option<f64>,
    #[serde(rename = "MOVE_FORWARD")]
    pub forward: Option<f64>,
    #[serde(rename = "TURN_LEFT")]
    pub left: Option<f64>,
    #[serde(rename = "TURN_RIGHT")]
    pub right: Option<f64>,
}

impl PerAction {
    /// In [`ACTION_NAMES`] order.
    pub fn values(&self) -> [Option<f64>; 4] {
        [self.stop, self.forward, self.left, self.right]
    }
}

impl Diagnostics {
    /// The values as (name, value) pairs for logs and TensorBoard, `prefix/name`.
    pub fn scalars(&self, prefix: &str) -> Vec<(String, f64)> {
        let mut out = vec![
            (
                format!("{prefix}/stop_prob_at_stop"),
                self.stop_prob_at_stop,
            ),
            (format!("{prefix}/stop_recall"), self.stop_recall),
            (
                format!("{prefix}/stop_prob_elsewhere"),
                self.stop_prob_elsewhere,
            ),
            (format!("{prefix}/accuracy"), self.accuracy),
        ];
        for (name, acc) in ACTION_NAMES.iter().zip(self.accuracy_per_action.values()) {
            if let Some(a) = acc {
                out.push((format!("{prefix}/accuracy_{name}"), a));
            }
        }
        out
    }
}

/// Runs `model` over `episodes` by teacher forcing, `batch` at a time, and counts.
///
/// # Errors
/// An episode that does not fit the model's config.
pub fn teacher_forced(
    model: &Model,
    episodes: &[EpisodeData],
    batch: usize,
) -> Result<Diagnostics, ModelError> {
    let mut c = Counts::default();
    let device = model.device();
    for chunk in episodes.chunks(batch.max(1)) {
        let b = EpisodeBatch::new(model.config(), chunk, &device)?;
        let probs = tensor_to_vec(softmax(model.forward_episodes(&b), 2))?;
        let t = b.steps;
        for (i, e) in chunk.iter().enumerate() {
            let row = |s: usize| &probs[(i * t + s) * 4..(i * t + s + 1) * 4];
            c.add(e, row);
        }
    }
    Ok(c.finish())
}

#[derive(Default)]
struct Counts {
    episodes: usize,
    steps: usize,
    stop_episodes: usize,
    stop_prob_at_stop: f64,
    stop_hits: usize,
    stop_prob_elsewhere: f64,
    elsewhere: usize,
    correct: usize,
    per_action: [(usize, usize); 4],
}

impl Counts {
    fn add<'a>(&mut self, e: &EpisodeData, row: impl Fn(usize) -> &'a [f32]) {
        self.episodes += 1;
        let last = e.steps() - 1;
        for (s, &label) in e.expert_actions.iter().enumerate() {
            let p = row(s);
            let best = argmax(p);
            let label = usize::from(label);
            self.steps += 1;
            self.per_action[label].1 += 1;
            if best == label {
                self.correct += 1;
                self.per_action[label].0 += 1;
            }
            if label == 0 && s == last {
                self.stop_episodes += 1;
                self.stop_prob_at_stop += f64::from(p[0]);
                self.stop_hits += usize::from(best == 0);
            } else if label != 0 {
                self.elsewhere += 1;
                self.stop_prob_elsewhere += f64::from(p[0]);
            }
        }
    }

    fn finish(self) -> Diagnostics {
        let share = |n: f64, d: usize| if d == 0 { 0.0 } else { n / d as f64 };
        Diagnostics {
            episodes: self.episodes,
            steps: self.steps,
            stop_prob_at_stop: share(self.stop_prob_at_stop, self.stop_episodes),
            stop_recall: share(self.stop_hits as f64, self.stop_episodes),
            stop_prob_elsewhere: share(self.stop_prob_elsewhere, self.elsewhere),
            accuracy: share(self.correct as f64, self.steps),
            accuracy_per_action: {
                let [stop, forward, left, right] = self
                    .per_action
                    .map(|(hit, n)| (n > 0).then(|| hit as f64 / n as f64));
                PerAction {
                    stop,
                    forward,
                    left,
                    right,
                }
            },
        }
    }
}

/// The index of the largest value (the first on ties, as the agent's greedy choice).
fn argmax(p: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in p.iter().enumerate() {
        if v > p[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn episode(labels: &[u8]) -> EpisodeData {
        EpisodeData {
            expert_actions: labels.to_vec(),
            ..EpisodeData::default()
        }
    }

    #[test]
    fn counts_stop_at_the_experts_stop_and_accuracy_per_action() {
        let mut c = Counts::default();
        // Episode 1: F, L, STOP; the model says F, F, STOP (p(STOP) 0.7 at the end).
        let p1 = [
            [0.1f32, 0.6, 0.2, 0.1],
            [0.2, 0.5, 0.2, 0.1],
            [0.7, 0.1, 0.1, 0.1],
        ];
        c.add(&episode(&[1, 2, 0]), |s| &p1[s]);
        // Episode 2: F, STOP; the model says F, F (p(STOP) 0.3 at the end).
        let p2 = [[0.0f32, 1.0, 0.0, 0.0], [0.3, 0.5, 0.1, 0.1]];
        c.add(&episode(&[1, 0]), |s| &p2[s]);
        let d = c.finish();
        assert_eq!((d.episodes, d.steps), (2, 5));
        assert!((d.stop_prob_at_stop - 0.5).abs() < 1e-9, "{d:?}");
        assert!((d.stop_recall - 0.5).abs() < 1e-9);
        // p(STOP) at the three non-STOP steps: 0.1, 0.2, 0.0.
        assert!((d.stop_prob_elsewhere - 0.1).abs() < 1e-6, "{d:?}");
        // Right: F, STOP (ep 1), F (ep 2) = 3 of 5.
        assert!((d.accuracy - 0.6).abs() < 1e-9);
        assert_eq!(
            d.accuracy_per_action.values(),
            [Some(0.5), Some(1.0), Some(0.0), None]
        );
        let names: Vec<String> = d.scalars("diag/train").into_iter().map(|s| s.0).collect();
        assert!(names.contains(&"diag/train/accuracy_TURN_LEFT".to_string()));
        assert!(!names.iter().any(|n| n.ends_with("TURN_RIGHT")));
    }

    #[test]
    fn ties_go_to_the_first_action_as_the_greedy_agent_picks() {
        assert_eq!(argmax(&[0.25, 0.25, 0.25, 0.25]), 0);
        assert_eq!(argmax(&[0.1, 0.4, 0.4, 0.1]), 1);
    }
}
