"""Bad numbers given to the Python package: an action beyond any C++ int, render options out of
range given straight to the C++ entry point. Each raises knuckle.InputError (a ValueError) naming
what was wrong and what was expected, never pybind11's TypeError or a C++ length error. Run by
ctest (Python.pytest) with PYTHONPATH=build/python."""
import os

import numpy as np
import pytest

import knuckle

MODELS = os.environ["KNUCKLE_MODELS"]
PINCH = os.path.join(MODELS, "pinch.yaml")


@pytest.mark.parametrize("action", [2 ** 40, -2 ** 40, 2 ** 70, 8, -1])
def test_an_action_out_of_range_names_the_action_and_the_range(action):
    env = knuckle.FingerEnv(PINCH)
    env.reset(seed=1)
    for step in (env.step, env._env.step, env._env.available):
        with pytest.raises(knuckle.InputError, match=r"action: expected an integer in \[0, 8\).*got " + str(action)):
            step(action)
    obs, reward, terminated, truncated, info = env.step(np.int64(knuckle.action_names.index("T+")))  # still usable
    assert info["step"] == 1


def test_an_action_that_is_no_int_is_refused_by_the_binding_too():
    env = knuckle.FingerEnv(PINCH)
    env.reset(seed=1)
    for bad in [True, 1.0, "0", None]:
        with pytest.raises(knuckle.InputError, match="action: expected an integer"):
            env._env.step(bad)


@pytest.mark.parametrize("args, option", [((-5, 48, 1), "width"), ((64, -5, 1), "height"), ((64, 48, -5), "frames_per_step"),
                                          ((5, 48, 1), "width"), ((64, 48, 10 ** 6), "frames_per_step"),
                                          ((10 ** 6, 48, 1), "width")])
def test_render_options_are_checked_by_the_cpp_entry_point(args, option):
    s = knuckle.load_scenario(PINCH)
    r = knuckle.optimal(s)
    for mp4 in ("", "never-written.mp4"):
        with pytest.raises(knuckle.InputError, match=rf"render: {option} .*expected a whole number in \[\d+, \d+\]"):
            knuckle._knuckle._render(s, r, *args, mp4, "")
    assert not os.path.exists("never-written.mp4")
    # The Python wrapper refuses the same ranges before it calls the C++ side.
    width, height, frames = args
    with pytest.raises(knuckle.InputError, match=option):
        knuckle.render(s, r, width=width, height=height, frames_per_step=frames)


def test_env_render_sizes_beyond_any_int_are_refused():
    env = knuckle.FingerEnv(PINCH)
    env.reset(seed=1)
    with pytest.raises(knuckle.InputError, match=r"FingerEnv.render: width: expected a whole number in \[16, 8192\]"):
        env._env.render(2 ** 40, 48)
    with pytest.raises(knuckle.InputError, match="render_size"):
        knuckle.FingerEnv(PINCH, render_size=(8, 48))


def test_a_missing_or_broken_model_is_named_with_mujocos_own_words(tmp_path):
    text = open(PINCH).read()
    half = tmp_path / "half.xml"
    half.write_text(open(os.path.join(MODELS, "finger.xml")).read()[:1500])
    for model, expected in ((tmp_path / "none.xml", r"none.xml: missing: no such file; expected an MJCF model file"),
                            (half, r"half.xml: cannot load the MJCF model: XML parse error \d+: Error=XML_ERROR_\w+ .*"
                                   r"Line number=\d+")):
        scenario = tmp_path / "s.yaml"
        scenario.write_text(text.replace("model: generated", f"model: {model}"))
        with pytest.raises(knuckle.InputError, match=expected):
            knuckle.FingerEnv(str(scenario), world="mujoco").reset(seed=1)
        with pytest.raises(knuckle.InputError, match=expected):
            knuckle.episode(str(scenario))
