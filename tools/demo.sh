#!/usr/bin/env bash
# The main job: install what is missing, build in Release, then for the pinch and the wrap grasp
# run the closed loop (MCTS on Eq. 1 ⇄ MuJoCo) and print each summary beside the exact optimum
# of the quasi-static model. Run folders land in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh build
mkdir -p out
for grasp in pinch wrap; do
  echo "=== $grasp: closed-loop episode in MuJoCo (run folder: out/$grasp)"
  build/knuckle episode "models/$grasp.yaml" --dir "out/$grasp"
  echo "=== $grasp: exact lattice optimum of the quasi-static model"
  build/knuckle optimal "models/$grasp.yaml" --out "out/${grasp}_optimal.csv"
done
