// The gripper's runs (grasp.h run_grasp, plan_hold): grasps that hold through the lift, contact that
// stops the fingers short, and the closed loop on the gripper with its hold plan.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "fixture.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"
#include "sim/sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

class GripperGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(GripperGrasp, HoldsItsObjectThroughTheLiftAtSigmaZero) {
  const Scenario s = gripper(GetParam());
  const GraspResult r = run_grasp(s);
  ASSERT_EQ(r.plan_status, PlanStatus::reached);
  EXPECT_TRUE(r.held) << grasp_summary_text(s, r);
  EXPECT_GT(r.object_rise_m, 0.04);
  EXPECT_LT(r.slip_m, s.gripper.max_slip_mm * 1e-3);
  // Both fingers touch the object, and contact is reported with the angle error it causes.
  EXPECT_GE(r.first_contact_step[2], 0);  // left distal
  EXPECT_GE(r.first_contact_step[5], 0);  // right distal
  EXPECT_GT(r.max_contact_error_rad().maxCoeff(), 0.0);
  // The fingers never touch each other, in any step or in the lift.
  EXPECT_FALSE(r.fingers_ever_touch);
  for (const GraspRow& w : r.rows) EXPECT_FALSE(w.fingers_touch) << "step " << w.step;
}

INSTANTIATE_TEST_SUITE_P(Grasps, GripperGrasp, ::testing::Values("pinch", "wrap"));

TEST(Gripper, WrapContactStopsTheFingersShortOfTheFreeFinger) {
  // The can blocks the fingers before their quasi-static pose: the left finger ends behind the
  // free finger (negative error) — the quasi-static model's validity ends at contact.
  const GraspResult r = run_grasp(gripper("wrap"));
  EXPECT_LT(deg(r.contact_error_rad()[0]), -0.5);
  EXPECT_LT(deg(r.contact_error_rad()[1]), -0.5);
}

// ---- The closed loop on the gripper and the hold plan ----

TEST(GripperClosedLoop, AtSigmaZeroItHoldsWhereThePlanSaysWithAtMostTheOpenLoopsEnergyPlusTenPercent) {
  // The pinch's fingers rest within 1° of the contact model; the wrap's within 2° (the can's
  // friction, which the noslip solver makes stick, holds the contact where the frictionless model
  // slides it: see the contact tests).
  for (const auto& [grasp, plan_tol_deg] : {std::pair{"pinch", 1.0}, std::pair{"wrap", 2.0}}) {
    Scenario s = gripper(grasp);
    ASSERT_EQ(s.gripper.control, "closed_loop");
    const GraspResult closed = run_grasp(s);
    ASSERT_EQ(closed.plan_status, PlanStatus::reached) << closed.reason;
    EXPECT_TRUE(closed.hold_plan.holds) << closed.hold_plan.reason;
    EXPECT_TRUE(closed.held) << grasp_summary_text(s, closed);
    // Both fingers' distal links touch, with the sensors reading what the contacts carry.
    const GraspRow& last = closed.rows.back();
    EXPECT_GT(last.touch_n[2], 1e-3) << grasp;
    EXPECT_GT(last.touch_n[5], 1e-3) << grasp;
    for (int k = 0; k < 2; ++k) EXPECT_LT(deg(closed.plan_error_rad[k].cwiseAbs().maxCoeff()), plan_tol_deg) << grasp << k;
    s.gripper.control = "open_loop";
    const GraspResult open = run_grasp(s);
    EXPECT_TRUE(open.held) << grasp;
    EXPECT_GT(open.energy_pw_mean(), 0);
    EXPECT_LE(closed.energy_pw_mean(), 1.10 * open.energy_pw_mean()) << grasp;
  }
}

TEST(GripperClosedLoop, EachFingerClosesOnItsOwnAndWaitsForTheOther) {
  // σ = 0.10 per episode: each finger its own stiffness error. The closed loop ends each finger's
  // approach on touch and squeezes only when both touch; it holds where today's open loop drops.
  Scenario s = gripper("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 19;  // the open loop stops short of the ball with this draw (no contact at all)
  const GraspResult closed = run_grasp(s);
  EXPECT_TRUE(closed.held) << grasp_summary_text(s, closed);
  // The fingers ended on different controls: each planned on its own observations.
  const GraspRow& last = closed.rows.back();
  EXPECT_TRUE(last.p_psi != last.p_right_psi || last.t_n != last.t_right_n);
  s.gripper.control = "open_loop";
  const GraspResult open = run_grasp(s);
  EXPECT_FALSE(open.held);
  EXPECT_LT(open.first_contact_step[2] + open.first_contact_step[5], 0);
  // Where one finger's distal link touched and the other's did not, the one touching did not act
  // in the next step (it waited). A box 5 mm towards the right finger (a ball rolls over to the
  // other finger within the step that touches it): the right finger touches 7 steps early.
  s.gripper.control = "closed_loop";
  s.finger.sigma = 0;
  s.gripper.object = "box";
  s.gripper.object_offset_mm = 5;
  const GraspResult early = run_grasp(s);
  EXPECT_TRUE(early.held) << grasp_summary_text(s, early);
  int waits = 0;
  for (size_t i = 0; i + 1 < early.rows.size(); ++i) {
    const GraspRow &w = early.rows[i], &next = early.rows[i + 1];
    const bool left = w.touch_n[2] > 1e-3, right = w.touch_n[5] > 1e-3;
    if (left && !right) {
      EXPECT_EQ(next.action, -1) << "step " << next.step;
      ++waits;
    }
    if (right && !left) {
      EXPECT_EQ(next.right_action, -1) << "step " << next.step;
      ++waits;
    }
  }
  EXPECT_GT(waits, 0) << grasp_summary_text(s, early);
}

TEST(GripperClosedLoop, AGraspThatCannotHoldIsReportedBeforeExecution) {
  Scenario s = gripper("wrap");
  s.gripper.object_density = 20000;  // a 5 kg can: more than the tendon's squeeze can carry
  const GraspResult r = run_grasp(s);
  EXPECT_EQ(r.plan_status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("cannot hold"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("weight"), std::string::npos) << r.reason;
  EXPECT_EQ(r.steps(), 0);  // nothing executed
  EXPECT_FALSE(r.held);
  // A ball below the fingers' reach: never touched.
  Scenario far = gripper("pinch");
  far.gripper.object_depth_mm = 200;
  const HoldPlan h = plan_hold(far, Eigen::Vector3d(0, 1.25, 2.25), 60);
  EXPECT_FALSE(h.holds);
  EXPECT_NE(h.reason.find("brings both fingers onto the ball"), std::string::npos) << h.reason;
}

// ---- The hold model against the plant's lift ----

TEST(GripperHold, TheHoldModelsVerdictMeetsThePlantsOnBothSidesOfTheBallsDensityLimit) {
  // The 10 mm ball pinched, tried whatever its hold plan says, on either side of its density limit
  // (docs/gripper.md, "The squeeze with friction, and a lift that finds its rest").
  for (const auto& [density, held] : {std::pair{8000.0, true}, std::pair{20000.0, false}}) {
    Scenario s = gripper("pinch");
    s.gripper.object_density = density;
    s.gripper.try_anyway = true;
    const GraspResult r = run_grasp(s);
    ASSERT_GT(r.steps(), 0) << grasp_summary_text(s, r);
    EXPECT_FALSE(r.hold_plan.holds) << "below the margin of 3 at " << density;
    EXPECT_EQ(r.executed_hold.held(), held) << density << ": " << grasp_summary_text(s, r);
    EXPECT_EQ(r.held, held) << density << ": " << grasp_summary_text(s, r);
    // The model's capacity on the side of the limit it names, by a clear margin.
    if (held) EXPECT_GT(r.executed_hold.capacity, 1.3);
    else EXPECT_LT(r.executed_hold.capacity, 0.8);
  }
}

TEST(GripperHold, ASmallCanOnTwoSlidingFingertipsFindsItsRest) {
  // The 25 mm can is wrapped by the two distal links alone. As the load rises both contacts slide,
  // and between two sliding contacts the can's roll has no stiffness: Newton alone finds no rest
  // although the plant holds the can. The load step's fallback (hold_model.cc, solve_step) finds
  // the rest with a contact held stuck inside its cone.
  Scenario s = gripper("wrap");
  s.gripper.object_radius_mm = 25;
  s.gripper.object_density = 200;
  s.gripper.try_anyway = true;
  const GraspResult r = run_grasp(s);
  ASSERT_GT(r.steps(), 0) << grasp_summary_text(s, r);
  EXPECT_TRUE(r.hold_plan.holds) << r.hold_plan.reason;
  EXPECT_NEAR(r.hold_plan.capacity, s.gripper.hold_margin, 1e-9) << r.hold_plan.reason;
  EXPECT_TRUE(r.held) << grasp_summary_text(s, r);
  // The rest under the weight at the plan's controls: the two fingertips alone carry the can, and
  // their friction forces' torques about its centre cancel (each acts at the radius along its
  // tangent, so their sum is zero to the rest's tolerance).
  const Joints k = ideal_stiffness(s.finger, r.hold_plan.p_psi);
  const double t = r.hold_plan.t_hold_n;
  const HoldPrediction p = predict_hold(s, {k, k}, {t, t}, 1.0);
  ASSERT_TRUE(p.held()) << p.capacity << ": " << p.reason;
  ASSERT_EQ(p.contacts.size(), 2u);
  double friction_sum = 0, normal_sum = 0;
  for (const HoldContact& c : p.contacts) {
    EXPECT_EQ(c.link, s.finger.knuckles() - 1) << "finger " << c.finger;
    friction_sum += c.friction_n, normal_sum += c.normal_n;
  }
  EXPECT_LT(std::fabs(friction_sum), 1e-6 * normal_sum);
}

TEST(GripperHold, TheBallsSqueezeWithFrictionRestsWhereThePlantsLinksDo) {
  // The plant's links stick where they first touch the object; the contact model's frictionless
  // squeeze lets them slide on and rests degrees away (the plan error). The hold model's squeeze,
  // walked up the tension with friction, rests where the plant does. (The walk does not always
  // find a rest; the hold model then lifts the frictionless squeeze: docs/gripper.md.)
  Scenario s = gripper("pinch");
  s.gripper.object_density = 14000;  // near its limit: squeezed hard, far past first touch
  s.gripper.try_anyway = true;
  const GraspResult r = run_grasp(s);
  ASSERT_GT(r.steps(), 0) << grasp_summary_text(s, r);
  const GraspRow& end = r.rows.back();
  const std::array<Joints, 2> k{ideal_stiffness(s.finger, end.p_psi), ideal_stiffness(s.finger, end.p_right_psi)};
  const HoldPrediction p = predict_hold(s, k, {end.t_n, end.t_right_n}, 1.0);
  ASSERT_TRUE(p.squeeze_with_friction);
  const std::array<Joints, 2> plant{end.theta_left_rad, end.theta_right_rad};
  for (int f = 0; f < 2; ++f) {
    const double walked = (plant[f] - p.squeeze_theta_rad[f]).cwiseAbs().maxCoeff() * 180 / M_PI;
    const double frictionless = r.plan_error_rad[f].cwiseAbs().maxCoeff() * 180 / M_PI;
    std::printf("finger %d: the squeeze with friction %.2f deg from the plant, the frictionless %.2f\n", f, walked,
                frictionless);
    EXPECT_LT(walked, 1.0) << "finger " << f;
    EXPECT_LT(walked, 0.5 * frictionless) << "finger " << f;
  }
}
