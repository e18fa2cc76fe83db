// What the episode and sweep tests share (tests/episodes/, tests/experiments/): a file's text by
// name, and a CSV without the columns that differ from run to run. Apart from fixture.h: there,
// these made GCC 12 warn falsely (-Wrestrict, PR 105651) in tests/cli/inputs_test.cc.
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "fixture.h"

namespace knuckle::test {

// A file's text, by its name.
inline std::string read(const std::string& p) { return read_file(p); }

// A CSV without the columns named (wall-clock times differ from run to run).
inline std::string drop_columns(const std::string& csv, const std::vector<std::string>& names) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (header)
      for (const auto& n : f) keep.push_back(std::find(names.begin(), names.end(), n) == names.end());
    for (size_t i = 0; i < f.size(); ++i)
      if (i >= keep.size() || keep[i]) out += f[i] + ",";
    out += "\n";
  }
  return out;
}

}  // namespace knuckle::test
