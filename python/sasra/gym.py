"""gymnasium wrappers over sasra's environments, for RL code (``pip install gymnasium``).

``VLNEnv`` is a ``gymnasium.Env``: ``reset(seed=..., options=...)`` draws an episode of the
split with the env's seeded generator (or takes ``options={"episode_index": i}``), ``step``
returns ``(obs, reward, terminated, truncated, info)`` with ``terminated`` = STOP called and
``truncated`` = the action cap reached, ``info`` VLN-CE's metrics so far.

The reward is habitat-baselines' navigation reward (``NavRLEnv``), not part of VLN-CE's
imitation tasks: the decrease of the geodesic distance to the goal, plus ``slack_reward`` every
step, plus ``success_reward`` on a successful STOP (habitat's defaults: -0.01 and 2.5).

``VLNVectorEnv`` is a ``gymnasium.vector.VectorEnv`` over ``sasra.VectorEnv`` (stepped in Rust
threads), with autoreset disabled (VLN-CE's ``auto_reset_done=False``): reset finished
environments with ``reset(options={"reset_mask": mask})``.
"""

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np
import gymnasium
from gymnasium import spaces

from . import Env, VectorEnv

__all__ = ["VLNEnv", "VLNVectorEnv", "observation_space"]

_CAMERAS = ("rgb", "depth", "semantic")


def observation_space(
    config: Optional[Dict[str, Any]] = None, sensors: Optional[Sequence[str]] = None
) -> spaces.Dict:
    """The observation space of an environment built with ``config`` and ``sensors``."""
    config = config or {}
    rgb = int(config.get("rgb_size_px", 224))
    dep = int(config.get("depth_size_px", 256))
    on = set(_CAMERAS if sensors is None else sensors)
    if sensors is None and "sensors" in config:
        on = {k for k in _CAMERAS if config["sensors"].get(k, True)}
    f32 = np.float32
    s: Dict[str, spaces.Space] = {}
    if "rgb" in on:
        s["rgb"] = spaces.Box(0, 255, (rgb, rgb, 3), np.uint8)
    if "depth" in on:
        s["depth"] = spaces.Box(0.0, 1.0, (dep, dep, 1), f32)
    if "semantic" in on:
        s["semantic"] = spaces.Box(0, np.iinfo(np.uint32).max, (dep, dep), np.uint32)
        s["semantic_class"] = spaces.Box(0, 255, (dep, dep), np.uint8)
    s["instruction"] = spaces.Box(0, np.iinfo(np.int32).max, (200,), np.int64)
    s["shortest_path_sensor"] = spaces.Box(0.0, 3.0, (1,), f32)
    # Progress is negative when the agent is farther from the goal than at the start.
    s["progress"] = spaces.Box(-np.inf, 1.0, (1,), f32)
    s["globalgps"] = spaces.Box(-np.inf, np.inf, (3,), f32)
    s["heading"] = spaces.Box(-np.pi, np.pi, (1,), f32)
    return spaces.Dict(s)


class VLNEnv(gymnasium.Env):
    """One VLN-CE environment over a split, as a ``gymnasium.Env``."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        split: str,
        scenes: str,
        *,
        gt: Optional[str] = None,
        config: Optional[Dict[str, Any]] = None,
        sensors: Optional[Sequence[str]] = None,
        render_mode: Optional[str] = None,
        success_reward: float = 2.5,
        slack_reward: float = -0.01,
    ) -> None:
        self._env = Env(
            str(split),
            str(scenes),
            gt=gt,
            config=config,
            sensors=None if sensors is None else list(sensors),
        )
        self._indices = [e.index for e in self._env.episodes]
        self.observation_space = observation_space(config, sensors)
        self.action_space = spaces.Discrete(4)
        self.render_mode = render_mode
        self.success_reward = success_reward
        self.slack_reward = slack_reward
        self._last: Optional[Dict[str, np.ndarray]] = None
        self._distance = 0.0

    @property
    def sasra_env(self) -> Env:
        """The habitat-style environment underneath."""
        return self._env

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, np.ndarray], Dict[str, Any]]:
        super().reset(seed=seed)
        index = (options or {}).get("episode_index")
        if index is None:
            index = self._indices[int(self.np_random.integers(len(self._indices)))]
        obs = self._env.reset(episode_index=int(index))
        self._last = obs
        info = self._env.get_metrics()
        self._distance = info["distance_to_goal"]
        return obs, info

    def step(
        self, action: Any
    ) -> Tuple[Dict[str, np.ndarray], float, bool, bool, Dict[str, Any]]:
        obs = self._env.step(int(action))
        self._last = obs
        info = self._env.get_metrics()
        distance = info["distance_to_goal"]
        reward = self.slack_reward + (self._distance - distance)
        self._distance = distance
        over = self._env.episode_over
        terminated = over and int(action) == 0
        truncated = over and not terminated
        if terminated and info["success"] == 1.0:
            reward += self.success_reward
        return obs, float(reward), terminated, truncated, info

    def render(self) -> Optional[np.ndarray]:
        if self._last is None or "rgb" not in self._last:
            return None
        return self._last["rgb"]

    def close(self) -> None:
        self._env.close()


class VLNVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` VLN-CE environments stepped together in Rust threads, as a
    ``gymnasium.vector.VectorEnv``; environment i runs the split's episodes whose index is
    i mod ``num_envs``, in file order. Reward 0 and ``info`` the metrics (VLN-CE's
    ``VLNCEDaggerEnv``); autoreset disabled."""

    metadata = {"autoreset_mode": gymnasium.vector.AutoresetMode.DISABLED}

    def __init__(
        self,
        split: str,
        scenes: str,
        num_envs: int,
        *,
        gt: Optional[str] = None,
        config: Optional[Dict[str, Any]] = None,
        sensors: Optional[Sequence[str]] = None,
    ) -> None:
        self._env = VectorEnv(
            str(split),
            str(scenes),
            num_envs,
            gt=gt,
            config=config,
            sensors=None if sensors is None else list(sensors),
            auto_reset_done=False,
            batched=True,
        )
        self.num_envs = num_envs
        self.single_observation_space = observation_space(config, sensors)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gymnasium.vector.utils.batch_space(
            self.single_action_space, num_envs
        )
        self._obs: Optional[Dict[str, np.ndarray]] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, np.ndarray], Dict[str, Any]]:
        mask = (options or {}).get("reset_mask")
        if mask is None or self._obs is None:
            self._obs = self._env.reset()
        else:
            for i in np.flatnonzero(mask):
                one = self._env.reset_at(int(i))
                for k, v in one.items():
                    self._obs[k][i] = v[0]
        return {k: v.copy() for k, v in self._obs.items()}, {}

    def step(self, actions: Any):
        obs, rewards, dones, infos = self._env.step([int(a) for a in actions])
        self._obs = obs
        actions = np.asarray(actions)
        terminated = dones & (actions == 0)
        truncated = dones & ~terminated
        info = {k: np.array([i[k] for i in infos]) for k in infos[0]} if infos else {}
        return obs, rewards.astype(np.float64), terminated, truncated, info

    def close_extras(self, **kwargs: Any) -> None:
        self._env.close()
