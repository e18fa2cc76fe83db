// Fingers of other knuckle counts in MuJoCo, closed loop (episode.h run_episode on the generated
// model): they reach their goals at σ = 0, and the run folder's trace has a column per knuckle.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/episodes/episode.h"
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
    const double opt = plan_optimal(s).total().positive_work;
    EXPECT_LE(r.total().positive_work, 1.10 * opt) << f;
    const int n = s.finger.knuckles();
    const std::string csv = episode_csv(r);
    EXPECT_NE(csv.find("theta" + std::to_string(n) + "_deg"), std::string::npos) << f;
    EXPECT_EQ(csv.find("theta" + std::to_string(n + 1) + "_deg"), std::string::npos) << f;
  }
}

}  // namespace
