"""Gymnasium's API (https://gymnasium.farama.org/api/env/), checked as gymnasium.utils.env_checker
checks it, for every registered environment on 20 seeds; Gymnasium itself has no Debian package, so
these tests state its rules: reset/step signatures and types, observations inside the space,
determinism under a seed (the environment's and its np_random's), every action of the space
accepted, render output, the spec and metadata, and pickling that continues exactly. Then the
MCTS as an agent (knuckle.Planner) against the CLI, and the vectorised environment against single
ones. Run by ctest (Python.pytest) with PYTHONPATH=build/python."""
import copy
import csv
import inspect
import io
import json
import os
import pickle
import subprocess
import threading

import numpy as np
import pytest

import knuckle

MODELS = os.environ["KNUCKLE_MODELS"]
CLI = os.environ.get("KNUCKLE_CLI")
# The seeds of the determinism checks: 20, or KNUCKLE_TEST_SEEDS (the sanitized suite, which looks
# for memory errors in the bindings rather than for a seed that breaks determinism, takes 3).
SEEDS = range(int(os.environ.get("KNUCKLE_TEST_SEEDS", "20")))
IDS = knuckle.registered()


def equivalent(a, b):
    """gymnasium.utils.env_checker's data_equivalence: same types, same values, same dtypes."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equivalent(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(equivalent(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def check_step_result(env, result):
    assert isinstance(result, tuple) and len(result) == 5
    obs, reward, terminated, truncated, info = result
    check_observation(env, obs)
    assert isinstance(reward, (float, int, np.floating, np.integer)) and not isinstance(reward, bool)
    assert np.isfinite(reward)
    assert type(terminated) is bool and type(truncated) is bool  # the checker tests `trunc is False`
    assert isinstance(info, dict)
    return result


def check_observation(env, obs):
    assert isinstance(obs, np.ndarray) and obs.dtype == env.observation_space.dtype
    assert obs.shape == env.observation_space.shape
    assert env.observation_space.contains(obs), obs


@pytest.fixture(scope="module", params=IDS)
def env(request):
    e = knuckle.make(request.param, render_mode="rgb_array", render_size=(64, 48))
    yield e
    e.close()


def test_the_registry_holds_both_grasps_in_both_worlds():
    assert IDS == ["knuckle/FingerPinch-v0", "knuckle/FingerPinchMujoco-v0", "knuckle/FingerWrap-v0",
                   "knuckle/FingerWrapMujoco-v0"]
    with pytest.raises(knuckle.InputError, match="expected one of knuckle/FingerPinch-v0"):
        knuckle.make("knuckle/FingerFist-v0")


def test_spec_metadata_and_spaces(env):
    assert env.spec.id in IDS and env.spec.entry_point == "knuckle.env:FingerEnv"
    assert env.spec.namespace == "knuckle" and env.spec.version == 0
    assert env.spec.max_episode_steps == env.scenario.step_cap and env.spec.nondeterministic is False
    assert env.spec.kwargs["render_mode"] == "rgb_array"
    assert env.render_mode in env.metadata["render_modes"]
    assert isinstance(env.metadata["render_fps"], (int, float)) and env.metadata["render_fps"] > 0
    assert env.action_space.n == 8 and env.action_space.shape == ()
    assert env.observation_space.shape == (7,) and env.observation_space.dtype == np.float64
    assert env.unwrapped is env
    for name in ("reset", "step"):
        assert callable(getattr(env, name))
    params = inspect.signature(env.reset).parameters
    assert {"seed", "options"} <= set(params) and all(params[p].kind == inspect.Parameter.KEYWORD_ONLY
                                                     for p in ("seed", "options"))


@pytest.mark.parametrize("seed", SEEDS)
def test_reset_is_deterministic_under_a_seed(env, seed):
    obs_1, info_1 = env.reset(seed=seed)
    check_observation(env, obs_1)
    assert isinstance(info_1, dict)
    rng_1 = copy.deepcopy(env.np_random)
    obs_2, _ = env.reset()
    check_observation(env, obs_2)
    obs_3, info_3 = env.reset(seed=seed)
    rng_3 = copy.deepcopy(env.np_random)
    obs_4, _ = env.reset()
    assert equivalent(obs_1, obs_3) and equivalent(info_1, info_3)
    assert rng_1.bit_generator.state == rng_3.bit_generator.state
    assert equivalent(obs_2, obs_4)
    env.reset(seed=seed + 1000)
    assert env.np_random.bit_generator.state != rng_1.bit_generator.state
    obs, info = env.reset(seed=seed, options={})
    assert equivalent(obs, obs_1)


@pytest.mark.parametrize("seed", SEEDS)
def test_steps_are_deterministic_under_a_seed_and_every_action_is_accepted(env, seed):
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(12)]
    runs = []
    for _ in range(2):
        env.reset(seed=seed)
        runs.append([check_step_result(env, env.step(a)) for a in actions])
    assert equivalent(runs[0], runs[1])
    # Every action of the space, from the start (where the four "down" actions are at a limit)
    # and after some steps up.
    for ups in (0, 3):
        for a in range(env.action_space.n):
            obs0, info0 = env.reset(seed=seed)
            for _ in range(ups):
                obs0, _, _, _, info0 = env.step(0)
                obs0, _, _, _, info0 = env.step(6)
            obs, reward, terminated, truncated, info = check_step_result(env, env.step(np.int64(a)))
            assert info["action_applied"] == bool(info0["action_mask"][a])
            if not info["action_applied"]:  # a no-op: nothing moves, nothing is paid
                assert np.array_equal(obs, obs0) and reward == 0.0
            assert info["step"] == info0["step"] + 1


def test_render_gives_rgb_frames_and_none_without_a_mode(env):
    env.reset(seed=1)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.shape == (48, 64, 3)
    assert frame.std() > 5
    plain = knuckle.make(env.spec.id)
    plain.reset(seed=1)
    assert plain.render_mode is None and plain.render() is None
    # As the checker does: every declared mode made from the spec, reset and drawn; close twice.
    for mode in env.metadata["render_modes"]:
        made = env.spec.make(render_mode=mode)
        assert made.spec.kwargs["render_mode"] == mode and made.spec.kwargs["render_size"] == (64, 48)
        made.reset()
        assert made.render().shape == (48, 64, 3)
        made.close()
        made.close()
    with pytest.raises(knuckle.InputError, match="render_mode: expected 'rgb_array' or None"):
        knuckle.make(env.spec.id, render_mode="human")


@pytest.mark.parametrize("seed", SEEDS)
def test_pickled_and_deep_copied_environments_continue_exactly(env, seed):
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    for a in rng.integers(0, 8, size=6):
        env.step(a)
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    for c in copies:
        assert c.seed == env.seed and c.spec == env.spec and c is not env
    for a in rng.integers(0, 8, size=6):
        expected = env.step(a)
        for c in copies:
            assert equivalent(c.step(a), expected)
    assert all(equivalent(c.trace, env.trace) for c in copies)


def test_a_scenario_pickles_to_the_same_scenario_to_the_bit():
    s = knuckle.load_scenario(os.path.join(MODELS, "pinch.yaml"),
                              {"goal.angles_deg": [61.3, 33.7, 12.9], "finger.neutral_deg": [47.1, 0.3, 0]})
    back = pickle.loads(pickle.dumps(s))
    assert back.__getstate__()[2] == s.__getstate__()[2]  # the radians themselves, to the bit
    assert back.to_yaml() == s.to_yaml()
    assert np.array_equal(back.goal_deg, s.goal_deg) and np.array_equal(back.neutral_deg, s.neutral_deg)
    assert back.tolerance_deg == s.tolerance_deg


def test_a_fresh_unpickled_environment_resets_as_the_original_would():
    env = knuckle.make("knuckle/FingerWrap-v0", overrides={"finger.sigma": 0.1})
    twin = pickle.loads(pickle.dumps(env))
    a, _ = env.reset()
    b, _ = twin.reset()
    assert env.seed == twin.seed and np.array_equal(a, b)


# The MCTS as an agent: a Python loop equals the CLI's run, for both grasps, both worlds, sigma 0
# and 0.10 (the stiffness redrawn per action).
def cli(*args):
    if not CLI:
        pytest.skip("KNUCKLE_CLI not set")
    run = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return run


@pytest.mark.parametrize("grasp", ["pinch", "wrap"])
@pytest.mark.parametrize("world", ["quasi_static", "mujoco"])
@pytest.mark.parametrize("sigma", [0.0, 0.1])
def test_planner_act_in_a_python_loop_equals_the_cli(tmp_path, grasp, world, sigma):
    path = os.path.join(MODELS, f"{grasp}.yaml")
    overrides = {"planner.iterations": 150, "finger.sigma": sigma, "planner.seed": 4}
    command = "plan" if world == "quasi_static" else "episode"
    sets = [x for k, v in overrides.items() for x in ("--set", f"{k}={v}")]
    if command == "episode":
        cli(command, path, *sets, "--dir", str(tmp_path / "run"))
        summary_file, trace_file = tmp_path / "run" / "summary.json", tmp_path / "run" / "trace.csv"
    else:
        summary_file, trace_file = tmp_path / "s.json", tmp_path / "t.csv"
        cli(command, path, *sets, "--out", str(trace_file), "--summary-json", str(summary_file))
    summary = json.loads(summary_file.read_text())
    rows = list(csv.DictReader(io.StringIO(trace_file.read_text())))

    s = knuckle.load_scenario(path, overrides)
    env = knuckle.FingerEnv(s, world=world)
    planner = knuckle.Planner(s, world=world)
    obs, info = env.reset(seed=4)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(planner.act(obs, info))
        total -= reward
        if terminated or truncated:
            break
    assert info["step"] == summary["steps"] == len(rows) - 1
    assert total == pytest.approx(summary["cost_positive_work_nmm"], rel=1e-12, abs=1e-9)
    assert info["cost_eq2_nmm"] == pytest.approx(summary["cost_eq2_nmm"], rel=1e-12, abs=1e-9)
    assert [knuckle.action_names[int(a)] for a in env.trace["action"][1:]] == [w["action"] for w in rows[1:]]
    assert terminated == (summary["status"] == "reached")
    assert planner.estimator == summary.get("estimator", planner.estimator)  # plan's summary names none


def test_planner_follows_resets_and_says_why_a_run_cannot_go_on():
    s = knuckle.load_scenario(os.path.join(MODELS, "pinch.yaml"), {"planner.iterations": 60})
    env, planner = knuckle.FingerEnv(s), knuckle.Planner(s)
    costs = []
    for seed in (2, 2):
        obs, info = env.reset(seed=seed)
        while True:
            obs, reward, terminated, truncated, info = env.step(planner.act(obs, info))
            if terminated or truncated:
                break
        costs.append(info["cost_positive_work_nmm"])
        assert planner.seed == seed
    assert costs[0] == costs[1]
    stuck = knuckle.load_scenario(os.path.join(MODELS, "pinch.yaml"), {"finger.neutral_deg": [25, 0, 0]})
    env, planner = knuckle.FingerEnv(stuck), knuckle.Planner(stuck)
    obs, info = env.reset(seed=1)
    with pytest.raises(knuckle.PlannerStopped, match="K_max/K_min") as e:
        planner.act(obs, info)
    assert e.value.status == "unreachable"
    with pytest.raises(knuckle.InputError, match="observation"):
        planner.act(np.zeros(5), {})


# The vector of environments, against single environments of the same seeds.
@pytest.mark.parametrize("world", ["quasi_static", "mujoco"])
def test_vector_env_steps_each_environment_as_a_single_one_would(world):
    n, steps = 4, 30
    s = knuckle.load_scenario(os.path.join(MODELS, "wrap.yaml"), {"finger.sigma": 0.1, "planner.step_cap": 12})
    envs = knuckle.VectorFingerEnv(n, s, world=world, threads=2)
    assert envs.num_envs == n and envs.single_action_space.n == 8
    assert envs.observation_space.shape == (n, 7) and envs.action_space.shape == (n,)
    obs, infos = envs.reset(seed=10)
    assert obs.shape == (n, 7) and list(infos["seed"]) == [10, 11, 12, 13]
    singles = [knuckle.FingerEnv(s, world=world) for _ in range(n)]
    expected = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.array(expected))
    rng = np.random.default_rng(3)
    ended = [False] * n
    autoresets = 0
    for _ in range(steps):
        actions = rng.integers(0, 8, size=n)
        obs, rewards, terms, truncs, infos = envs.step(actions)
        assert rewards.dtype == np.float64 and terms.dtype == np.bool_ and truncs.dtype == np.bool_
        for i, e in enumerate(singles):
            if ended[i]:  # NEXT_STEP autoreset: this step resets it, its action ignored, with its next seed
                o, _ = e.reset(seed=e.seed + n)
                autoresets += 1
                r, te, tr, applied = 0.0, False, False, False
            else:
                o, r, te, tr, info = e.step(actions[i])
                applied = info["action_applied"]
            assert np.array_equal(obs[i], o) and rewards[i] == r and terms[i] == te and truncs[i] == tr
            assert infos["action_applied"][i] == applied
            ended[i] = te or tr
            assert infos["seed"][i] == e.seed and np.array_equal(infos["action_mask"][i], e.action_mask())
    assert autoresets >= n  # each met the step cap of 12 at least once in 30 steps
    with pytest.raises(knuckle.InputError, match="actions"):
        envs.step(np.zeros(n + 1, dtype=int))
    with pytest.raises(knuckle.InputError, match="actions"):
        envs.step(np.zeros(n))  # floats are no actions
    for wide in (np.array([0, 2 ** 32 + 1, 0, 0], dtype=np.int64), np.array([0, 0, 2 ** 63, 0], dtype=np.uint64)):
        with pytest.raises(knuckle.InputError, match=r"actions\[\d\]: expected an integer in \[0, 8\)"):
            envs.step(wide)  # not narrowed to a small action


@pytest.mark.parametrize("world, n, steps", [("quasi_static", 16, 50), ("mujoco", 4, 15)])
def test_vector_env_results_do_not_depend_on_the_thread_count(world, n, steps):
    # Eq. 1's batches run on the caller's thread, MuJoCo's on the pool (threads > 1).
    s = knuckle.load_scenario(os.path.join(MODELS, "pinch.yaml"), {"finger.sigma": 0.1, "planner.step_cap": 8})
    out = []
    for threads in (1, 2, 3):
        envs = knuckle.VectorFingerEnv(n, s, world=world, threads=threads)
        obs, _ = envs.reset(seed=0)
        rng = np.random.default_rng(0)
        seen = [obs]
        for _ in range(steps):
            obs, rewards, *_ = envs.step(rng.integers(0, 8, size=n))
            seen += [obs, rewards]
        out.append(seen)
    assert all(equivalent(out[0], o) for o in out[1:])


def test_vector_env_takes_gymnasium_make_vecs_max_episode_steps_and_threads_may_share_it():
    path = os.path.join(MODELS, "pinch.yaml")
    envs = knuckle.VectorFingerEnv(3, path, max_episode_steps=5)
    assert envs.scenario.step_cap == 5
    with pytest.raises(knuckle.InputError, match="max_episode_steps"):
        knuckle.VectorFingerEnv(3, knuckle.load_scenario(path), max_episode_steps=5)
    envs.reset(seed=0)
    errors = []

    def stepper():
        try:
            for _ in range(200):
                envs.step(np.full(3, 6))
        except Exception as e:  # noqa: BLE001  (any failure is the test's)
            errors.append(e)

    threads = [threading.Thread(target=stepper) for _ in range(3)]
    for t in threads:
        t.start()
    for _ in range(50):
        envs.reset()
    for t in threads:
        t.join()
    assert not errors
    obs, *_ = envs.step(np.full(3, 6))
    assert obs.shape == (3, 7)


def test_planner_shared_by_threads_and_reset_under_them_stays_whole():
    s = knuckle.load_scenario(os.path.join(MODELS, "pinch.yaml"), {"planner.iterations": 30})
    planner, env = knuckle.Planner(s), knuckle.FingerEnv(s)
    obs, info = env.reset(seed=1)
    errors = []

    def actor():
        try:
            for _ in range(40):
                planner.act(obs, {"theta_rad": info["theta_rad"]})
        except knuckle.PlannerStopped:
            pass
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    t = threading.Thread(target=actor)
    t.start()
    for seed in range(40):
        planner.reset(seed)
    t.join()
    assert not errors
