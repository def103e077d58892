//! The whole benchmark: houses generated and sampled in parallel, then assembled in house order
//! into the three splits and written as VLN-CE files.

use crate::speaker::describe_n;
use crate::{sample_paths, vocab, EpisodesError, PathSample, PresetConfig};
use glam::Vec3;
use rayon::prelude::*;
use sasra_data::{
    write_dataset, write_ground_truth, Dataset, Episode, EpisodeInfo, Goal, GroundTruth,
    GroundTruthMap, Instruction, Vocab,
};
use sasra_nav::{Action, NavConfig, NavGrid};
use sasra_scene::gen::{generate, GenConfig};
use sasra_scene::{save_house, House, Rng};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The splits, in the order they are assembled and written.
pub const SPLITS: [&str; 3] = ["train", "val_seen", "val_unseen"];
/// Labels that keep val_unseen houses' seed streams apart from train's.
const UNSEEN_LABEL: u64 = 1 << 32;
/// Label of a house's path stream, apart from its generator's.
const PATHS_LABEL: u64 = 0x7061_7468;
/// New house seeds tried for one slot when a house cannot hold its paths.
const HOUSE_ATTEMPTS: u64 = 8;
/// Where the houses go under the output directory.
const SCENES_DIR: &str = "scenes";

/// Statistics of one split, as the real files are described (VLN-CE val_unseen: 8.90 m
/// geodesic, 5.9 reference points, 26.6 words, 57.3 actions).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplitSummary {
    pub split: String,
    pub scenes: usize,
    pub paths: usize,
    pub episodes: usize,
    pub mean_geodesic_m: f64,
    pub mean_reference_points: f64,
    pub mean_words: f64,
    pub mean_actions: f64,
    /// Expert actions by Habitat index: STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT.
    pub action_counts: [usize; 4],
}

/// What [`generate_benchmark`] wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchmarkSummary {
    pub seed: u64,
    pub config: PresetConfig,
    pub splits: Vec<SplitSummary>,
}

/// One house's slot: which split family it serves and how many paths of each split it holds.
#[derive(Clone, Copy, Debug)]
struct Slot {
    label: u64,
    /// Paths per split index (train, val_seen, val_unseen).
    paths: [usize; 3],
}

/// A generated house with its paths and their instructions, by split.
#[derive(Debug)]
struct HouseOut {
    house: House,
    splits: [Vec<(PathSample, Vec<String>)>; 3],
}

/// The houses of the benchmark: roomier than the generator's default, so that 5-20 m paths
/// (R2R-CE's range) fit.
fn house_config() -> GenConfig {
    GenConfig {
        min_rooms: 5,
        max_rooms: 9,
        ..GenConfig::default()
    }
}

/// Generates the benchmark for `cfg` and `seed` into `out`: `scenes/house_<seed>/house.json`
/// and `{train,val_seen,val_unseen}/{split}.json.gz` with `{split}_gt.json.gz`, plus
/// `benchmark.json` (the config, the seed and the statistics). `progress(stage, done, total)`
/// is called from worker threads as houses finish.
///
/// # Errors
/// A bad config, a house that cannot hold its paths after several seeds, or a file that
/// cannot be written.
pub fn generate_benchmark(
    cfg: &PresetConfig,
    seed: u64,
    out: &Path,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<BenchmarkSummary, EpisodesError> {
    cfg.validate()?;
    let slots = slots(cfg);
    let done = AtomicUsize::new(0);
    let houses = slots
        .par_iter()
        .map(|slot| {
            let h = house_with_paths(cfg, seed, slot);
            progress(
                "houses",
                done.fetch_add(1, Ordering::Relaxed) + 1,
                slots.len(),
            );
            h
        })
        .collect::<Result<Vec<_>, _>>()?;
    for h in &houses {
        save_house(&h.house, &out.join(SCENES_DIR).join(house_dir(&h.house)))?;
    }
    let vocab = vocab();
    let wanted = [
        cfg.train_episodes,
        cfg.val_seen_episodes,
        cfg.val_unseen_episodes,
    ];
    let mut trajectory_id = 0;
    let mut splits = Vec::new();
    for (k, name) in SPLITS.iter().enumerate() {
        progress("write", k, SPLITS.len());
        let (dataset, gt, summary) = assemble(&houses, k, wanted[k], &vocab, &mut trajectory_id);
        let dir = out.join(name);
        std::fs::create_dir_all(&dir).map_err(|source| EpisodesError::Io {
            path: dir.clone(),
            source,
        })?;
        write_dataset(&dataset, &dir.join(format!("{name}.json.gz")))?;
        write_ground_truth(&gt, &dir.join(format!("{name}_gt.json.gz")))?;
        splits.push(summary);
    }
    let summary = BenchmarkSummary {
        seed,
        config: cfg.clone(),
        splits,
    };
    write_summary(&summary, out)?;
    Ok(summary)
}

fn write_summary(summary: &BenchmarkSummary, out: &Path) -> Result<(), EpisodesError> {
    let path = out.join("benchmark.json");
    let mut text = serde_json::to_string_pretty(summary).map_err(|e| EpisodesError::Io {
        path: path.clone(),
        source: e.into(),
    })?;
    text.push('\n');
    sasra_scene::write_atomic(&path, text.as_bytes())?;
    Ok(())
}

/// Paths of each split spread over the houses that serve it, the first houses taking one more.
fn slots(cfg: &PresetConfig) -> Vec<Slot> {
    let share = |total: usize, n: usize, i: usize| total / n + usize::from(i < total % n);
    let train = cfg.paths_for(cfg.train_episodes);
    let seen = cfg.paths_for(cfg.val_seen_episodes);
    let unseen = cfg.paths_for(cfg.val_unseen_episodes);
    let (nt, nu) = (cfg.train_houses, cfg.val_unseen_houses);
    let train_slots = (0..nt).map(|i| Slot {
        label: i as u64,
        paths: [share(train, nt, i), share(seen, nt, i), 0],
    });
    let unseen_slots = (0..nu).map(|j| Slot {
        label: UNSEEN_LABEL + j as u64,
        paths: [0, 0, share(unseen, nu, j)],
    });
    train_slots.chain(unseen_slots).collect()
}

/// The house for a slot: the first of its seeds whose house holds all the slot's paths.
fn house_with_paths(cfg: &PresetConfig, seed: u64, slot: &Slot) -> Result<HouseOut, EpisodesError> {
    let base = Rng::derive(seed, slot.label).next_u64();
    let mut last_err = None;
    for attempt in 0..HOUSE_ATTEMPTS {
        let house_seed = Rng::derive(base, attempt).next_u64();
        match try_house(cfg, house_seed, slot) {
            Ok(h) => return Ok(h),
            Err(e) => last_err = Some(e),
        }
    }
    Err(last_err.unwrap_or(EpisodesError::TooFewPaths {
        seed: base,
        found: 0,
        wanted: slot.paths.iter().sum(),
        attempts: 0,
    }))
}

fn try_house(cfg: &PresetConfig, house_seed: u64, slot: &Slot) -> Result<HouseOut, EpisodesError> {
    let house = generate(house_seed, &house_config());
    let grid = NavGrid::from_house(&house, &NavConfig::default()).map_err(|source| {
        EpisodesError::Nav {
            seed: house_seed,
            source,
        }
    })?;
    let mut rng = Rng::derive(house_seed, PATHS_LABEL);
    let total = slot.paths.iter().sum();
    let mut paths = sample_paths(&house, &grid, cfg, total, &mut rng)?.into_iter();
    let splits = slot.paths.map(|n| {
        paths
            .by_ref()
            .take(n)
            .map(|p| {
                let texts = describe_n(&house, &p, cfg.instructions_per_path, &mut rng);
                (p, texts)
            })
            .collect()
    });
    Ok(HouseOut { house, splits })
}

/// The house's directory under `scenes/`.
fn house_dir(house: &House) -> String {
    format!("house_{}", house.seed)
}

/// The episode's `scene_id`: a file under the scenes directory, as VLN-CE's
/// `mp3d/<scan>/<scan>.glb` is.
fn scene_id(house: &House) -> String {
    format!("{}/{}", house_dir(house), sasra_scene::HOUSE_FILE)
}

/// One split's files and statistics, from the houses in order, trimmed to `wanted` episodes.
fn assemble(
    houses: &[HouseOut],
    split: usize,
    wanted: usize,
    vocab: &Vocab,
    trajectory_id: &mut u64,
) -> (Dataset, GroundTruthMap, SplitSummary) {
    let mut episodes = Vec::with_capacity(wanted);
    let mut gt = GroundTruthMap::new();
    let mut stats = Stats::default();
    for h in houses {
        let paths = &h.splits[split];
        stats.scenes += usize::from(!paths.is_empty());
        for (path, texts) in paths {
            if episodes.len() == wanted {
                break;
            }
            *trajectory_id += 1;
            stats.paths += 1;
            for text in texts.iter().take(wanted - episodes.len()) {
                let episode_id = episodes.len() as u64 + 1;
                let episode = episode(&h.house, path, text, vocab, episode_id, *trajectory_id);
                let truth = ground_truth(path);
                stats.add(&episode, &truth);
                episodes.push(episode);
                gt.insert(episode_id, truth);
            }
        }
    }
    let dataset = Dataset {
        episodes,
        instruction_vocab: vocab.clone(),
    };
    (dataset, gt, stats.summary(SPLITS[split]))
}

/// A float as the shortest decimal that reads back to it, so files hold `1.25`, not
/// `1.2500000476837158`.
fn short(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

fn point(p: Vec3) -> [f64; 3] {
    [short(p.x), short(p.y), short(p.z)]
}

fn episode(
    house: &House,
    path: &PathSample,
    text: &str,
    vocab: &Vocab,
    episode_id: u64,
    trajectory_id: u64,
) -> Episode {
    let q = path.start.rotation;
    Episode {
        episode_id,
        trajectory_id,
        scene_id: scene_id(house),
        start_position: point(path.start.position),
        start_rotation: [short(q.x), short(q.y), short(q.z), short(q.w)],
        info: Some(EpisodeInfo {
            geodesic_distance: short(path.geodesic_m),
            extra: serde_json::Map::new(),
        }),
        goals: Some(vec![Goal {
            position: point(path.goal),
            radius: 3.0,
        }]),
        instruction: Instruction {
            instruction_text: text.to_owned(),
            instruction_tokens: vocab.tokenize(text),
        },
        reference_path: Some(path.reference.iter().map(|p| point(*p)).collect()),
    }
}

fn ground_truth(path: &PathSample) -> GroundTruth {
    let actions: Vec<u8> = path.actions.iter().map(|a| a.index() as u8).collect();
    let forward_steps = path
        .actions
        .iter()
        .filter(|a| **a == Action::MoveForward)
        .count() as u32;
    GroundTruth {
        locations: path.locations.iter().map(|p| point(*p)).collect(),
        actions,
        forward_steps,
    }
}

#[derive(Debug, Default)]
struct Stats {
    scenes: usize,
    paths: usize,
    episodes: usize,
    geodesic_m: f64,
    reference_points: usize,
    words: usize,
    actions: [usize; 4],
}

impl Stats {
    fn add(&mut self, e: &Episode, gt: &GroundTruth) {
        self.episodes += 1;
        self.geodesic_m += e.info.as_ref().map_or(0.0, |i| i.geodesic_distance);
        self.reference_points += e.reference_path.as_ref().map_or(0, Vec::len);
        self.words += e.instruction.instruction_text.split_whitespace().count();
        for a in &gt.actions {
            self.actions[usize::from(*a).min(3)] += 1;
        }
    }

    fn summary(&self, split: &str) -> SplitSummary {
        let n = self.episodes.max(1) as f64;
        SplitSummary {
            split: split.to_owned(),
            scenes: self.scenes,
            paths: self.paths,
            episodes: self.episodes,
            mean_geodesic_m: self.geodesic_m / n,
            mean_reference_points: self.reference_points as f64 / n,
            mean_words: self.words as f64 / n,
            mean_actions: self.actions.iter().sum::<usize>() as f64 / n,
            action_counts: self.actions,
        }
    }
}
