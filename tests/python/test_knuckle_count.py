"""Fingers of other knuckle counts through Python: FingerEnv's and VectorFingerEnv's spaces are
sized by the scenario's finger (2N + 2 actions, 2N + 1 observations), every action steps, and the
planner as an agent reaches the 4-knuckle finger's goal at the CLI's cost. Run by ctest
(Python.pytest) with PYTHONPATH=build/python."""
import os

import numpy as np
import pytest

import knuckle

MODELS = os.environ["KNUCKLE_MODELS"]


@pytest.mark.parametrize("name,n", [("finger2.yaml", 2), ("pinch.yaml", 3), ("finger4.yaml", 4)])
def test_spaces_are_sized_by_the_knuckle_count(name, n):
    env = knuckle.FingerEnv(os.path.join(MODELS, name))
    assert env.action_space.n == 2 * n + 2
    assert env.observation_space.shape == (2 * n + 1,)
    assert env.action_names[-2:] == ["T+", "T-"] and env.action_names[2 * n - 2] == f"P{n}+"
    obs, info = env.reset(seed=3)
    assert obs.shape == (2 * n + 1,) and env.observation_space.contains(obs)
    assert info["action_mask"].shape == (2 * n + 2,) and info["theta_rad"].shape == (n,)
    rng = np.random.default_rng(0)
    for _ in range(40):
        obs, reward, terminated, truncated, info = env.step(int(rng.integers(2 * n + 2)))
        assert env.observation_space.contains(obs) and reward <= 0.0
        if terminated or truncated:
            break
    with pytest.raises(knuckle.InputError, match=rf"\[0, {2 * n + 2}\)"):
        env.step(2 * n + 2)
    vec = knuckle.VectorFingerEnv(3, os.path.join(MODELS, name))
    obs, infos = vec.reset(seed=0)
    assert obs.shape == (3, 2 * n + 1) and infos["action_mask"].shape == (3, 2 * n + 2)
    assert vec.single_action_space.n == 2 * n + 2


def test_the_planner_reaches_the_four_knuckle_goal_as_the_cli_does():
    path = os.path.join(MODELS, "finger4.yaml")
    env = knuckle.FingerEnv(path)
    agent = knuckle.Planner(path)
    obs, info = env.reset(seed=1)
    total, terminated = 0.0, False
    for _ in range(600):
        obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
        total -= reward
        if terminated or truncated:
            break
    assert terminated
    assert total == pytest.approx(knuckle.plan(path).cost_positive_work_nmm, rel=1e-12, abs=1e-9)
    with pytest.raises(knuckle.InputError, match="9 numbers"):
        agent.act(np.zeros(7))
