#!/usr/bin/env bash
# The main job: install what is missing, build in Release, plan the pinch and the wrap grasp
# with the MCTS and print each summary beside the exact lattice optimum.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh build
mkdir -p out
for grasp in pinch wrap; do
  echo "=== $grasp: MCTS (trace: out/$grasp.csv)"
  build/knuckle plan "models/$grasp.yaml" --out "out/$grasp.csv"
  echo "=== $grasp: exact lattice optimum (trace: out/${grasp}_optimal.csv)"
  build/knuckle optimal "models/$grasp.yaml" --out "out/${grasp}_optimal.csv"
done
