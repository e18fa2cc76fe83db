// The quasi-static contact model (contact_model.h: Eq. 1 with an object in the way) against MuJoCo's
// gripper: stopping angles and contact forces, and the geometry it assumes is the model file's.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>

#include "fixture.h"
#include "knuckle/model/contact_model.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/geometry.h"
#include "knuckle/sim/plant.h"
#include "sim/sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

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
      const Joints k = ideal_stiffness(s.finger, c.p_psi);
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
          if (mu == 0 && c.offset_mm == 0) {
            EXPECT_NEAR(o.finger_touch_n[f][j], e.link[j].normal_n, 0.05 * e.link[j].normal_n + 0.01)
                << what << " finger " << f << " link " << j;
          }
          touched |= e.link[j].touching;
        }
      }
      EXPECT_TRUE(touched) << what << ": every case is one of contact";
    }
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
  const Joints th = Eigen::Vector3d(1.2, 0.4, 0.3);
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
