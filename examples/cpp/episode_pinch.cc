// Runs the pinch as a closed-loop episode in MuJoCo and prints how it ended and its positive-work
// cost on the observed angles (what `knuckle episode` prints as "cost pos. work"); with a second
// argument, also draws the final pose to that PNG, headless (OSMesa).
//   episode_pinch [SCENARIO [STILL.png]]
#include <cstdio>
#include <exception>
#include <string>

#include "knuckle/episodes/episode.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/planners/plan_result.h"

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : KNUCKLE_MODELS_DIR "/pinch.yaml";
  try {
    const knuckle::Scenario scenario = knuckle::load_scenario(path);
    const knuckle::EpisodeResult r = knuckle::run_episode(scenario);
    std::printf("%s %.3f N·mm\n", knuckle::to_string(r.status), r.total().positive_work);
    if (argc > 2) {
      knuckle::RenderOptions o = knuckle::render_options(scenario);
      o.still = argv[2];
      knuckle::render_episode(knuckle::record(scenario, r), o);
      std::printf("still %s\n", argv[2]);
    }
    return r.status == knuckle::PlanStatus::reached ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "episode_pinch: %s\n", e.what());
    return 2;
  }
}
