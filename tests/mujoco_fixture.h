// For the suites that run MuJoCo: after every test, no MuJoCo warning may be left unreported (as
// MuJoCo's own test/fixture.h turns mju_user_warning into a failure). The plant already turns a
// warning during a step into an error; this catches one that nothing looked at.
#pragma once

#include <gtest/gtest.h>

#include "knuckle/sim/plant.h"

namespace knuckle::test {

class MujocoWarningsGuard : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override {
    install_mujoco_handlers();
    take_mujoco_warnings();
  }
  void OnTestEnd(const ::testing::TestInfo& info) override {
    const std::string w = take_mujoco_warnings();
    if (!w.empty()) ADD_FAILURE() << info.name() << " left a MuJoCo warning: " << w;
  }
};

// Registered once per test binary that includes this header.
inline const bool kMujocoGuardInstalled = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new MujocoWarningsGuard);
  return true;
}();

}  // namespace knuckle::test
