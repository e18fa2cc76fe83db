// Fingers of other knuckle counts in MuJoCo, closed loop (episode.h run_episode on the generated
// model): they reach their goals at σ = 0, and the run folder's trace has a column per knuckle. The
// gripper of two such fingers (grasp.h run_grasp) holds its ball through the lift.
#include <gtest/gtest.h>

#include <string>

#include "fixture.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/records/run_folder.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

TEST(KnuckleCountEpisode, TwoAndFourKnuckleFingersReachTheirGoalsInMujoco) {
  for (const char* f : {"finger2.yaml", "finger4.yaml"}) {
    const Scenario s = shipped(f);
    const EpisodeResult r = run_episode(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << f << ": " << r.reason;
    // Gravity bends the links a little off Eq. 1, which the loop corrects step by step: within 10 %
    // of the Eq. 1 optimum (the bench's figure is the ratio itself).
    const double opt = plan_optimal(s, ExactSearch::astar).total().positive_work;
    EXPECT_LE(r.total().positive_work, 1.10 * opt) << f;
    const int n = s.finger.knuckles();
    const std::string csv = episode_csv(r);
    EXPECT_NE(csv.find("theta" + std::to_string(n) + "_deg"), std::string::npos) << f;
    EXPECT_EQ(csv.find("theta" + std::to_string(n + 1) + "_deg"), std::string::npos) << f;
  }
}

// Two fingers of 2 and of 4 knuckles on the paper's palm (models/gripper2_hook.yaml,
// gripper4_curl.yaml): both distal links touch the ball, it rises with the palm, and the trace,
// the summary and the contacts are per knuckle. The 4-knuckle curl's hold plan holds; the 2-knuckle
// hook's says it cannot (the hold model lets the frictionless squeeze push the ball out; the plant's
// holds it: docs/gripper.md, "Where held turns to dropped"), so that grasp is tried anyway.
class KnuckleCountGripper : public ScratchTest {};

TEST_F(KnuckleCountGripper, GrippersOfTwoAndFourKnuckleFingersHoldTheBall) {
  for (const char* f : {"gripper2_hook.yaml", "gripper4_curl.yaml"}) {
    Scenario s = shipped(f);
    const bool hook = std::string(f) == "gripper2_hook.yaml";
    s.gripper.try_anyway = hook;
    const int n = s.finger.knuckles();
    const GraspResult r = run_grasp(s);
    ASSERT_EQ(r.plan_status, PlanStatus::reached) << f << ": " << r.reason;
    EXPECT_EQ(r.hold_plan.holds, !hook) << f << ": " << r.hold_plan.reason;
    EXPECT_TRUE(r.held) << f << ": " << grasp_summary_text(s, r);
    EXPECT_LT(r.slip_m, s.gripper.max_slip_mm * 1e-3) << f;
    EXPECT_FALSE(r.fingers_ever_touch) << f;
    EXPECT_EQ(r.knuckles(), n) << f;
    EXPECT_GE(r.first_contact_step[n - 1], 0) << f << ": left distal";
    EXPECT_GE(r.first_contact_step[2 * n - 1], 0) << f << ": right distal";
    EXPECT_EQ(r.rows.back().theta_left_rad.size(), n) << f;
    // The closed loop's fingers rest near where the contact model says: within 3° for the hook and
    // 9° for the curl, whose four links stick where they first touch the ball (the plant's static
    // friction, the noslip solver's) while the frictionless model slides them on, and whose longer
    // chain sags under its weight, which the model has not (docs/gripper.md).
    EXPECT_LT(std::max(r.plan_error_rad[0].cwiseAbs().maxCoeff(), r.plan_error_rad[1].cwiseAbs().maxCoeff()),
              (hook ? 3.0 : 9.0) * M_PI / 180)
        << f;
    const std::string csv = grasp_csv(r), last = "touch_right" + std::to_string(n) + "_n,mj_state";
    EXPECT_NE(csv.find("p" + std::to_string(n) + "_psi,t_n"), std::string::npos) << f << ": " << csv.substr(0, 300);
    EXPECT_NE(csv.find(last), std::string::npos) << f << ": " << csv.substr(0, 300);
    EXPECT_EQ(csv.find("left" + std::to_string(n + 1) + "_deg"), std::string::npos) << f;
    EXPECT_NE(csv.find("right_distal"), std::string::npos) << f;
    const std::string json = grasp_summary_json(s, r);
    EXPECT_NE(json.find("\"left_distal\""), std::string::npos) << f;
    EXPECT_EQ(json.find("\"left_middle\""), std::string::npos) << f << ": a name of the paper's finger";
    // Its run folder is written whole; knuckle render, which redraws single fingers, says so.
    const std::string dir = (dir_ / f).string();
    write_grasp_folder(dir, s, r);
    try {
      read_run_folder(dir);
      ADD_FAILURE() << f << ": a gripper's folder read as a single finger's";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("gripper run's folder"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
