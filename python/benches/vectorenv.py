"""Speed of the Python path against the Rust one, on the same episodes and the same actions.

    python python/benches/vectorenv.py --sasra target/release/sasra --bench <benchmark dir> --episodes 96

1. Rust: ``sasra eval --agent forward --render`` (every camera rendering at 224/256 px though
   the agent is blind; episodes in parallel on all cores) and without ``--render``.
2. Python: ``sasra.VectorEnv(n)`` replaying each episode's actions from the Rust run's
   ``episodes.jsonl``, with every sensor (infos every step, and only at episodes' ends), and
   with none.
3. The boundary: one ``sasra.Env`` stepped with no sensor, its scene loaded, in microseconds.

Both runs include loading the scenes.

Steps per second count environment steps (each episode's ``steps_taken``). Prints one JSON
object; the figures of docs/results.md come from it.
"""

import argparse
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import sasra


def subset_split(src: Path, n: int, out: Path) -> Path:
    """The first ``n`` episodes of the split ``src`` as a split of their own."""
    name = src.name
    data = sasra.read_episodes(src / f"{name}.json.gz")
    data["episodes"] = data["episodes"][:n]
    out.mkdir(parents=True, exist_ok=True)
    sasra.write_episodes(data, out / f"{out.name}.json.gz")
    shutil.copy(src / f"{name}_gt.json.gz", out / f"{out.name}_gt.json.gz")
    return out


def rust(binary: str, split: Path, scenes: Path, out: Path, render: bool) -> float:
    cmd = [binary, "eval", "--agent", "forward", "--split", str(split), "--scenes", str(scenes),
           "--out", str(out)]
    if render:
        cmd.append("--render")
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t


def python(split: Path, scenes: Path, n: int, actions: dict, sensors, every=True) -> float:
    """Wall seconds for ``VectorEnv(n)`` to run every episode of the split once, replaying
    ``actions[episode_id]`` (auto-reset on, each environment through its own episodes)."""
    envs = sasra.VectorEnv(str(split), str(scenes), n, sensors=sensors, info_every_step=every)
    left = list(envs.number_of_episodes)
    t = time.perf_counter()
    envs.reset()
    cursor = [0] * n
    while envs.num_envs > 0:
        current = envs.current_episodes()
        step = [actions[e.episode_id][cursor[i]] for i, e in enumerate(current)]
        outputs = envs.step(step)
        for i in reversed(range(envs.num_envs)):
            cursor[i] += 1
            if outputs[i][2]:
                cursor[i] = 0
                left[i] -= 1
                if left[i] == 0:
                    envs.pause_at(i)
                    del cursor[i], left[i]
    return time.perf_counter() - t


def boundary_us(split: Path, scenes: Path, steps: int = 5000) -> float:
    """Microseconds per ``Env.step`` with no sensor, the scene already loaded: the boundary
    (an action in, a dict of small arrays out) plus the Rust step itself (motion and the
    expert's next action), so an upper bound on what crossing costs."""
    env = sasra.Env(str(split), str(scenes), sensors=[])
    env.reset()
    t = time.perf_counter()
    for k in range(steps):
        env.step(1 + k % 3)
        if env.episode_over:
            env.reset()
    return (time.perf_counter() - t) / steps * 1e6


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sasra", required=True, help="the sasra binary (release)")
    p.add_argument("--bench", type=Path, required=True, help="a benchmark directory")
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=int, default=96)
    p.add_argument("--envs", type=int, default=8)
    a = p.parse_args()
    tmp = Path(tempfile.mkdtemp())
    split = subset_split(a.bench / a.split, a.episodes, tmp / "split")
    scenes = a.bench / "scenes"
    rust_render = rust(a.sasra, split, scenes, tmp / "rust-render", True)
    rust_blind = rust(a.sasra, split, scenes, tmp / "rust-blind", False)
    lines = [json.loads(l) for l in (tmp / "rust-render" / "episodes.jsonl").read_text().splitlines()]
    actions = {l["episode_id"]: l["actions"] for l in lines}
    steps = sum(len(v) for v in actions.values())
    py_render = python(split, scenes, a.envs, actions, None)
    py_render_end = python(split, scenes, a.envs, actions, None, every=False)
    py_blind = python(split, scenes, a.envs, actions, [])
    report = {
        "episodes": len(lines),
        "steps": steps,
        "envs": a.envs,
        "cores": os.cpu_count(),
        "rust_render_steps_per_s": steps / rust_render,
        "python_render_steps_per_s": steps / py_render,
        "python_over_rust_render": rust_render / py_render,
        # infos only at an episode's end (info_every_step=False), all VLN-CE's trainers read
        "python_render_info_at_end_steps_per_s": steps / py_render_end,
        "python_info_at_end_over_rust_render": rust_render / py_render_end,
        "rust_blind_steps_per_s": steps / rust_blind,
        "python_blind_steps_per_s": steps / py_blind,
        "env_step_no_sensors_us": boundary_us(split, scenes),
    }
    print(json.dumps(report, indent=2))
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
