"""vigil.env (issue 27, item 4): the PettingZoo and Gymnasium environments
pass the ecosystems' own checkers, reset reproducibly by seed, and the
vector env keeps Gymnasium's shapes and next-step autoreset."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
from conftest import world_path  # noqa: E402

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import gymnasium  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402

import vigil  # noqa: E402
from vigil.env import SingleAgentEnv, SurveillanceEnv, VectorEnv  # noqa: E402


def short(name: str, seconds: float = 1.0) -> vigil.World:
    return vigil.World.load(world_path(name)).with_values(
        {"world.duration": seconds, "world.settle_time": seconds / 2}
    )


@pytest.mark.parametrize("plant", ["kinematic", "physics"])
def test_the_parallel_env_passes_pettingzoos_api_test(plant):
    env = SurveillanceEnv(short("ring-paper.toml"), plant=plant)
    parallel_api_test(env, num_cycles=200)


def test_the_parallel_env_passes_pettingzoos_seed_test():
    parallel_seed_test(lambda: SurveillanceEnv(short("ring-paper.toml")), num_cycles=50)


def test_the_parallel_env_runs_to_truncation_and_rewards_coverage():
    env = SurveillanceEnv(short("ring-paper.toml", 2.0), render_mode="rgb_array")
    obs, infos = env.reset(seed=3)
    assert set(obs) == set(env.possible_agents) == {f"robot_{i}" for i in range(env.world.agents)}
    first = obs["robot_0"]
    assert first.shape == (31,) and first.dtype == np.float32
    assert first[2] == 1.0  # the target is known
    steps, total = 0, 0.0
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: np.zeros(2, np.float32) for a in env.agents})
        steps += 1
        total += rewards["robot_0"]
        assert len(set(rewards.values())) == 1  # the team's reward
    assert steps == round(2.0 / env.world.dt)
    assert all(truncs.values())
    assert 0.0 <= total <= steps
    picture = env.render()
    assert picture.shape == (320, 320, 3) and picture.dtype == np.uint8
    assert (picture != 255).any()


def test_one_seed_gives_one_episode_and_another_seed_another():
    env = SurveillanceEnv(short("hexagon.toml"))
    a, _ = env.reset(seed=5)
    b, _ = env.reset(seed=5)
    c, _ = env.reset(seed=6)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not all(np.array_equal(a[k], c[k]) for k in a)


def test_the_single_agent_env_passes_gymnasiums_checker():
    env = SingleAgentEnv(short("ring-paper.toml"), agent=2, render_mode="rgb_array")
    check_env(env, skip_render_check=False)
    a, _ = env.reset(seed=1)
    b, _ = env.reset(seed=1)
    c, _ = env.reset(seed=2)
    assert np.array_equal(a, b)
    env2 = SingleAgentEnv(short("hexagon.toml"))
    x, _ = env2.reset(seed=1)
    y, _ = env2.reset(seed=2)
    assert not np.array_equal(x, y)


def test_the_single_agents_action_moves_only_that_robot():
    env = SingleAgentEnv(short("hexagon.toml"), agent=0)
    env.reset(seed=1)
    for _ in range(50):
        obs, *_ = env.step(np.array([1.0, 0.0], np.float32))
    # ω = 1 · ω_max (180°/s in hexagon.toml) is what the robot turns at.
    assert obs[1] == pytest.approx(np.pi, rel=1e-6)


def test_the_vector_env_has_gymnasiums_shapes_and_next_step_autoreset():
    world = short("ring-paper.toml", 0.05)  # 5 steps an episode
    m = 3
    env = VectorEnv(world, copies=m)
    n, width = world.agents, 31
    assert env.single_observation_space.shape == (n, width)
    assert env.observation_space.shape == (m, n, width)
    assert env.action_space.shape == (m, n, 2)
    obs, _ = env.reset(seed=10)
    assert obs.shape == (m, n, width) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    # Copy j runs world seed 10 + j: its first observation is the parallel env's.
    single = SurveillanceEnv(world)
    for j in range(m):
        first, _ = single.reset(seed=10 + j)
        assert np.array_equal(obs[j], np.stack([first[f"robot_{i}"] for i in range(n)]))
    zero = np.zeros((m, n, 2))
    for k in range(5):
        obs, rewards, terminated, truncated, _ = env.step(zero)
        assert rewards.shape == (m,) and terminated.shape == (m,) and truncated.shape == (m,)
        assert not terminated.any()
        assert truncated.all() == (k == 4)
    # The step after: every copy starts its next episode (seed + M), reward 0.
    obs, rewards, terminated, truncated, _ = env.step(zero)
    assert not truncated.any() and (rewards == 0).all()
    for j in range(m):
        first, _ = single.reset(seed=10 + j + m)
        assert np.array_equal(obs[j], np.stack([first[f"robot_{i}"] for i in range(n)]))


def test_the_vector_env_steps_each_copy_as_the_parallel_env_does():
    world = short("hexagon.toml", 0.5)
    env = VectorEnv(world, copies=2)
    obs, _ = env.reset(seed=[4, 9])
    single = SurveillanceEnv(world)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(20, 2, world.agents, 2))
    expected = []
    for j, seed in enumerate([4, 9]):
        single.reset(seed=seed)
        for k in range(20):
            o, r, *_ = single.step({f"robot_{i}": actions[k, j, i] for i in range(world.agents)})
        expected.append((np.stack([o[f"robot_{i}"] for i in range(world.agents)]), r["robot_0"]))
    for k in range(20):
        obs, rewards, *_ = env.step(actions[k])
    for j in range(2):
        assert np.array_equal(obs[j], expected[j][0])
        assert rewards[j] == expected[j][1]


def test_worlds_an_env_cannot_be_are_refused():
    with pytest.raises(ValueError, match="finite"):
        SurveillanceEnv(vigil.World.load(world_path("hexagon.toml")).with_values({"agent.accel_max": float("inf")}))
