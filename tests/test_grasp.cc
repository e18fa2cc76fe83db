// The gripper: its model, its fingers against the single finger, grasps that hold and one that drops.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/model/contact_model.h"
#include "knuckle/sim/plant.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"

#include <mujoco/mujoco.h>

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario gripper(const std::string& g) { return shipped("gripper_" + g + ".yaml"); }
double deg(double r) { return r * 180 / M_PI; }
}  // namespace

TEST(Gripper, LoadsWithoutWarningAndWithoutAnObjectBothFingersMatchTheSingleFinger) {
  Scenario s = gripper("pinch");
  s.gripper.object = "none";
  Plant g(plant_world(s));  // a MuJoCo warning on load or in any step throws
  EXPECT_TRUE(g.is_gripper());
  EXPECT_EQ(g.finger_count(), 2);
  Scenario single = s;
  single.gripper.enabled = false;
  single.plant.model_path = KNUCKLE_MODELS "/finger.xml";
  Plant f(plant_world(single));
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 0.0}, std::pair{Eigen::Vector3d(0, 1.25, 2.25), 60.0},
                             std::pair{Eigen::Vector3d(2, 0, 1), 90.0}}) {
    const Observation a = g.execute(p, t), b = f.execute(p, t);
    ASSERT_TRUE(a.settled && b.settled);
    for (int k = 0; k < 2; ++k)
      EXPECT_LT(deg((a.finger_theta_rad[k] - b.theta_rad).cwiseAbs().maxCoeff()), 0.01) << "finger " << k;
    EXPECT_TRUE(g.object_contacts().empty());
    EXPECT_FALSE(g.fingers_touch());
  }
}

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

TEST(Gripper, AnOpenGripperLiftedDropsTheObject) {
  const Scenario s = gripper("pinch");
  Plant g(plant_world(s));
  const double obj0 = g.object_pos()[2], palm0 = g.palm_z();
  g.lift(0.05, 1.0, 0.5);
  EXPECT_GT(g.palm_z() - palm0, 0.045);
  EXPECT_LT(std::fabs(g.object_pos()[2] - obj0), 0.002);  // it stays on the table
  EXPECT_TRUE(g.object_contacts().empty());
}

TEST(Gripper, WrapContactStopsTheFingersShortOfTheFreeFinger) {
  // The can blocks the fingers before their quasi-static pose: the left finger ends behind the
  // free finger (negative error) — the quasi-static model's validity ends at contact.
  const GraspResult r = run_grasp(gripper("wrap"));
  EXPECT_LT(deg(r.contact_error_rad()[0]), -0.5);
  EXPECT_LT(deg(r.contact_error_rad()[1]), -0.5);
}

// ---- The quasi-static contact model against MuJoCo ----

namespace {
struct ContactCase {
  const char* object;
  double radius_mm, depth_mm, offset_mm;
  Eigen::Vector3d p_psi;
  double t_n;
};
}  // namespace

// A grid of object sizes and positions (ball, can, box; off the centre line; tension beyond first
// contact), the object pinned where it was placed, gravity off (Eq. 1 has none), the tension raised
// 1 N an action as the planner does. The touch sensor always equals the contacts' summed normal
// force. Frictionless and centred (the model's own assumptions): every settled angle within 0.5° of
// the model and every link's force within 5 % + 0.01 N (measured: 0.3°, 3 %). Off the centre line
// the frictionless tip slides round the sphere before it settles: within 1.3° (measured 1.26°).
// With the scenarios' friction μ = 1 a contact that would slide sticks instead: within 2.6° (the
// can at T = 90 N, whose contact slides furthest, measured 2.56°; the others within 1°).
TEST(ContactModel, StoppingAnglesAndContactForcesMatchMuJoCo) {
  const ContactCase cases[] = {
      {"ball", 10, 100, 0, {0, 1.25, 2.25}, 62}, {"ball", 10, 100, 0, {0, 1.25, 2.25}, 80},
      {"ball", 14, 100, 0, {0, 1.25, 2.25}, 60}, {"ball", 8, 100, 0, {0, 1.25, 2.25}, 75},
      {"ball", 10, 100, 5, {0, 1.25, 2.25}, 70}, {"ball", 12, 95, -4, {0, 1.25, 2.25}, 70},
      {"can", 45, 72, 0, {1, 0, 1.75}, 72},      {"can", 45, 72, 0, {1, 0, 1.75}, 90},
      {"can", 50, 72, 5, {1, 0, 1.75}, 72},      {"can", 40, 75, 0, {1, 0, 1.75}, 80},
      {"box", 30, 72, 0, {1, 0, 1.75}, 70},      {"box", 12, 100, 0, {0, 1.25, 2.25}, 70},
  };
  for (double mu : {0.0, 1.0})
    for (const ContactCase& c : cases) {
      Scenario s = gripper("pinch");
      s.gripper.object = c.object;
      s.gripper.object_radius_mm = c.radius_mm;
      s.gripper.object_depth_mm = c.depth_mm;
      s.gripper.object_offset_mm = c.offset_mm;
      s.gripper.friction = mu;
      s.plant.gravity = false;
      Plant g(plant_world(s));
      g.pin_object(true);
      Observation o = g.execute(c.p_psi, 0);
      for (double t = 1; t <= c.t_n; t += 1) o = g.execute(c.p_psi, t);
      o = g.execute(c.p_psi, c.t_n);  // once more: settled for the reading
      const Eigen::Vector3d k = ideal_stiffness(s.finger, c.p_psi);
      const std::string what = std::string(c.object) + " r " + std::to_string(c.radius_mm) + " offset " +
                               std::to_string(c.offset_mm) + " T " + std::to_string(c.t_n) + " mu " + std::to_string(mu);
      bool touched = false;
      for (int f = 0; f < 2; ++f) {
        const ContactEquilibrium e =
            contact_equilibrium(s.finger, k, c.t_n, FingerGeometry{}, object_for_finger(s.gripper, f));
        ASSERT_TRUE(e.converged) << what;
        EXPECT_LT(e.residual_nmm, 1e-3) << what;
        double summed[3] = {0, 0, 0};
        for (const Plant::LinkContact& lc : g.link_contacts())
          if (lc.finger == f) summed[lc.link] += lc.normal_n;
        const double tol_deg = mu > 0 ? 2.6 : c.offset_mm == 0 ? 0.5 : 1.3;
        for (int j = 0; j < 3; ++j) {
          EXPECT_NEAR(deg(o.finger_theta_rad[f][j]), deg(e.theta_rad[j]), tol_deg) << what << " finger " << f << " joint " << j;
          EXPECT_NEAR(o.finger_touch_n[f][j], summed[j], 1e-9) << what;
          if (mu == 0 && c.offset_mm == 0)
            EXPECT_NEAR(o.finger_touch_n[f][j], e.link[j].normal_n, 0.05 * e.link[j].normal_n + 0.01)
                << what << " finger " << f << " link " << j;
          touched |= e.link[j].touching;
        }
      }
      EXPECT_TRUE(touched) << what << ": every case is one of contact";
    }
}

TEST(ContactModel, WithoutTheObjectItIsEquationOne) {
  const Scenario s = gripper("pinch");
  PlanarObject none = object_for_finger(s.gripper, 1);
  none.present = false;
  const Eigen::Vector3d p(1, 2, 0.5);
  const ContactEquilibrium e = contact_equilibrium(s.finger, ideal_stiffness(s.finger, p), 70, FingerGeometry{}, none);
  EXPECT_LT((e.theta_rad - joint_angles(s.finger, p, 70)).cwiseAbs().maxCoeff(), 1e-9);
  // And far from the object (T small), the same with it.
  const ContactEquilibrium near =
      contact_equilibrium(s.finger, ideal_stiffness(s.finger, p), 10, FingerGeometry{}, object_for_finger(s.gripper, 1));
  EXPECT_FALSE(near.any_touching());
  EXPECT_LT((near.theta_rad - joint_angles(s.finger, p, 10)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ContactModel, TheGeometryIsTheModelFile) {
  // FingerGeometry's links are gripper.xml's capsules (length along x, radius).
  const Scenario s = gripper("pinch");
  Plant g(plant_world(s));
  const FingerGeometry geo;
  const char* names[3] = {"right_proximal", "right_middle", "right_distal"};
  for (int j = 0; j < 3; ++j) {
    const int id = mj_name2id(g.model(), mjOBJ_GEOM, names[j]);
    ASSERT_GE(id, 0);
    EXPECT_NEAR(g.model()->geom_size[3 * id] * 1e3, geo.radius_mm[j], 1e-9);
    EXPECT_NEAR(2 * g.model()->geom_size[3 * id + 1] * 1e3, geo.length_mm[j], 1e-9);
    // The next link's joint sits at this link's end (the chain the model walks).
    if (j < 2) {
      const int body = mj_name2id(g.model(), mjOBJ_BODY, names[j + 1]);
      ASSERT_GE(body, 0);
      EXPECT_NEAR(g.model()->body_pos[3 * body] * 1e3, geo.length_mm[j], 1e-9);
    }
  }
  // And the contact model's link tip where MuJoCo puts it: the right finger at a pose, in the
  // finger's frame (base origin, x outward, z up).
  const Eigen::Vector3d th(1.2, 0.4, 0.3);
  Scenario posed = s;
  posed.gripper.object = "none";
  Plant p(plant_world(posed));
  mjData* d = const_cast<mjData*>(p.data());
  for (int j = 0; j < 3; ++j) d->qpos[p.model()->jnt_qposadr[mj_name2id(p.model(), mjOBJ_JOINT, names[j])]] = th[j];
  mj_forward(p.model(), d);
  const int distal = mj_name2id(p.model(), mjOBJ_BODY, "right_distal"), base = mj_name2id(p.model(), mjOBJ_BODY, "right_base");
  PlanarObject far;
  far.centre_mm = Eigen::Vector2d(1e4, 0);  // the closest point of the distal link to a far +x point: its tip or root
  Eigen::Vector2d point;
  link_gap_mm(th, geo, far, 2, &point);
  const double phi = th.sum();
  const Eigen::Vector2d root_mm((d->xpos[3 * distal] - d->xpos[3 * base]) * 1e3, (d->xpos[3 * distal + 2] - d->xpos[3 * base + 2]) * 1e3);
  const Eigen::Vector2d tip_mm = root_mm + geo.length_mm[2] * Eigen::Vector2d(std::cos(phi), -std::sin(phi));
  // The closest point to a far +x point lies on the surface of the root or the tip, whichever is
  // further out, towards that point.
  const Eigen::Vector2d end = tip_mm[0] > root_mm[0] ? tip_mm : root_mm;
  const Eigen::Vector2d expected = end + geo.radius_mm[2] * (far.centre_mm - end).normalized();
  EXPECT_NEAR(point[0], expected[0], 1e-6);
  EXPECT_NEAR(point[1], expected[1], 1e-6);
}

// ---- The closed loop on the gripper and the hold plan ----

TEST(GripperClosedLoop, AtSigmaZeroItHoldsWhereThePlanSaysWithAtMostTheOpenLoopsEnergyPlusTenPercent) {
  // The pinch's fingers rest within 1° of the contact model; the wrap's proximal joint 1.15° (the
  // can's friction holds the contact where the frictionless model slides it: see the contact tests).
  for (const auto& [grasp, plan_tol_deg] : {std::pair{"pinch", 1.0}, std::pair{"wrap", 1.2}}) {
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
  s.planner.seed = 2;  // the open loop stops short of the ball with this draw (no contact at all)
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

TEST(GripperClosedLoop, SupportIsFrictionTimesNormalForceOnAVerticalContact) {
  // A contact whose normal is horizontal carries μ N; one pressing straight up carries N.
  LinkContactState c;
  c.touching = true;
  c.normal_n = 2;
  c.normal = Eigen::Vector2d(-1, 0);
  EXPECT_NEAR(contact_support_n(c, 0.5), 1.0, 1e-12);
  c.normal = Eigen::Vector2d(0, 1);
  EXPECT_NEAR(contact_support_n(c, 0.5), 2.0, 1e-12);
  GripperParams g;
  g.object = "ball";
  g.object_radius_mm = 10;
  g.object_density = 100;
  EXPECT_NEAR(object_weight_n(g), 100 * 4.0 / 3.0 * M_PI * 1e-6 * 9.81, 1e-12);
}
