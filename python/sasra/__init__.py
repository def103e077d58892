"""sasra from Python: VLN-CE's environment, benchmark and judge on sasra's Rust simulator.

The surface is habitat-lab's, as VLN-CE's trainers call it, so a PyTorch agent written for
VLN-CE drives it unchanged in shape:

    import sasra
    sasra.generate_benchmark("bench", preset="tiny", seed=0)
    env = sasra.Env("bench/val_seen", "bench")
    obs = env.reset()                    # rgb (224, 224, 3) uint8, depth (256, 256, 1) float32, ...
    while not env.episode_over:
        obs = env.step(int(obs["shortest_path_sensor"][0]))
    env.get_metrics()                    # {"distance_to_goal": ..., "success": 1.0, "spl": ...}

``VectorEnv`` steps many environments at once in Rust threads; ``evaluate`` runs a policy over a
split and writes ``sasra eval``'s ``stats.json``, ``episodes.jsonl`` and ``predictions.json``;
``sasra.gym`` has gymnasium wrappers. Nothing here downloads anything or needs a GPU.
"""

import json as _json
from typing import Any, Callable, Dict, Optional, Sequence, Union

from ._sasra import (
    ACTIONS,
    INSTRUCTION_LENGTH,
    METRIC_KEYS,
    Env,
    Episode,
    Instruction,
    SasraError,
    VectorEnv,
)
from . import _sasra

__all__ = [
    "ACTIONS",
    "INSTRUCTION_LENGTH",
    "METRIC_KEYS",
    "Env",
    "Episode",
    "Instruction",
    "SasraError",
    "VectorEnv",
    "evaluate",
    "generate_benchmark",
    "read_episodes",
    "write_episodes",
]

STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2, 3

PathLike = Union[str, "os.PathLike[str]"]


def generate_benchmark(
    out: PathLike, preset: Union[str, Dict[str, Any]] = "tiny", seed: int = 0
) -> Dict[str, Any]:
    """Generates a benchmark into ``out`` as ``sasra generate`` does: ``scenes/``,
    ``train/``, ``val_seen/``, ``val_unseen/`` in VLN-CE's format, and ``benchmark.json``.

    ``preset`` is ``"tiny"`` (seconds), ``"paper"`` (R2R-CE's sizes) or a dict of
    ``PresetConfig`` fields. Returns the summary ``benchmark.json`` holds.
    """
    return _json.loads(_sasra.generate_benchmark(str(out), preset, seed))


def evaluate(
    policy: Union[str, Callable[..., Sequence[int]]],
    split: PathLike,
    scenes: PathLike,
    out: PathLike,
    *,
    gt: Optional[PathLike] = None,
    config: Optional[Dict[str, Any]] = None,
    sensors: Optional[Sequence[str]] = None,
    batch: int = 8,
    seed: int = 0,
    name: str = "python",
) -> Dict[str, float]:
    """Runs ``policy`` on every episode of ``split`` and writes ``sasra eval``'s files into
    ``out``: ``stats.json`` (VLN-CE's keys), ``episodes.jsonl`` and ``predictions.json``. A run
    stopped part way (an exception, a kill) resumes from its journal when called again with
    the same arguments, and ends with the same bytes.

    ``policy`` is a built-in agent's name (``"random"``, ``"forward"``, ``"oracle"``: as
    ``sasra eval --agent``), or a callable ``policy(observations, slots)``: ``observations``
    is a dict of arrays stacked over the running episodes (the keys of ``VectorEnv``'s batched
    observations, without the ``progress`` oracle), ``slots`` the running episodes' slots
    (ascending, in ``0..batch``, each a subset of the previous call's), and it returns one
    action per slot. A ``policy.start(episodes)`` method, if there is one, is called at the
    start of each wave of ``batch`` episodes (file order) with their ``Episode`` objects.

    Returns the stats (the mean of every metric, and ``num_episodes``).
    """
    if isinstance(policy, str):
        if sensors is not None:
            raise ValueError("sensors: the built-in agents are blind; pass no sensors")
        text = _sasra.evaluate_builtin(
            policy, str(split), str(scenes), str(out), gt=_opt(gt), config=config, seed=seed
        )
    else:
        text = _sasra.evaluate_policy(
            policy,
            str(split),
            str(scenes),
            str(out),
            gt=_opt(gt),
            config=config,
            sensors=None if sensors is None else list(sensors),
            batch=batch,
            seed=seed,
            name=name,
        )
    return _json.loads(text)


def read_episodes(path: PathLike) -> Dict[str, Any]:
    """A VLN-CE ``{split}.json.gz`` as a dict (``episodes``, ``instruction_vocab``), after
    sasra's checks: a wrong field raises ``SasraError`` naming the episode and the field."""
    return _json.loads(_sasra.read_dataset_json(str(path)))


def write_episodes(dataset: Dict[str, Any], path: PathLike) -> None:
    """Writes a VLN-CE dataset dict to ``path`` (gzip JSON, atomically), after the checks
    ``read_episodes`` makes: nothing is written if a field is wrong."""
    _sasra.write_dataset_json(_json.dumps(dataset), str(path))


def _opt(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else str(p)
