// Plans the pinch with knuckle's MCTS and prints how the run ended and its positive-work cost,
// e.g. "reached 98.640 N·mm" (the number `knuckle plan` prints as "cost pos. work").
//   plan_pinch [SCENARIO]   (default: the installed models/pinch.yaml)
#include <cstdio>
#include <exception>
#include <string>

#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/loop/plan.h"

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : KNUCKLE_MODELS_DIR "/pinch.yaml";
  try {
    const knuckle::Scenario scenario = knuckle::load_scenario(path);
    const knuckle::PlanResult r = knuckle::plan_mcts(scenario);
    std::printf("%s %.3f N·mm\n", knuckle::to_string(r.status), r.total().positive_work);
    return r.status == knuckle::PlanStatus::reached ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_pinch: %s\n", e.what());
    return 2;
  }
}
