// Replay (replay.h): a planned trajectory's controls executed in MuJoCo, against the angles the
// plan predicted; where Eq. 1 holds and where gravity parts from it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/sim/plant.h"
#include "knuckle/sim/replay.h"
#include "mujoco_fixture.h"
#include "sim/sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

TEST(Replay, PlannedPinchHoldsWithoutGravityAndPartsWithIt) {
  const std::string trace = (fs::temp_directory_path() / ("knuckle_replay_" + std::to_string(::getpid()) + ".csv")).string();
  {
    std::ofstream out(trace);
    out << "step,action,p1_psi,p2_psi,p3_psi,t_n\n0,start,0,0,0,0\n";
    int step = 1;
    for (int i = 1; i <= 5; ++i) out << step++ << ",P2+,0," << 0.25 * i << ",0,0\n";
    for (int i = 1; i <= 9; ++i) out << step++ << ",P3+,0,1.25," << 0.25 * i << ",0\n";
    for (int t = 1; t <= 60; ++t) out << step++ << ",T+,0,1.25,2.25," << t << "\n";
  }
  const std::vector<ControlRow> rows = read_trace_controls(trace, pinch(false));
  ASSERT_EQ(rows.size(), 75u);
  Plant off(plant_world(pinch(false)));
  const ReplayResult a = replay(off, rows);
  EXPECT_EQ(a.unsettled, 0);
  EXPECT_LT(deg(a.max_abs_diff_rad.maxCoeff()), 0.05);
  Plant on(plant_world(pinch(true, "finger.xml", Medium::air)));
  const ReplayResult b = replay(on, rows);
  EXPECT_GT(deg(b.max_abs_diff_rad[0]), 1.0);  // gravity in air: the quasi-static model's main error here
  Plant wet(plant_world(pinch(true)));
  const ReplayResult c = replay(wet, rows);
  EXPECT_LT(deg(c.max_abs_diff_rad.maxCoeff()), 0.5);  // under water the net weight is 9 % of it
  EXPECT_GT(deg(c.max_abs_diff_rad.maxCoeff()), 0.05);  // … and not nothing
  fs::remove(trace);
}
