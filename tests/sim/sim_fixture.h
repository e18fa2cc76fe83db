// What the tests of the MuJoCo plant share (tests/sim/, tests/episodes/): the shipped pinch on a
// given model and medium, and degrees.
#pragma once

#include <cmath>
#include <string>

#include "fixture.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle::test {

inline Scenario pinch(bool gravity, const std::string& model = "finger.xml", Medium medium = Medium::water) {
  Scenario s = shipped("pinch.yaml");
  s.plant.gravity = gravity;
  s.plant.medium = medium;
  s.plant.model = s.plant.model_path = std::string(KNUCKLE_MODELS "/") + model;
  return s;
}

inline double deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace knuckle::test
