// The gripper's grasp test (`knuckle sweep --grasp-test`, docs/gripper.md): many gripper episodes
// over the stiffness error and the object size, with their hold rate.
#pragma once

#include "knuckle/experiments/sweep.h"

namespace knuckle {

// `--grasp-test`: the gripper's hold rate over σ (per-episode stiffness error, nominal
// objects) and over object size (σ = 0.05); OUT/grasp_test.csv and .md.
void run_grasp_test(const SweepOptions& o);

}  // namespace knuckle
