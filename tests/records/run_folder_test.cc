// A run folder's trace as it is read back (run_folder.h parse_recorded_trace): controls outside the
// finger's limits and non-numbers refused, naming line and column.
#include <gtest/gtest.h>

#include <string>

#include "fixture.h"
#include "knuckle/io/errors.h"
#include "knuckle/records/run_folder.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

const char* kTraceHeader =
    "step,action,p1_psi,p2_psi,p3_psi,t_n,pred1_deg,pred2_deg,pred3_deg,cum_eq2_nmm,cum_positive_work_nmm,sim_time_s,"
    "mj_state";

TEST(RunFolderTrace, ControlsOutsideTheFingersLimitsAndNonNumbersAreRefused) {
  const Scenario s = shipped("pinch.yaml");
  auto where = [&](const std::string& row) {
    try {
      parse_recorded_trace(std::string(kTraceHeader) + "\n" + row + "\n", "run/trace.csv", s);
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "accepted");
  EXPECT_EQ(where("0,start,-1,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p1_psi'");
  EXPECT_EQ(where("0,start,0,nan,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p2_psi'");
  EXPECT_EQ(where("0,start,0,0,9,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p3_psi'");
  EXPECT_EQ(where("0,start,0,0,0,inf,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 't_n'");
  EXPECT_EQ(where("0,start,0,0,0,0,fifty,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'pred1_deg'");
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87 x 0"), "line 2, column 'mj_state'");
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87"), "line 2, column 'mj_state'");
  EXPECT_EQ(where("zero,start,0,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'step'");
}

}  // namespace
