// libFuzzer target: `knuckle sweep --merge`. The input is up to three shards' trials.csv, split at
// lines "===". Refusal only as an InputError; a merge that succeeds holds every trial once, in order.
#include <cstddef>
#include <cstdint>
#include <string>

#include "knuckle/records/trials.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  knuckle::TrialPlan o;
  o.table1_trials = 1, o.fig7_trials = 1, o.fig8_trials = 1, o.noise_trials = 1;
  static const std::vector<knuckle::Trial> all = knuckle::sweep_trials(o);
  std::vector<std::vector<knuckle::TrialResult>> shards;
  std::vector<std::string> sources;
  try {
    size_t from = 0;
    while (from <= text.size() && shards.size() < 3) {
      size_t cut = text.find("\n===\n", from);
      if (cut == std::string::npos) cut = text.size();
      sources.push_back("s" + std::to_string(shards.size()) + "/trials.csv");
      shards.push_back(knuckle::parse_trials(text.substr(from, cut - from), sources.back()));
      from = cut + 5;
    }
    const std::vector<knuckle::TrialResult> merged = knuckle::merge_trials(shards, sources, all);
    if (merged.size() != all.size()) __builtin_trap();
    for (size_t i = 0; i < merged.size(); ++i)
      if (merged[i].trial.index != static_cast<int>(i)) __builtin_trap();
  } catch (const knuckle::InputError&) {
  }
  return 0;
}
