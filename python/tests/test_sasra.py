"""The Python package against sasra's own judge: shapes and dtypes of every observation, the
oracle driven from Python giving the evaluator's per-episode results byte for byte, same
actions giving the same observations, gymnasium's checker, and clear errors."""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import sasra

SMALL = {"rgb_size_px": 32, "depth_size_px": 24}


@pytest.fixture(scope="session")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    summary = sasra.generate_benchmark(out, "tiny", seed=3)
    assert [s["split"] for s in summary["splits"]] == ["train", "val_seen", "val_unseen"]
    return out


def split(bench, name="val_seen"):
    return str(bench / name), str(bench / "scenes")


def oracle(obs, slots):
    return obs["shortest_path_sensor"][:, 0].astype(np.int64)


def test_observations_have_habitats_keys_dtypes_and_shapes(bench):
    env = sasra.Env(*split(bench))
    obs = env.reset()
    want = {
        "rgb": (np.uint8, (224, 224, 3)),
        "depth": (np.float32, (256, 256, 1)),
        "semantic": (np.uint32, (256, 256)),
        "semantic_class": (np.uint8, (256, 256)),
        "instruction": (np.int64, (200,)),
        "shortest_path_sensor": (np.float32, (1,)),
        "progress": (np.float32, (1,)),
        "globalgps": (np.float32, (3,)),
        "heading": (np.float32, (1,)),
    }
    assert {k: (v.dtype.type, v.shape) for k, v in obs.items()} == want
    assert 0.0 <= obs["depth"].min() and obs["depth"].max() <= 1.0
    assert obs["progress"][0] == pytest.approx(0.0, abs=0.05)
    ep = env.current_episode
    tokens = list(ep.instruction.instruction_tokens)
    assert list(obs["instruction"][: len(tokens)]) == tokens
    assert not obs["instruction"][len(tokens):].any()
    assert ep.info["geodesic_distance"] > 0
    assert list(obs["globalgps"]) == pytest.approx(ep.start_position)
    # The images are numpy's own buffers, writable, not views of Rust memory.
    assert obs["rgb"].flags.owndata or obs["rgb"].base is not None
    obs["rgb"][0, 0, 0] = 7

    blind = sasra.Env(*split(bench), sensors=["depth"], config=SMALL)
    o = blind.reset()
    assert "rgb" not in o and "semantic" not in o and o["depth"].shape == (24, 24, 1)


def test_the_oracle_through_vectorenv_gives_sasra_evals_episodes(bench, tmp_path):
    """VLN-CE's evaluation loop (auto_reset_done=False, reset_at, pause_at once an episode
    repeats) with the oracle's actions: every episode's info equals its line of the built-in
    oracle's episodes.jsonl, exactly."""
    s, scenes = split(bench)
    stats = sasra.evaluate("oracle", s, scenes, tmp_path / "oracle")
    lines = [json.loads(l) for l in (tmp_path / "oracle" / "episodes.jsonl").read_text().splitlines()]
    expected = {l["episode_id"]: {k: l[k] for k in sasra.METRIC_KEYS} for l in lines}

    envs = sasra.VectorEnv(s, scenes, 3, sensors=[], auto_reset_done=False)
    assert envs.num_envs == 3 and sum(envs.number_of_episodes) == len(lines)
    obs = envs.reset()
    seen = {}
    while envs.num_envs > 0:
        actions = [int(o["shortest_path_sensor"][0]) for o in obs]
        outputs = envs.step(actions)
        obs = [o for o, _, _, _ in outputs]
        current = envs.current_episodes()
        for i in reversed(range(envs.num_envs)):
            _, reward, done, info = outputs[i]
            assert reward == 0.0
            if not done:
                continue
            seen[current[i].episode_id] = info
            obs[i] = envs.reset_at(i)[0]
            if envs.current_episodes()[i].episode_id in seen:
                envs.pause_at(i)
                del obs[i]
    assert seen == expected
    assert stats["success"] == 1.0 and stats["num_episodes"] == len(lines)


def test_python_policies_write_the_same_files_as_the_built_in_oracle(bench, tmp_path):
    s, scenes = split(bench)
    sasra.evaluate("oracle", s, scenes, tmp_path / "builtin")
    sasra.evaluate(oracle, s, scenes, tmp_path / "python", sensors=[], batch=4)
    for f in ["episodes.jsonl", "predictions.json", "stats.json"]:
        assert (tmp_path / "python" / f).read_bytes() == (tmp_path / "builtin" / f).read_bytes(), f


def test_env_lines_equal_the_evaluators(bench, tmp_path):
    s, scenes = split(bench, "val_unseen")
    sasra.evaluate("oracle", s, scenes, tmp_path / "o")
    lines = (tmp_path / "o" / "episodes.jsonl").read_text().splitlines()
    env = sasra.Env(s, scenes, sensors=[])
    ours = []
    for _ in range(env.number_of_episodes):
        obs = env.reset()
        while not env.episode_over:
            obs = env.step(int(obs["shortest_path_sensor"][0]))
        ours.append(env.episode_line())
    assert ours == lines


@pytest.mark.skipif("SASRA_BIN" not in os.environ, reason="SASRA_BIN names a built sasra binary")
def test_the_cli_and_the_package_agree_byte_for_byte(bench, tmp_path):
    s, scenes = split(bench)
    subprocess.run(
        [os.environ["SASRA_BIN"], "eval", "--agent", "oracle", "--split", s, "--scenes", scenes,
         "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    sasra.evaluate(oracle, s, scenes, tmp_path / "py", sensors=[])
    for f in ["episodes.jsonl", "predictions.json", "stats.json"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_same_actions_give_the_same_observations(bench):
    rng = np.random.default_rng(0)
    actions = rng.integers(1, 4, size=25)
    runs = []
    for _ in range(2):
        env = sasra.Env(*split(bench), config=SMALL)
        frames = [env.reset()]
        for a in actions:
            frames.append(env.step(int(a)))
        runs.append(frames)
    for a, b in zip(*runs):
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])


def test_batched_vectorenv_stacks_what_single_envs_give(bench):
    s, scenes = split(bench)
    vec = sasra.VectorEnv(s, scenes, 2, config=SMALL, batched=True)
    one = [sasra.Env(s, scenes, config=SMALL, episodes=[i]) for i in (0, 1)]
    stacked = vec.reset()
    singles = [e.reset() for e in one]
    for k in stacked:
        np.testing.assert_array_equal(stacked[k], np.stack([o[k] for o in singles]))
    obs, rewards, dones, infos = vec.step([1, 2])
    singles = [one[0].step(1), one[1].step(2)]
    for k in obs:
        np.testing.assert_array_equal(obs[k], np.stack([o[k] for o in singles]))
    assert rewards.dtype == np.float32 and dones.dtype == np.bool_ and len(infos) == 2


def test_auto_reset_returns_the_next_episodes_first_observations(bench):
    s, scenes = split(bench)
    vec = sasra.VectorEnv(s, scenes, 1, sensors=[])
    first = vec.current_episodes()
    assert first == [None]
    vec.reset()
    ids = [vec.current_episodes()[0].episode_id]
    _, _, done, info = vec.step(["STOP"])[0]
    assert done and info["steps_taken"] == 1.0
    ids.append(vec.current_episodes()[0].episode_id)
    assert ids[0] != ids[1]
    assert not vec.episode_over()[0]

    quiet = sasra.VectorEnv(s, scenes, 1, sensors=[], info_every_step=False)
    quiet.reset()
    assert quiet.step([1])[0][3] == {}
    _, _, done, info = quiet.step([0])[0]
    assert done and info["steps_taken"] == 2.0 and set(info) == set(sasra.METRIC_KEYS)


def test_gymnasium_checker_passes(bench):
    from gymnasium.utils.env_checker import check_env
    from sasra.gym import VLNEnv

    env = VLNEnv(*split(bench), config=SMALL)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=5)
    assert env.observation_space.contains(obs)
    total, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        obs, r, terminated, truncated, info = env.step(int(obs["shortest_path_sensor"][0]))
        total += r
    assert terminated and info["success"] == 1.0 and total > 2.5


def test_gymnasium_vector_env_resets_by_mask(bench):
    from sasra.gym import VLNVectorEnv

    env = VLNVectorEnv(*split(bench), 2, config=SMALL)
    obs, _ = env.reset()
    assert env.observation_space.contains(obs)
    obs, rewards, terminated, truncated, info = env.step(np.array([0, 1]))
    assert list(terminated) == [True, False] and not truncated.any()
    assert info["steps_taken"].tolist() == [1.0, 1.0]
    obs, _ = env.reset(options={"reset_mask": np.array([True, False])})
    obs, *_ = env.step(np.array([1, 1]))
    assert env.observation_space.contains(obs)


def test_bad_inputs_raise_clear_exceptions(bench, tmp_path):
    s, scenes = split(bench)
    with pytest.raises(sasra.SasraError, match="nowhere"):
        sasra.Env(str(tmp_path / "nowhere"), scenes)
    with pytest.raises(sasra.SasraError, match="rgb_size"):
        sasra.Env(s, scenes, config={"rgb_size": 64})
    with pytest.raises(sasra.SasraError, match="house_"):
        sasra.Env(s, str(tmp_path)).reset()
    with pytest.raises(ValueError, match="unknown sensor"):
        sasra.Env(s, scenes, sensors=["lidar"])
    env = sasra.Env(s, scenes, sensors=[])
    with pytest.raises(sasra.SasraError, match="reset"):
        env.step(1)
    env.reset()
    with pytest.raises(ValueError, match="expected 0"):
        env.step(7)
    with pytest.raises(ValueError, match="unknown action"):
        env.step("JUMP")
    env.step({"action": "STOP"})
    with pytest.raises(sasra.SasraError, match="ended"):
        env.step(1)
    vec = sasra.VectorEnv(s, scenes, 2, sensors=[])
    vec.reset()
    with pytest.raises(ValueError, match="2 running"):
        vec.step([1])
    with pytest.raises(IndexError):
        vec.reset_at(5)
    with pytest.raises(ValueError, match="num_envs"):
        sasra.VectorEnv(s, scenes, 1000)


def test_a_policy_exception_is_raised_again_and_the_run_resumes(bench, tmp_path):
    s, scenes = split(bench)
    calls = {"n": 0}

    class Boom(RuntimeError):
        pass

    def flaky(obs, slots):
        calls["n"] += 1
        if calls["n"] == 30:
            raise Boom("policy fell over")
        return oracle(obs, slots)

    with pytest.raises(Boom, match="fell over"):
        sasra.evaluate(flaky, s, scenes, tmp_path / "run", sensors=[], batch=2)
    assert (tmp_path / "run" / "episodes.partial.jsonl").exists()
    sasra.evaluate(flaky, s, scenes, tmp_path / "run", sensors=[], batch=2)
    sasra.evaluate("oracle", s, scenes, tmp_path / "builtin")
    assert (tmp_path / "run" / "episodes.jsonl").read_bytes() == (
        tmp_path / "builtin" / "episodes.jsonl"
    ).read_bytes()
    with pytest.raises(sasra.SasraError, match="expected 0"):
        sasra.evaluate(lambda o, sl: [9] * len(sl), s, scenes, tmp_path / "bad", sensors=[])


def test_episode_files_round_trip_and_refuse_bad_fields(bench, tmp_path):
    path = bench / "val_seen" / "val_seen.json.gz"
    data = sasra.read_episodes(path)
    assert len(data["episodes"]) == 12 and "instruction_vocab" in data
    sasra.write_episodes(data, tmp_path / "copy.json.gz")
    assert sasra.read_episodes(tmp_path / "copy.json.gz") == data
    data["episodes"][0]["start_rotation"] = [0.0, 0.0]
    with pytest.raises(sasra.SasraError, match="start_rotation"):
        sasra.write_episodes(data, tmp_path / "bad.json.gz")
    assert not (tmp_path / "bad.json.gz").exists()
