use crate::{Action, Env, EnvError, EpisodeSpec, Observations, SensorSet, StepResult};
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

impl EpisodeRecord {
    /// The record of an episode `env` was just reset to, `obs` being what reset returned.
    pub fn begin(env: &Env, obs: &Observations) -> EpisodeRecord {
        EpisodeRecord {
            episode_id: env.episode().map_or(0, |e| e.episode_id),
            poses: vec![obs.pose],
            actions: Vec::new(),
            expert_actions: Vec::new(),
            distance_to_goal_m: vec![env.distance_to_goal_m().unwrap_or(f32::INFINITY)],
            collisions: Vec::new(),
            stopped: false,
        }
    }

    /// Takes `action` in `env`, whose agent observed `obs`: records it and replaces `obs` with
    /// what the step observed. The step's `(done, collided)`.
    ///
    /// # Errors
    /// As [`Env::step`]; nothing is recorded then.
    pub fn step(
        &mut self,
        env: &mut Env,
        obs: &mut Observations,
        action: Action,
    ) -> Result<(bool, bool), EnvError> {
        let step = env.step(action)?;
        self.push(env, obs.expert_action, action, &step);
        *obs = step.observations;
        Ok((step.done, step.collided))
    }

    /// Records `action`, taken where the expert would have done `expert_action`, and what
    /// `env.step` answered (`step`); a finished step sets [`EpisodeRecord::stopped`].
    pub fn push(&mut self, env: &Env, expert_action: Action, action: Action, step: &StepResult) {
        self.expert_actions.push(expert_action);
        self.actions.push(action);
        self.collisions.push(step.collided);
        self.poses.push(step.observations.pose);
        self.distance_to_goal_m
            .push(env.distance_to_goal_m().unwrap_or(f32::INFINITY));
        if step.done {
            self.stopped = action == Action::Stop;
        }
    }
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
    let mut rec = EpisodeRecord::begin(env, &obs);
    loop {
        let action = policy.act(&obs);
        let (done, _) = rec.step(env, &mut obs, action)?;
        if done {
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
