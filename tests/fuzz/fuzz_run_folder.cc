// libFuzzer target: a run folder's trace.csv, as `knuckle render` reads it (for the shipped
// pinch's limits). Refusal only as an InputError naming the file, line and column.
#include <cstddef>
#include <cstdint>
#include <string>

#include "knuckle/records/run_folder.h"

namespace {
const knuckle::Scenario& pinch() {
  static const knuckle::Scenario s = knuckle::parse_scenario(
      "finger:\n  neutral_deg: [50, 0, 0]\ngoal:\n  name: pinch\n  angles_deg: [85, 25, 20]\n", "pinch.yaml");
  return s;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::vector<knuckle::RecordedStep> steps = knuckle::parse_recorded_trace(text, "run/trace.csv", pinch());
    for (const knuckle::RecordedStep& st : steps)
      if (st.qpos.size() != 3 || !(st.p_psi.array() >= 0).all() || st.t_n < 0) __builtin_trap();
  } catch (const knuckle::InputError&) {
  }
  return 0;
}
