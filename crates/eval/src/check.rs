//! A split checked against the scenes it names, before anything is trained or evaluated on it
//! (`sasra data check`): every episode's start, goal and reference points on the navigable
//! space, the geodesic distance we compute beside the one the file records, and the expert
//! walked from start to goal. Runs as far as the scenes present allow: a scan that is not under
//! `--scenes` is named with how many episodes need it, never an error that stops the rest.

use rayon::prelude::*;
use sasra_data::{read_dataset, resolve_scene_existing, Episode};
use sasra_env::{rollout, Env, EnvConfig, ExpertPolicy, World};
use sasra_nav::navmesh::NavMesh;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::evaluate::build_world;
use crate::{episode_spec, EvalError};

/// Habitat's `is_navigable` accepts a point this far above or below the surface (m).
pub const MAX_HEIGHT_OFF_M: f32 = 0.5;
/// A point this close to the navigable space is on it (Habitat snaps within its cells; ours
/// are 5 cm).
pub const SNAP_TOLERANCE_M: f32 = 0.05;
/// Our geodesic distance and the file's disagree beyond both of these.
pub const GEODESIC_TOLERANCE_M: f64 = 0.25;
pub const GEODESIC_TOLERANCE_REL: f64 = 0.05;

/// The shipped navmesh's geodesic and the file's disagree beyond both of these (the file's was
/// computed by habitat-sim on that navmesh).
pub const NAVMESH_TOLERANCE_M: f64 = 0.05;
pub const NAVMESH_TOLERANCE_REL: f64 = 0.01;

/// What can be wrong with an episode, in the order the report lists them.
pub const PROBLEMS: [&str; 10] = [
    "no goal",
    "start off the navigable space",
    "start on another floor",
    "goal off the navigable space",
    "goal on another floor",
    "goal unreachable from the start",
    "reference point off the navigable space",
    "geodesic distance differs from the file's",
    "off the shipped navmesh",
    "navmesh geodesic distance differs from the file's",
];
/// The expert's walk ending outside the success radius.
pub const EXPERT_FAILS: &str = "the expert does not reach the goal";

/// One episode's findings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeCheck {
    pub episode_id: u64,
    pub scene_id: String,
    /// Distance from the start to the nearest navigable point, horizontally (m).
    pub start_off_m: f32,
    /// Start height above the floor level of its scene (m).
    pub start_dy_m: f32,
    pub goal_off_m: Option<f32>,
    pub goal_dy_m: Option<f32>,
    /// Reference-path points off the navigable space.
    pub reference_off: usize,
    pub geodesic_file_m: Option<f64>,
    /// Ours, start to goal (infinite where unreachable).
    pub geodesic_m: Option<f64>,
    /// Where the expert's walk ended, its geodesic distance to the goal (m).
    pub expert_end_m: Option<f64>,
    /// On the `.navmesh` beside the scene, when there is one: Detour's geodesic distance between
    /// the start and goal snapped as habitat-sim snaps them (3-D, so floors count).
    pub navmesh_geodesic_m: Option<f64>,
    /// Which of [`PROBLEMS`] (and [`EXPERT_FAILS`]) apply.
    pub problems: Vec<String>,
}

/// The whole split's findings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    pub split_file: PathBuf,
    pub scenes_dir: PathBuf,
    pub episodes: usize,
    /// Episodes whose scene was loaded and checked.
    pub checked: usize,
    /// Scene ids with no file under the scenes directory, with how many episodes need each.
    pub missing_scenes: BTreeMap<String, usize>,
    /// Scene ids whose file is there but cannot be used, with why.
    pub unusable_scenes: BTreeMap<String, String>,
    /// Scene ids with a `.navmesh` beside their file, read and used.
    pub navmeshes: Vec<String>,
    /// Episodes per problem.
    pub problems: BTreeMap<String, usize>,
    pub per_episode: Vec<EpisodeCheck>,
}

impl CheckReport {
    /// Every checked episode passed and every scene was there.
    pub fn passed(&self) -> bool {
        self.missing_scenes.is_empty()
            && self.unusable_scenes.is_empty()
            && self.per_episode.iter().all(|e| e.problems.is_empty())
    }

    /// |navmesh's - file's| of every episode on a scene with a navmesh, finite.
    pub fn navmesh_differences_m(&self) -> Vec<f64> {
        self.per_episode
            .iter()
            .filter_map(|e| Some((e.navmesh_geodesic_m?, e.geodesic_file_m?)))
            .filter(|(a, _)| a.is_finite())
            .map(|(a, b)| (a - b).abs())
            .collect()
    }

    /// |ours - file's| of every episode that has both, finite.
    pub fn geodesic_differences_m(&self) -> Vec<f64> {
        self.per_episode
            .iter()
            .filter_map(|e| Some((e.geodesic_m?, e.geodesic_file_m?)))
            .filter(|(a, _)| a.is_finite())
            .map(|(a, b)| (a - b).abs())
            .collect()
    }
}

/// Checks `split_file` against `scenes_dir` under `env`; `progress(done, total)` as episodes
/// finish.
///
/// # Errors
/// Only a split file that cannot be read: every scene and episode problem goes in the report.
pub fn check_split(
    split_file: &Path,
    scenes_dir: &Path,
    env: &EnvConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<CheckReport, EvalError> {
    let dataset = read_dataset(split_file)?;
    let mut by_scene: BTreeMap<&str, Vec<&Episode>> = BTreeMap::new();
    for ep in &dataset.episodes {
        by_scene.entry(&ep.scene_id).or_default().push(ep);
    }
    let mut missing = BTreeMap::new();
    let mut unusable = BTreeMap::new();
    let mut worlds: BTreeMap<&str, Arc<Checked>> = BTreeMap::new();
    let loaded: Vec<(&str, Loaded)> = by_scene
        .keys()
        .copied()
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|id| (id, load(scenes_dir, id, env)))
        .collect();
    for (id, world) in loaded {
        match world {
            Ok(w) => {
                worlds.insert(id, Arc::new(w));
            }
            Err((true, _)) => {
                missing.insert(id.to_owned(), by_scene[id].len());
            }
            Err((false, why)) => {
                unusable.insert(id.to_owned(), why);
            }
        }
    }
    let navmeshes = worlds
        .iter()
        .filter(|(_, c)| c.navmesh.is_some())
        .map(|(id, _)| id.to_string())
        .collect();
    let todo: Vec<(&Episode, &Arc<Checked>)> = dataset
        .episodes
        .iter()
        .filter_map(|ep| worlds.get(ep.scene_id.as_str()).map(|w| (ep, w)))
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    progress(0, todo.len());
    let per_episode: Vec<EpisodeCheck> = todo
        .par_iter()
        .map(|(ep, world)| {
            let c = check_episode(ep, world, env);
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                todo.len(),
            );
            c
        })
        .collect();
    let mut problems = BTreeMap::new();
    for e in &per_episode {
        for p in &e.problems {
            *problems.entry(p.clone()).or_insert(0) += 1;
        }
    }
    Ok(CheckReport {
        split_file: split_file.to_path_buf(),
        scenes_dir: scenes_dir.to_path_buf(),
        episodes: dataset.episodes.len(),
        checked: per_episode.len(),
        missing_scenes: missing,
        unusable_scenes: unusable,
        navmeshes,
        problems,
        per_episode,
    })
}

/// A loaded scene: its world, and the navmesh shipped beside it.
#[derive(Debug)]
struct Checked {
    world: Arc<World>,
    navmesh: Option<NavMesh>,
}

/// A scene's world, or why not: `(true, _)` when its file is not there.
type Loaded = Result<Checked, (bool, String)>;

/// The world of `scene_id` (and `{stem}.navmesh` beside its file, habitat-sim's name);
/// `Err((true, _))` when its file is not there.
fn load(scenes_dir: &Path, scene_id: &str, env: &EnvConfig) -> Loaded {
    let path = resolve_scene_existing(scenes_dir, scene_id).map_err(|e| (true, e.to_string()))?;
    let world = build_world(&path, env).map_err(|e| (false, e))?;
    let beside = path.with_extension("navmesh");
    let navmesh = match beside.is_file() {
        true => Some(NavMesh::read(&beside).map_err(|e| (false, e))?),
        false => None,
    };
    Ok(Checked {
        world: Arc::new(world),
        navmesh,
    })
}

/// habitat-sim's `snap_point` half extents.
const NAVMESH_HALF_EXTENTS: glam::Vec3 = glam::Vec3::new(2.0, 4.0, 2.0);

fn check_episode(ep: &Episode, checked: &Checked, env: &EnvConfig) -> EpisodeCheck {
    let world = &checked.world;
    let grid = &world.grid;
    let floor = grid.floor_y_m();
    let v = |p: [f64; 3]| glam::Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
    let off = |p: glam::Vec3| {
        grid.snap(p).map_or(f32::INFINITY, |s| {
            glam::Vec2::new(s.x - p.x, s.z - p.z).length()
        })
    };
    let start = v(ep.start_position);
    let mut problems: Vec<&str> = Vec::new();
    let mut flag = |cond: bool, what: &'static str| {
        if cond {
            problems.push(what);
        }
    };
    let start_off_m = off(start);
    let start_dy_m = start.y - floor;
    flag(start_off_m > SNAP_TOLERANCE_M, PROBLEMS[1]);
    flag(start_dy_m.abs() > MAX_HEIGHT_OFF_M, PROBLEMS[2]);
    let goal = ep
        .goals
        .as_ref()
        .and_then(|g| g.first())
        .map(|g| v(g.position));
    let reference_off = ep
        .reference_path
        .iter()
        .flatten()
        .filter(|p| off(v(**p)) > SNAP_TOLERANCE_M)
        .count();
    flag(reference_off > 0, PROBLEMS[6]);
    let geodesic_file_m = ep.info.as_ref().map(|i| i.geodesic_distance);
    let mut out = EpisodeCheck {
        episode_id: ep.episode_id,
        scene_id: ep.scene_id.clone(),
        start_off_m,
        start_dy_m,
        goal_off_m: None,
        goal_dy_m: None,
        reference_off,
        geodesic_file_m,
        geodesic_m: None,
        expert_end_m: None,
        navmesh_geodesic_m: None,
        problems: Vec::new(),
    };
    let Some(goal) = goal else {
        flag(true, PROBLEMS[0]);
        out.problems = problems.iter().map(|p| p.to_string()).collect();
        return out;
    };
    let goal_off_m = off(goal);
    out.goal_off_m = Some(goal_off_m);
    out.goal_dy_m = Some(goal.y - floor);
    flag(goal_off_m > SNAP_TOLERANCE_M, PROBLEMS[3]);
    flag((goal.y - floor).abs() > MAX_HEIGHT_OFF_M, PROBLEMS[4]);
    if let Some(mesh) = &checked.navmesh {
        let (a, b) = (
            mesh.nearest(start, NAVMESH_HALF_EXTENTS),
            mesh.nearest(goal, NAVMESH_HALF_EXTENTS),
        );
        match (a, b) {
            (Some(a), Some(b)) => {
                let d = f64::from(mesh.geodesic_distance(a, b));
                out.navmesh_geodesic_m = Some(d);
                if let (Some(file), true) = (geodesic_file_m, d.is_finite()) {
                    let diff = (d - file).abs();
                    flag(
                        diff > NAVMESH_TOLERANCE_M && diff > NAVMESH_TOLERANCE_REL * file,
                        PROBLEMS[9],
                    );
                }
            }
            _ => flag(true, PROBLEMS[8]),
        }
    }
    let field = world.geodesic.field(goal);
    let d = f64::from(field.distance(grid.snap(start).unwrap_or(start)));
    out.geodesic_m = Some(d);
    flag(!d.is_finite(), PROBLEMS[5]);
    if let (Some(file), true) = (geodesic_file_m, d.is_finite()) {
        let diff = (d - file).abs();
        flag(
            diff > GEODESIC_TOLERANCE_M && diff > GEODESIC_TOLERANCE_REL * file,
            PROBLEMS[7],
        );
    }
    if d.is_finite() && start_off_m <= SNAP_TOLERANCE_M {
        if let Ok(spec) = episode_spec(ep) {
            let mut e = Env::new(Arc::clone(world), env.clone());
            if let Ok(rec) = rollout(&mut e, &mut ExpertPolicy, &spec) {
                let end = rec
                    .distance_to_goal_m
                    .last()
                    .copied()
                    .unwrap_or(f32::INFINITY);
                out.expert_end_m = Some(f64::from(end));
                flag(end.is_nan() || end >= env.success_distance_m, EXPERT_FAILS);
            }
        }
    }
    out.problems = problems.iter().map(|p| p.to_string()).collect();
    out
}
