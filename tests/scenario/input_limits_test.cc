// The limits on what a scenario reads (files.h read_text_file, scenario.h validate): a file too
// large or not a regular file, a lattice too large, each refused naming its size.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "fixture.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// Guards against: /dev/zero read without end.
TEST(InputLimits, AFileLargerThanItsLimitIsRefusedWithoutReadingItWhole) {
  try {
    read_text_file("/dev/zero", kMaxScenarioBytes, "a scenario YAML file");
    FAIL() << "read /dev/zero";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/dev/zero");
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  // A sparse file over the limit is refused from its size: nothing of it is read.
  const std::string sparse = testing::TempDir() + "knuckle_sparse.yaml";
  std::ofstream(sparse).close();
  ASSERT_EQ(::truncate(sparse.c_str(), 300 << 20), 0);
  try {
    read_text_file(sparse, kMaxScenarioBytes, "a scenario YAML file");
    FAIL() << "read a 300 MiB file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is 300 MiB, larger than 1 MiB"), std::string::npos) << e.what();
  }
  std::remove(sparse.c_str());
  EXPECT_THROW(load_scenario("/dev/zero"), InputError);
  EXPECT_THROW(load_scenario("/tmp"), InputError);
}

TEST(InputLimits, ALatticeBeyondTheLimitIsRefusedWithItsSize) {
  Scenario s = shipped("pinch.yaml");
  s.problem.pressure_step_psi = 5.0 / 400;  // 401 pressure values
  s.finger.tension_max_n = 20000;           // 20 001 tension values: 1.3e12 states
  try {
    validate(s);
    FAIL() << "a 1.3e12-state lattice was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "problem.pressure_step_psi");
    EXPECT_NE(std::string(e.what()).find("1.28969e+12 states"), std::string::npos) << e.what();
  }
}

}  // namespace
