//! A tiny split built in the test: generated houses saved under a scenes directory, episodes
//! between sampled navigable points, and the expert's trajectories as ground truth.

#![allow(dead_code)]

use sasra_data::{
    write_dataset, write_ground_truth, Dataset, Episode, EpisodeInfo, Goal, GroundTruth,
    GroundTruthMap, Instruction, Vocab,
};
use sasra_env::EnvConfig;
use sasra_eval::{AgentKind, EvalOptions};
use sasra_metrics::MetricsConfig;
use sasra_nav::{expert_trajectory, ExpertConfig, NavConfig, NavGrid, TrajectoryEnd};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{save_house, Pose, Rng};
use std::path::{Path, PathBuf};

pub const SPLIT: &str = "val_tiny.json.gz";

#[derive(Debug)]
pub struct Fixture {
    pub dir: tempfile::TempDir,
    pub episodes: Vec<Episode>,
}

impl Fixture {
    pub fn split(&self) -> PathBuf {
        self.dir.path().join(SPLIT)
    }

    pub fn scenes(&self) -> PathBuf {
        self.dir.path().join("scenes")
    }

    pub fn options(&self, agent: AgentKind, seed: u64, out: &str) -> EvalOptions {
        EvalOptions {
            split_file: self.split(),
            gt_file: None,
            scenes_dir: self.scenes(),
            agent: std::sync::Arc::new(agent),
            seed,
            out_dir: self.dir.path().join(out),
            env: EnvConfig::default(),
            metrics: MetricsConfig::default(),
            render_all: false,
            shard: None,
        }
    }

    /// Rewrites the split with `episodes` (the ground truth is kept).
    pub fn write_split(&self, episodes: Vec<Episode>) {
        write_dataset(&dataset(episodes), &self.split()).unwrap();
    }
}

fn dataset(episodes: Vec<Episode>) -> Dataset {
    let words = ["<pad>", "<unk>", "walk", "to", "the", "goal"];
    Dataset {
        episodes,
        instruction_vocab: Vocab::new(words.iter().map(|w| w.to_string()).collect()).unwrap(),
    }
}

/// `houses` generated houses with `per_house` episodes each, 4 to 14 m geodesic.
pub fn fixture(houses: u64, per_house: u64) -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    let (mut episodes, mut gt) = (Vec::new(), GroundTruthMap::new());
    for h in 0..houses {
        let house = generate(h, &GenConfig::default());
        save_house(&house, &scenes.join(format!("house_{h}"))).unwrap();
        let grid = NavGrid::from_house(&house, &NavConfig::default()).unwrap();
        let mut rng = Rng::derive(h, 5);
        let mut k = 0;
        while k < per_house {
            let id = h * 1000 + k + 1;
            if let Some((ep, truth)) = sample_episode(&grid, &mut rng, id, h) {
                episodes.push(ep);
                gt.insert(id, truth);
                k += 1;
            }
        }
    }
    write_dataset(&dataset(episodes.clone()), &dir.path().join(SPLIT)).unwrap();
    write_ground_truth(&gt, &dir.path().join("val_tiny_gt.json.gz")).unwrap();
    Fixture { dir, episodes }
}

fn sample_episode(
    grid: &NavGrid,
    rng: &mut Rng,
    id: u64,
    house: u64,
) -> Option<(Episode, GroundTruth)> {
    let start = grid.sample_navigable(rng);
    let goal = grid.sample_navigable(rng);
    let yaw = rng.range_f32(-std::f32::consts::PI, std::f32::consts::PI);
    let field = grid.distance_field(goal);
    let d0 = field.distance(start);
    if !(4.0..14.0).contains(&d0) {
        return None;
    }
    let pose = Pose::from_yaw(start, yaw);
    let run = expert_trajectory(grid, &field, pose, &ExpertConfig::default(), 500).ok()?;
    if run.end != TrajectoryEnd::Stopped {
        return None;
    }
    let mut locations: Vec<[f64; 3]> = Vec::new();
    for p in &run.poses {
        let p = p.position.as_dvec3().to_array();
        if locations.last() != Some(&p) {
            locations.push(p);
        }
    }
    let actions: Vec<u8> = run.actions.iter().map(|a| a.index() as u8).collect();
    let forward_steps = actions.iter().filter(|&&a| a == 1).count() as u32;
    let q = pose.rotation;
    let episode = Episode {
        episode_id: id,
        trajectory_id: id,
        scene_id: format!("house_{house}/house.json"),
        start_position: start.as_dvec3().to_array(),
        start_rotation: [q.x, q.y, q.z, q.w].map(f64::from),
        info: Some(EpisodeInfo {
            geodesic_distance: f64::from(d0),
            extra: serde_json::Map::new(),
        }),
        goals: Some(vec![Goal {
            position: goal.as_dvec3().to_array(),
            radius: 3.0,
        }]),
        instruction: Instruction {
            instruction_text: "walk to the goal".into(),
            instruction_tokens: vec![2, 3, 4, 5],
        },
        reference_path: Some(vec![
            start.as_dvec3().to_array(),
            goal.as_dvec3().to_array(),
        ]),
    };
    let truth = GroundTruth {
        locations,
        actions,
        forward_steps,
    };
    Some((episode, truth))
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

pub fn no_progress(_: usize, _: usize) {}
