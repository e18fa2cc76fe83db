// A 64-bit FNV-1a hash of a text: the name of a generated model file (sim/model_file.h) and the key
// of a design in a study's journal (experiments/design_study.h). Not cryptographic: it tells apart
// texts knuckle wrote itself.
#pragma once

#include <cstdint>
#include <string>

namespace knuckle {

inline uint64_t fnv1a_64(const std::string& text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace knuckle
