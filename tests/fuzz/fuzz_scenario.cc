// libFuzzer target: the scenario reader. Any input may be refused, but only as an InputError (a
// message naming file and key); nothing may crash, hang or throw anything else. And what knuckle
// writes of a scenario it accepted must read back as the same scenario.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "knuckle/scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  knuckle::Scenario s;
  try {
    s = knuckle::parse_scenario(text, "fuzz.yaml");
  } catch (const knuckle::InputError&) {
    return 0;
  }
  const knuckle::Scenario back = knuckle::parse_scenario(knuckle::to_yaml(s), "run/scenario.yaml");
  // Angles are written in degrees: rad → deg → rad may move the last bit, nothing more.
  const bool angles_same = (back.goal.angles_rad - s.goal.angles_rad).cwiseAbs().maxCoeff() <= 1e-12 &&
                           (back.finger.neutral_rad - s.finger.neutral_rad).cwiseAbs().maxCoeff() <= 1e-12;
  if (back.goal.name != (s.goal.name.empty() ? "goal" : s.goal.name) || !angles_same ||
      back.planner.seed != s.planner.seed || back.finger.sigma != s.finger.sigma ||
      back.problem.pressure_step_psi != s.problem.pressure_step_psi || back.plant.model != (s.plant.model == "generated" ? "generated" : back.plant.model_path) ||
      (s.plant.model != "generated" &&
       back.plant.model_path != std::filesystem::absolute(s.plant.model_path).lexically_normal().string()))
    __builtin_trap();
  return 0;
}
