use crate::{EnvConfig, EnvError, EpisodeSpec, SensorSet, World};
use sasra_nav::{apply, Action, DistanceField, GreedyFollower};
use sasra_render::{Frame, Outputs};
use sasra_scene::Pose;
use std::sync::Arc;

/// What the agent receives after `reset` and after every `step`.
#[derive(Clone, Debug)]
pub struct Observations {
    /// RGB8, `rgb_size_px` square, row 0 at the top; empty when the RGB sensor is off.
    pub rgb: Vec<u8>,
    /// Depth normalised to [0, 1] (metres / max depth), `depth_size_px` square; empty when off.
    pub depth: Vec<f32>,
    /// mpcat40 class per pixel, same size as depth; empty when off.
    pub semantic: Vec<u8>,
    /// Object instance per pixel, same size as depth; empty when off.
    pub instance: Vec<u32>,
    pub rgb_size_px: u32,
    pub depth_size_px: u32,
    /// The agent's pose (the paper's agent knows it; SPEC section 2).
    pub pose: Pose,
    /// The instruction's tokens.
    pub instruction_tokens: Arc<[u32]>,
    /// What the expert would do here (VLN-CE's `ShortestPathSensor`); STOP when it fails.
    pub expert_action: Action,
    /// Actions taken so far in this episode.
    pub steps_taken: usize,
}

/// What one `step` did.
#[derive(Clone, Debug)]
pub struct StepResult {
    pub observations: Observations,
    /// The episode is over: STOP was called or the action cap was reached.
    pub done: bool,
    /// The forward step was blocked (the agent slid or stayed).
    pub collided: bool,
}

struct Episode {
    spec: EpisodeSpec,
    tokens: Arc<[u32]>,
    pose: Pose,
    steps: usize,
    done: bool,
    field: Arc<DistanceField>,
    expert: GreedyFollower,
}

/// One VLN-CE environment over a [`World`]: `reset` with an episode, then `step` until done.
pub struct Env {
    world: Arc<World>,
    cfg: EnvConfig,
    episode: Option<Episode>,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env")
            .field("scene", &self.world.scene.source)
            .field("episode", &self.episode.as_ref().map(|e| e.spec.episode_id))
            .finish()
    }
}

impl Env {
    pub fn new(world: Arc<World>, cfg: EnvConfig) -> Env {
        Env {
            world,
            cfg,
            episode: None,
        }
    }

    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }

    /// Chooses which sensors are rendered from now on (blind agents need none).
    pub fn set_sensors(&mut self, sensors: SensorSet) {
        self.cfg.sensors = sensors;
    }

    /// Starts `spec`: the agent stands at its start pose, the expert aims at its goal.
    pub fn reset(&mut self, spec: &EpisodeSpec) -> Result<Observations, EnvError> {
        let grid = &self.world.grid;
        if !grid.is_navigable(spec.start.position) {
            return Err(EnvError::StartNotNavigable {
                episode_id: spec.episode_id,
                position: spec.start.position,
            });
        }
        let field = self.world.geodesic.field(spec.goal);
        if !field.distance(spec.start.position).is_finite() {
            return Err(EnvError::GoalUnreachable {
                episode_id: spec.episode_id,
                position: spec.goal,
            });
        }
        let expert_cfg = sasra_nav::ExpertConfig {
            motion: self.cfg.motion.clone(),
            ..self.cfg.expert.clone()
        };
        let expert = GreedyFollower::new(Arc::clone(grid), Arc::clone(&field), &expert_cfg)?;
        self.episode = Some(Episode {
            tokens: spec.instruction_tokens.clone().into(),
            spec: spec.clone(),
            pose: spec.start,
            steps: 0,
            done: false,
            field,
            expert,
        });
        self.observe()
    }

    /// Takes one action. STOP ends the episode where the agent stands; so does the action cap.
    pub fn step(&mut self, action: Action) -> Result<StepResult, EnvError> {
        let max_steps = self.cfg.max_steps;
        let ep = self.episode.as_mut().ok_or(EnvError::NotReset)?;
        if ep.done {
            return Err(EnvError::EpisodeOver);
        }
        let (mut pose, collided) = apply(&self.world.grid, &ep.pose, action, &self.cfg.motion);
        // The episode's height is kept as given: R2R-CE's starts lie on Habitat's navmesh
        // surface (about 7 cm above the scanned floor), and the agent stays on it; the
        // navigable space is one level, so the surface is flat.
        pose.position.y = ep.spec.start.position.y;
        ep.pose = pose;
        ep.steps += 1;
        ep.done = action == Action::Stop || ep.steps >= max_steps;
        let done = ep.done;
        Ok(StepResult {
            observations: self.observe()?,
            done,
            collided,
        })
    }

    /// The agent's current pose.
    pub fn pose(&self) -> Option<Pose> {
        self.episode.as_ref().map(|e| e.pose)
    }

    /// The geodesic distance from the agent to the goal (metres; infinite if unreachable).
    pub fn distance_to_goal_m(&self) -> Option<f32> {
        self.episode
            .as_ref()
            .map(|e| e.field.distance(e.pose.position))
    }

    /// The episode being run.
    pub fn episode(&self) -> Option<&EpisodeSpec> {
        self.episode.as_ref().map(|e| &e.spec)
    }

    fn observe(&mut self) -> Result<Observations, EnvError> {
        let ep = self.episode.as_mut().ok_or(EnvError::NotReset)?;
        // VLN-CE's ShortestPathSensor answers STOP where the follower raises an error.
        let expert_action = ep.expert.next_action(&ep.pose).unwrap_or(Action::Stop);
        let (pose, steps, tokens) = (ep.pose, ep.steps, Arc::clone(&ep.tokens));
        let mut obs = Observations {
            rgb: Vec::new(),
            depth: Vec::new(),
            semantic: Vec::new(),
            instance: Vec::new(),
            rgb_size_px: self.cfg.rgb_size_px,
            depth_size_px: self.cfg.depth_size_px,
            pose,
            instruction_tokens: tokens,
            expert_action,
            steps_taken: steps,
        };
        self.render_into(&mut obs);
        Ok(obs)
    }

    fn render_into(&self, obs: &mut Observations) {
        let s = self.cfg.sensors;
        let w = &self.world;
        if s.rgb {
            let f = w.render(&obs.pose, &self.cfg.rgb_camera(), Outputs::RGB);
            obs.rgb = f.rgb.iter().flatten().copied().collect();
        }
        if s.depth || s.semantic {
            let outputs = Outputs {
                rgb: false,
                depth: s.depth,
                semantic: s.semantic,
            };
            let f: Frame = w.render(&obs.pose, &self.cfg.depth_camera(), outputs);
            if s.depth {
                obs.depth = f.depth_normalized();
            }
            if s.semantic {
                obs.semantic = f.class;
                obs.instance = f.instance;
            }
        }
    }
}
