use crate::{Action, Env, EnvError, EpisodeSpec, Observations, SensorSet};
use sasra_scene::Pose;
use serde::{Deserialize, Serialize};

/// An agent: anything that picks an action from what it observes. The environment defines
/// this trait and agents implement it, so the simulator never depends on a model.
pub trait Policy {
    /// The sensors this agent reads; the environment renders only these.
    fn sensors(&self) -> SensorSet {
        SensorSet::ALL
    }

    /// Called once at the start of each episode.
    fn reset(&mut self, episode: &EpisodeSpec);

    /// The next action.
    fn act(&mut self, observations: &Observations) -> Action;
}

/// Everything that happened in one episode, step by step: `poses[0]` is the start and
/// `poses[i + 1]` the pose after `actions[i]`; `expert_actions[i]` is what the expert would
/// have done at `poses[i]`; `distance_to_goal_m[i]` is the geodesic distance at `poses[i]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    pub episode_id: u64,
    pub poses: Vec<Pose>,
    pub actions: Vec<Action>,
    pub expert_actions: Vec<Action>,
    pub distance_to_goal_m: Vec<f32>,
    pub collisions: Vec<bool>,
    /// The agent called STOP (rather than running out of actions).
    pub stopped: bool,
}

/// Runs `policy` on `episode` until it stops or reaches the action cap.
pub fn rollout(
    env: &mut Env,
    policy: &mut dyn Policy,
    episode: &EpisodeSpec,
) -> Result<EpisodeRecord, EnvError> {
    env.set_sensors(policy.sensors());
    policy.reset(episode);
    let mut obs = env.reset(episode)?;
    let mut rec = EpisodeRecord {
        episode_id: episode.episode_id,
        poses: vec![obs.pose],
        actions: Vec::new(),
        expert_actions: Vec::new(),
        distance_to_goal_m: vec![env.distance_to_goal_m().unwrap_or(f32::INFINITY)],
        collisions: Vec::new(),
        stopped: false,
    };
    loop {
        let action = policy.act(&obs);
        rec.expert_actions.push(obs.expert_action);
        let step = env.step(action)?;
        rec.actions.push(action);
        rec.collisions.push(step.collided);
        rec.poses.push(step.observations.pose);
        rec.distance_to_goal_m
            .push(env.distance_to_goal_m().unwrap_or(f32::INFINITY));
        obs = step.observations;
        if step.done {
            rec.stopped = action == Action::Stop;
            return Ok(rec);
        }
    }
}

/// The expert as an agent: it does what VLN-CE's `ShortestPathSensor` says, and reads no
/// images.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExpertPolicy;

impl Policy for ExpertPolicy {
    fn sensors(&self) -> SensorSet {
        SensorSet::NONE
    }

    fn reset(&mut self, _episode: &EpisodeSpec) {}

    fn act(&mut self, observations: &Observations) -> Action {
        observations.expert_action
    }
}

/// Another agent with its sensors overridden: `WithSensors(agent, SensorSet::ALL)` makes a
/// blind agent run with every camera rendering, to measure what evaluation costs with
/// rendering on. The actions are the inner agent's.
#[derive(Debug)]
pub struct WithSensors<P>(pub P, pub SensorSet);

impl<P: Policy> Policy for WithSensors<P> {
    fn sensors(&self) -> SensorSet {
        self.1
    }

    fn reset(&mut self, episode: &EpisodeSpec) {
        self.0.reset(episode);
    }

    fn act(&mut self, observations: &Observations) -> Action {
        self.0.act(observations)
    }
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn sensors(&self) -> SensorSet {
        (**self).sensors()
    }

    fn reset(&mut self, episode: &EpisodeSpec) {
        (**self).reset(episode);
    }

    fn act(&mut self, observations: &Observations) -> Action {
        (**self).act(observations)
    }
}
