#!/usr/bin/python3
"""Steps per second of the finger's environments from Python, as `knuckle bench --only vector` prints
them beside the C++ figures: knuckle.VectorFingerEnv (C++, a thread pool, the GIL released), a Python
loop over n FingerEnv, and Gymnasium-style synchronous vectorisation (SyncVector below: what
gymnasium.vector.SyncVectorEnv does, batched arrays and the next-step autoreset, over n FingerEnv).
Uniformly random actions from knuckle's seeded generator, the very actions the C++ block steps (a
generic agent's; the block prints the share that are no-ops at a limit); medians of --repeats runs.

    PYTHONPATH=build/python /usr/bin/python3 tools/bench_vector_env.py models/pinch.yaml [--json out.json]
"""
import argparse
import json
import os
import statistics
import sys
import time

import numpy as np


class SyncVector:
    """n environments stepped one after another in Python, as gymnasium.vector.SyncVectorEnv does:
    one observation array for the batch, rewards and flags as arrays, and the environment that
    ended at the last step reset at this one (AutoresetMode.NEXT_STEP)."""

    def __init__(self, envs):
        self.envs = envs
        self.n = len(envs)
        self.ended = np.zeros(self.n, dtype=bool)
        self.obs = np.zeros((self.n, 7))

    def reset(self, seed):
        for i, e in enumerate(self.envs):
            self.obs[i], _ = e.reset(seed=seed + i)
        self.ended[:] = False
        return self.obs.copy(), {}

    def step(self, actions):
        rewards = np.zeros(self.n)
        terms = np.zeros(self.n, dtype=bool)
        truncs = np.zeros(self.n, dtype=bool)
        infos = []
        for i, e in enumerate(self.envs):
            if self.ended[i]:
                self.obs[i], info = e.reset()
            else:
                self.obs[i], rewards[i], terms[i], truncs[i], info = e.step(actions[i])
            infos.append(info)
        self.ended = terms | truncs
        return self.obs.copy(), rewards, terms, truncs, infos


def rate(step, actions):
    t0 = time.perf_counter()
    for a in actions:
        step(a)
    return actions.size / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--sizes", default="1,8,64")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    args = ap.parse_args()
    import knuckle
    sizes = [int(x) for x in args.sizes.split(",")]
    rows = []
    print(f"{'world':<13}{'n':>4}{'VectorFingerEnv':>18}{'Python loop':>14}{'sync vector':>14}   steps/s (median of "
          f"{args.repeats})")
    for world in ("quasi_static", "mujoco"):
        s = knuckle.load_scenario(args.scenario)
        budget = 200_000 if world == "quasi_static" else 2_000  # environment steps per run
        for n in sizes:
            batches = max(budget // n, 20)
            actions = knuckle._knuckle._random_actions(1, batches * n).reshape(batches, n)
            figures = {"vector": [], "loop": [], "sync": []}
            for _ in range(args.repeats):
                v = knuckle.VectorFingerEnv(n, s, world=world)
                v.reset(seed=0)
                figures["vector"].append(rate(v.step, actions))
                envs = [knuckle.FingerEnv(s, world=world) for _ in range(n)]
                for i, e in enumerate(envs):
                    e.reset(seed=i)

                def loop(a, envs=envs):
                    for e, x in zip(envs, a):
                        _, _, term, trunc, _ = e.step(x)
                        if term or trunc:
                            e.reset()

                figures["loop"].append(rate(loop, actions))  # the same actions, the same states
                sync = SyncVector([knuckle.FingerEnv(s, world=world) for _ in range(n)])
                sync.reset(seed=0)
                figures["sync"].append(rate(sync.step, actions))
            med = {k: statistics.median(v) for k, v in figures.items()}
            print(f"{world:<13}{n:>4}{med['vector']:>18,.0f}{med['loop']:>14,.0f}{med['sync']:>14,.0f}", flush=True)
            rows.append({"world": world, "n": n, "vector_steps_per_s": med["vector"],
                         "python_loop_steps_per_s": med["loop"], "sync_vector_steps_per_s": med["sync"],
                         "threads": v.threads})
    if args.json:
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(rows, f, indent=1)
        os.replace(tmp, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
