// What the tests of the generated and the user's MJCF share (tests/sim/mjcf_writer_test.cc,
// model_check_test.cc): a model loaded from a file or from text (MuJoCo reads files, so the text
// goes through a temporary one), and finger descriptions of 1 to 6 knuckles.
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "fixture.h"
#include "knuckle/sim/mjcf_writer.h"

namespace knuckle::test {

using ModelPtr = std::unique_ptr<mjModel, void (*)(mjModel*)>;
using DataPtr = std::unique_ptr<mjData, void (*)(mjData*)>;

// The model at `path`; a load error or warning fails the test (and gives nullptr on error).
inline ModelPtr load_mjcf_file(const std::string& path) {
  char err[2048] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  EXPECT_TRUE(m && !err[0]) << path << ": " << err;
  return ModelPtr(m, mj_deleteModel);
}
inline ModelPtr load_mjcf_text(const std::string& xml) {
  std::string name = (fs::temp_directory_path() / "knuckle_mjcf_XXXXXX.xml").string();
  const int fd = ::mkstemps(name.data(), 4);
  EXPECT_GE(fd, 0);
  ::close(fd);
  write_file(name, xml);
  ModelPtr m = load_mjcf_file(name);
  fs::remove(name);
  return m;
}
inline DataPtr make_data(const mjModel* m) { return DataPtr(mj_makeData(m), mj_deleteData); }

// N knuckles tapering like the shipped finger; `long_links`: 100 mm links of radius 12 mm (a
// finger more than five times the shipped one's reach at N = 6).
inline FingerDescription described(int n, bool long_links = false) {
  FingerDescription d;
  d.link_length_mm.clear(), d.link_radius_mm.clear(), d.range_lo_deg.clear(), d.range_hi_deg.clear(), d.moment_arm_mm.clear();
  for (int j = 0; j < n; ++j) {
    d.link_length_mm.push_back(long_links ? 100 : 60 - 7 * j);
    d.link_radius_mm.push_back(long_links ? 12 : 9 - j);
    d.range_lo_deg.push_back(-20);
    d.range_hi_deg.push_back(j == 0 ? 120 : 110);
    d.moment_arm_mm.push_back(1 + 0.1 * j);
  }
  return d;
}

}  // namespace knuckle::test
