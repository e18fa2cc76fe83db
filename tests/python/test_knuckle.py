"""The Python package against the command line: same scenario, same seed, same costs; the
environment in both worlds; bad input raises knuckle.InputError with the CLI's message and never
takes the interpreter down. Run by ctest (Python.pytest) with PYTHONPATH=build/python."""
import csv
import json
import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
import pytest

import knuckle

CLI = os.environ["KNUCKLE_CLI"]
MODELS = os.environ["KNUCKLE_MODELS"]
EXAMPLES = os.environ.get("KNUCKLE_EXAMPLES", "")
PINCH = os.path.join(MODELS, "pinch.yaml")
WRAP = os.path.join(MODELS, "wrap.yaml")


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def cli_run(command, scenario, *flags):
    """Runs a CLI command with a trace and a summary; returns (summary, trace rows)."""
    with tempfile.TemporaryDirectory() as d:
        summary = os.path.join(d, "s.json")
        if command == "episode":
            run = cli(command, scenario, *flags, "--dir", os.path.join(d, "run"))
            trace = os.path.join(d, "run", "trace.csv")
            with open(os.path.join(d, "run", "summary.json")) as f:
                s = json.load(f)
        else:
            trace = os.path.join(d, "t.csv")
            run = cli(command, scenario, *flags, "--out", trace, "--summary-json", summary)
            with open(summary) as f:
                s = json.load(f)
        assert run.returncode in (0, 3, 4), run.stderr
        with open(trace) as f:
            rows = list(csv.DictReader(f))
    return s, rows


def total_pw(summary):
    for key in ("cost_positive_work_nmm", "positive_work_nmm"):
        if key in summary:
            return summary[key]
    return summary["cost"]["positive_work_nmm"]


def test_plan_and_optimal_give_the_cli_costs():
    for scenario, flags, over in [(PINCH, ["--seed", "3", "--sigma", "0.1", "--iters", "60"],
                                   {"planner.seed": 3, "finger.sigma": 0.1, "planner.iterations": 60}),
                                  (WRAP, [], {})]:
        summary, rows = cli_run("plan", scenario, *flags)
        r = knuckle.plan(knuckle.load_scenario(scenario, over))
        assert r.steps == len(rows) - 1
        assert r.cost_positive_work_nmm == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
        assert r.cost_eq2_nmm == pytest.approx(float(rows[-1]["cum_eq2_nmm"]), abs=1e-6)
        assert r.status == summary["status"]
        assert [int(a) for a in r.trace["action"][1:]] == [knuckle.action_names.index(w["action"]) for w in rows[1:]]
    # The stiffness posterior probes first: the environment-free plan counts it as the CLI does.
    summary, rows = cli_run("plan", PINCH, "--plant-noise", "per_episode", "--sigma", "0.1", "--seed", "4",
                            "--set", "belief.estimator=posterior")
    r = knuckle.plan(knuckle.load_scenario(PINCH, {"plant.noise": "per_episode", "finger.sigma": 0.1,
                                                   "planner.seed": 4, "belief.estimator": "posterior"}))
    assert r.probe_steps == summary["probe_steps"] > 0
    assert r.cost_positive_work_nmm == pytest.approx(summary["cost_positive_work_nmm"], abs=1e-9)
    assert [rows[i]["action"] for i in range(1, r.probe_steps + 1)] == ["T+"] * r.probe_steps
    summary, rows = cli_run("optimal", PINCH, "--plant-noise", "per_episode", "--sigma", "0.1", "--seed", "4")
    oracle = knuckle.optimal(knuckle.load_scenario(PINCH, {"plant.noise": "per_episode", "finger.sigma": 0.1,
                                                           "planner.seed": 4}))
    assert oracle.method == "oracle" == summary["method"]
    assert oracle.cost_positive_work_nmm == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
    summary, rows = cli_run("optimal", PINCH, "--sigma", "0.05", "--seed", "2")
    mdp = knuckle.optimal(knuckle.load_scenario(PINCH, {"finger.sigma": 0.05, "planner.seed": 2}))
    assert mdp.method == "lattice-mdp" == summary["method"]
    assert mdp.cost_positive_work_nmm == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
    assert summary["expected_nmm"] > 0
    summary, rows = cli_run("optimal", PINCH)
    o = knuckle.optimal(PINCH)
    assert o.reached and o.method == "optimal"
    assert o.cost_positive_work_nmm == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)


def test_traces_are_views_of_the_result_not_copies():
    r = knuckle.plan(knuckle.load_scenario(PINCH, {"planner.iterations": 30}))
    theta = r.trace["theta_deg"]
    assert theta.shape == (r.steps + 1, 3) and theta.dtype == np.float64
    assert np.shares_memory(theta, r.trace["theta_deg"])  # two looks, one buffer: no copy
    assert not theta.flags.writeable
    assert theta[0] == pytest.approx(r.trace["theta_pred_deg"][0])
    assert r.trace["cum_positive_work_nmm"][-1] == pytest.approx(r.cost_positive_work_nmm)
    del r  # the array keeps its result alive
    assert np.isfinite(theta).all() and theta[0][0] == pytest.approx(50.0)


def test_overrides_and_their_errors_match_the_cli():
    s = knuckle.load_scenario(PINCH, {"finger.neutral_deg": np.array([45.0, 0, 0]), "planner.seed": np.int64(4),
                                      "goal.name": "pinch45"})
    assert s.neutral_deg[0] == pytest.approx(45) and s.seed == 4 and s.goal_name == "pinch45"
    for key, value in [("planner.iterations", -5), ("finger.sigma", 2), ("planner.iters", 5)]:
        with pytest.raises(knuckle.InputError) as e:
            knuckle.load_scenario(PINCH, {key: value})
        run = cli("plan", PINCH, "--set", f"{key}={json.dumps(value)}")
        assert run.returncode == 2
        assert str(e.value) in run.stderr, (str(e.value), run.stderr)  # the same message
        assert key in str(e.value)
    for bad in [{"planner.iterations": {"a": 1}}, {"finger.sigma": float("nan")}, {3: 1}]:
        with pytest.raises(knuckle.InputError):
            knuckle.load_scenario(PINCH, bad)
    with pytest.raises(knuckle.InputError, match="finger.sigma"):
        knuckle.load_scenario(PINCH, {"finger.sigma": "lots"})
    with pytest.raises(knuckle.InputError, match="nowhere.yaml"):
        knuckle.load_scenario(os.path.join(MODELS, "nowhere.yaml"))
    with pytest.raises(knuckle.InputError, match="gripper"):
        knuckle.plan(os.path.join(MODELS, "gripper_pinch.yaml"))
    with pytest.raises(TypeError):
        knuckle.plan(42)


def replay(env, seed, actions):
    obs, info = env.reset(seed=seed)
    total, terminated = 0.0, False
    for a in actions:
        if terminated:  # a lucky draw of another seed passes the goal test sooner
            break
        assert info["action_mask"][a] == 1
        obs, reward, terminated, truncated, info = env.step(a)
        total += reward
        assert not truncated
    return obs, total, terminated, info


def test_environment_on_eq1_replays_the_cli_plan_with_its_costs():
    summary, rows = cli_run("plan", PINCH, "--seed", "5", "--sigma", "0.1", "--iters", "60")
    actions = [knuckle.action_names.index(w["action"]) for w in rows[1:]]
    env = knuckle.FingerEnv(knuckle.load_scenario(PINCH, {"finger.sigma": 0.1}), world="quasi_static")
    assert env.action_space.n == 8 and env.observation_space.shape == (7,)
    obs, total, terminated, info = replay(env, 5, actions)
    assert terminated == (summary["status"] == "reached")
    assert -total == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
    assert info["cost_eq2_nmm"] == pytest.approx(float(rows[-1]["cum_eq2_nmm"]), abs=1e-6)
    last = rows[-1]
    assert obs[:3] == pytest.approx([float(last[f"theta{j}_deg"]) for j in (1, 2, 3)], abs=1e-4)
    assert obs[6] == pytest.approx(float(last["t_n"]))
    assert env.observation_space.contains(obs)
    first = env.trace["theta_deg"]
    assert first.shape == (len(actions) + 1, 3)
    # Another seed draws other stiffnesses: other angles for the same actions.
    replay(env, 6, actions)
    again = env.trace["theta_deg"]
    n = min(len(first), len(again))
    assert n > 10 and not np.allclose(first[:n], again[:n])


def test_environment_on_eq1_with_a_per_episode_error_replays_the_cli_plan():
    summary, rows = cli_run("plan", WRAP, "--seed", "3", "--sigma", "0.1", "--plant-noise", "per_episode")
    actions = [knuckle.action_names.index(w["action"]) for w in rows[1:]]
    env = knuckle.FingerEnv(knuckle.load_scenario(WRAP, {"finger.sigma": 0.1, "plant.noise": "per_episode"}))
    obs, total, terminated, info = replay(env, 3, actions)
    assert terminated == (summary["status"] == "reached")
    assert -total == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)


def test_environment_reads_through_the_sensor_noise_and_charges_the_true_angles():
    # plant.sensor_noise_deg: the environment reads the world as knuckle plan does.
    summary, rows = cli_run("plan", PINCH, "--seed", "5", "--set", "plant.sensor_noise_deg=0.5")
    actions = [knuckle.action_names.index(w["action"]) for w in rows[1:]]
    env = knuckle.FingerEnv(knuckle.load_scenario(PINCH, {"plant.sensor_noise_deg": 0.5}))
    obs, total, terminated, info = replay(env, 5, actions)
    assert terminated == (summary["status"] == "reached")
    assert -total == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
    # The readings are not the noise-free Eq. 1 angles the same controls give.
    clean = knuckle.FingerEnv(PINCH)
    obs_clean, _, _, _ = replay(clean, 5, actions)
    assert not np.allclose(obs, obs_clean)


def test_environment_on_mujoco_replays_the_cli_episode_with_its_costs():
    summary, rows = cli_run("episode", PINCH, "--seed", "2", "--iters", "40", "--set", "plant.noise=per_episode",
                            "--sigma", "0.1")
    actions = [knuckle.action_names.index(w["action"]) for w in rows[1:]]
    s = knuckle.load_scenario(PINCH, {"planner.iterations": 40, "plant.noise": "per_episode", "finger.sigma": 0.1})
    env = knuckle.FingerEnv(s, world="mujoco", render_mode="rgb_array", render_size=(160, 120))
    obs, total, terminated, info = replay(env, 2, actions)
    assert -total == pytest.approx(float(rows[-1]["cum_positive_work_nmm"]), abs=1e-6)
    assert obs[:3] == pytest.approx([float(rows[-1][f"theta{j}_deg"]) for j in (1, 2, 3)], abs=1e-5)
    assert terminated == (summary["status"] == "reached")
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # a drawn scene, not a blank buffer
    env.reset(seed=2)
    start = env.render()
    assert start.std() > 10 and not np.array_equal(start, frame)  # the finger moved back to its start


def test_renderers_side_by_side_each_draw_their_own_frames():
    # Several OSMesa contexts in one process: each render makes its own current, and freeing one
    # leaves the others drawing (they had drawn black frames).
    a, b = (knuckle.FingerEnv(p, render_mode="rgb_array", render_size=(64, 48)) for p in (PINCH, WRAP))
    a.reset(seed=1)
    b.reset(seed=1)
    first = a.render()
    knuckle.render(PINCH, knuckle.optimal(PINCH), width=32, height=24)
    assert np.array_equal(a.render(), first) and b.render().std() > 10
    del a
    assert b.render().std() > 10
    # From another thread too.
    out = {}
    t = threading.Thread(target=lambda: out.setdefault("frame", b.render()))
    t.start()
    t.join()
    assert out["frame"].std() > 10


def test_threads_sharing_an_environment_do_not_corrupt_it():
    env = knuckle.FingerEnv(PINCH)
    env.reset(seed=1)
    errors = []

    def stepper():
        for _ in range(300):
            try:
                env.step(6 if env.action_mask()[6] else 7)
            except (knuckle.InputError, RuntimeError) as e:  # a reset between the mask and the step
                errors.append(e)

    def resetter():
        for _ in range(100):
            env.reset(seed=1)

    threads = [threading.Thread(target=stepper), threading.Thread(target=resetter)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    obs, info = env.reset(seed=1)
    assert obs[0] == pytest.approx(50) and info["step"] == 0
    with pytest.raises(RuntimeError, match="reset"):
        knuckle._knuckle._Env(knuckle.load_scenario(PINCH), "quasi_static").last_row
    with pytest.raises(knuckle.InputError, match="MiB"):
        knuckle.render(PINCH, knuckle.optimal(PINCH), width=1920, height=1080, frames_per_step=100)
    with pytest.raises(knuckle.InputError, match="gripper"):
        knuckle.render(os.path.join(MODELS, "gripper_pinch.yaml"), knuckle.optimal(PINCH))


def test_bad_actions_raise_and_the_interpreter_lives_on():
    env = knuckle.FingerEnv(PINCH)
    with pytest.raises(RuntimeError):
        env.step(0)
    env.reset(seed=1)
    for bad in [8, -1, 2.5, True, "P1+", None]:
        with pytest.raises(knuckle.InputError, match="action"):
            env.step(bad)
    # P1 is 0 already: Gymnasium's rule, a no-op that costs nothing; strict_actions refuses it.
    obs0 = env._env.observation
    obs, reward, terminated, truncated, info = env.step(knuckle.action_names.index("P1-"))
    assert not info["action_applied"] and reward == 0 and np.array_equal(obs, obs0) and info["step"] == 1
    strict = knuckle.FingerEnv(PINCH, strict_actions=True)
    strict.reset(seed=1)
    with pytest.raises(knuckle.InputError, match=r"FingerEnv.step: action: 1 \(P1-\) is not available"):
        strict.step(knuckle.action_names.index("P1-"))
    env.reset(seed=1)
    with pytest.raises(knuckle.InputError, match="world"):
        knuckle.FingerEnv(PINCH, world="water")
    with pytest.raises(knuckle.InputError, match="seed"):
        env.reset(seed=-1)
    obs, reward, terminated, truncated, info = env.step(np.int64(0))  # still usable
    assert obs[3] > 0 and reward <= 0
    # A whole run to the goal by the exact optimum's actions; a step after it is refused.
    o = knuckle.optimal(PINCH)
    obs, total, terminated, info = replay(env, 1, [int(a) for a in o.trace["action"][1:]])
    assert terminated and -total == pytest.approx(o.cost_positive_work_nmm, abs=1e-9)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_render_draws_the_frames_of_a_result_and_writes_video():
    r = knuckle.optimal(PINCH)
    frames = knuckle.render(PINCH, r, width=64, height=48, frames_per_step=2)
    assert frames.shape == (1 + 2 * r.steps, 48, 64, 3) and frames.dtype == np.uint8
    assert not np.array_equal(frames[0], frames[-1])  # the finger closed
    with pytest.raises(knuckle.InputError, match="width"):
        knuckle.render(PINCH, r, width=0)
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "pinch.mp4")
        assert knuckle.render(PINCH, r, width=160, height=120, mp4=out) is None
        probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                                "stream=nb_read_frames,width", "-of", "csv=p=0", out], capture_output=True, text=True)
        width, n = probe.stdout.strip().split(",")
        assert int(width) == 160 and int(n) > r.steps


def test_long_calls_release_the_gil():
    s = knuckle.load_scenario(PINCH, {"planner.iterations": 400, "finger.sigma": 0.1})
    done = threading.Event()
    ticks = 0

    def work():
        knuckle.plan(s)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert ticks > 20  # this thread ran while the plan did


def test_the_example_runs():
    if not EXAMPLES:
        pytest.skip("KNUCKLE_EXAMPLES not set")
    run = subprocess.run([sys.executable, os.path.join(EXAMPLES, "python", "drive_finger.py"), PINCH],
                         capture_output=True, text=True, env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    assert "replayed in MuJoCo" in run.stdout
    run = subprocess.run([sys.executable, os.path.join(EXAMPLES, "python", "planner_agent.py")],
                         capture_output=True, text=True, env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    assert "MCTS (knuckle.Planner)   reached" in run.stdout and "random (masked)" in run.stdout


def test_gymnasium_spaces_are_used_when_gymnasium_is_importable(tmp_path):
    # Debian has no gymnasium: a stand-in package with its names shows that env.py takes them.
    fake = tmp_path / "gymnasium"
    fake.mkdir()
    (fake / "__init__.py").write_text(
        "class Env:\n"
        "    def reset(self, *, seed=None, options=None):\n"
        "        self.seeded = seed\n"
        "registry = {}\n"
        "def register(id, **kwargs):\n"
        "    registry[id] = kwargs\n"
        "from . import spaces\n")
    (fake / "spaces.py").write_text(
        "class Discrete:\n"
        "    def __init__(self, n): self.n = n; self.gymnasium = True\n"
        "class Box:\n"
        "    def __init__(self, low, high, dtype=None): self.shape = low.shape; self.gymnasium = True\n")
    code = ("import knuckle, gymnasium\n"
            f"env = knuckle.FingerEnv({PINCH!r})\n"
            "assert isinstance(env, gymnasium.Env) and env.action_space.gymnasium and env.observation_space.gymnasium\n"
            "obs, info = env.reset(seed=7)\n"
            "assert env.seeded == 7 and obs.shape == (7,)\n"
            "assert sorted(gymnasium.registry) == knuckle.registered()\n"
            "spec = gymnasium.registry['knuckle/FingerWrapMujoco-v0']\n"
            "assert spec['entry_point'] == 'knuckle.env:FingerEnv' and spec['kwargs']['world'] == 'mujoco'\n"
            "assert spec['max_episode_steps'] == knuckle.load_scenario(spec['kwargs']['scenario']).step_cap\n"
            "print('ok')\n")
    path = os.pathsep.join([str(tmp_path), os.environ["PYTHONPATH"]])
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=path))
    assert run.returncode == 0 and "ok" in run.stdout, run.stderr
    # And without it, knuckle.spaces.
    from knuckle import spaces
    env = knuckle.FingerEnv(PINCH)
    assert isinstance(env.action_space, spaces.Discrete) and isinstance(env.observation_space, spaces.Box)
    assert env.action_space.contains(3) and not env.action_space.contains(8)
    env.action_space.seed(1)
    assert env.action_space.sample(mask=np.array([0, 0, 1, 0, 0, 0, 0, 0])) == 2


def test_resets_without_a_seed_move_on_reproducibly():
    env = knuckle.FingerEnv(knuckle.load_scenario(PINCH, {"finger.sigma": 0.1, "planner.seed": 11}))
    seeds, angles = [], []
    for _ in range(3):
        env.reset()
        seeds.append(env.seed)
        for a in [0, 6, 6, 6]:
            obs, *_ = env.step(a)
        angles.append(obs[:3])
    assert seeds == [11, 12, 13]
    assert not np.allclose(angles[0], angles[1])
    env.reset(seed=12)
    for a in [0, 6, 6, 6]:
        obs, *_ = env.step(a)
    assert np.array_equal(obs[:3], angles[1])  # the same seed, the same run
