#!/usr/bin/python3
"""Gymnasium's own checker on every registered environment, where Gymnasium is importable (Debian
has no package of it; the suite states its rules instead, tests/python/test_gymnasium_api.py):
gymnasium.utils.env_checker.check_env on gymnasium.make(id) for 20 seeds of the action space,
random rollouts through gymnasium.make's wrappers, a pickled copy continuing exactly,
gymnasium.make_vec (knuckle's VectorFingerEnv, the registry's vector entry point), and Gymnasium's
SyncVectorEnv and AsyncVectorEnv (multiprocessing) over the environment. Exits 1 on
any failure or warning, 0 when all pass, 77 (skipped) without Gymnasium.

    PYTHONPATH=build/python /usr/bin/python3 tools/gymnasium_check.py
"""
import pickle
import sys
import warnings

import numpy as np


def main():
    try:
        import gymnasium
        from gymnasium.utils.env_checker import check_env
    except ImportError:
        print("gymnasium_check: skipped: gymnasium is not importable", file=sys.stderr)
        return 77
    import knuckle
    print(f"gymnasium {gymnasium.__version__}, knuckle from {knuckle.__file__}")
    failed = False
    warnings.simplefilter("always")
    for env_id in knuckle.registered():
        with warnings.catch_warnings(record=True) as caught:
            for seed in range(20):
                env = gymnasium.make(env_id, render_mode="rgb_array", render_size=(64, 48))
                env.action_space.seed(seed)
                check_env(env.unwrapped)
                env.reset(seed=seed)
                for _ in range(30):
                    _, _, terminated, truncated, _ = env.step(env.action_space.sample())
                    if terminated or truncated:
                        env.reset()
                twin = pickle.loads(pickle.dumps(env))
                for a in env.action_space.sample(), env.action_space.sample():
                    mine, theirs = env.step(a), twin.step(a)
                    if not (np.array_equal(mine[0], theirs[0]) and mine[1:4] == theirs[1:4]):
                        print(f"{env_id}: seed {seed}: a pickled copy went another way")
                        failed = True
                env.close()
            made = gymnasium.make_vec(env_id, num_envs=2)  # the registry's vector entry point
            if type(made).__name__ != "VectorFingerEnv":
                print(f"{env_id}: make_vec built a {type(made).__name__}, not knuckle's VectorFingerEnv")
                failed = True
            made.reset(seed=0)
            made.step(made.action_space.sample())
            for vector in (gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv):
                v = vector([lambda: gymnasium.make(env_id) for _ in range(2)])
                obs, _ = v.reset(seed=0)
                obs, *_ = v.step(v.action_space.sample())
                assert obs.shape == (2, 7)
                v.close()
        messages = sorted({str(w.message) for w in caught})
        print(f"{env_id}: check_env passed on 20 seeds, {len(messages)} warnings")
        for m in messages:
            print(f"  warning: {m}")
        failed |= bool(messages)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
