// The generated MJCF (sim/mjcf_writer.h): with the default description it is the shipped
// models/finger.xml and models/gripper.xml in every array MuJoCo compiles and in what it
// simulates; for 1 to 6 knuckles it loads, flexes as Eq. 1 says, fits its scene, and the
// gripper's fingers are mirror images.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <mujoco/mjxmacro.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/sim/mjcf_writer.h"
#include "knuckle/sim/model_check.h"
#include "mujoco_fixture.h"
#include "sim/mjcf_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// Every difference between two compiled models beyond `tol`: each size (MJMODEL_INTS), each array
// (MJMODEL_POINTERS: positions, masses, inertias, sizes, ranges, wraps, actuator parameters,
// sensors, names, …), the options, the visual settings and the statistics.
template <typename T>
void compare(const char* what, const T* a, const T* b, long count, double tol, std::vector<std::string>& out) {
  for (long i = 0; i < count; ++i) {
    const double x = static_cast<double>(a[i]), y = static_cast<double>(b[i]);
    if (!(std::fabs(x - y) <= tol)) {
      out.push_back(std::string(what) + "[" + std::to_string(i) + "]: " + std::to_string(x) + " vs " + std::to_string(y));
      return;  // one line an array
    }
  }
}
std::vector<std::string> model_differences(const mjModel* a, const mjModel* b, double tol) {
  std::vector<std::string> out;
#define X(name) compare(#name, &a->name, &b->name, 1, 0, out);
  MJMODEL_INTS
#undef X
  if (!out.empty()) return out;  // the arrays' lengths differ
  const mjModel* m = a;
  MJMODEL_POINTERS_PREAMBLE(m)
#define X(type, name, nr, nc) compare(#name, a->name, b->name, static_cast<long>(a->nr) * (nc), tol, out);
  MJMODEL_POINTERS
#undef X
#define X(type, name) compare("opt." #name, &a->opt.name, &b->opt.name, 1, tol, out);
  MJOPTION_SCALARS
#undef X
#define X(name, n) compare("opt." #name, a->opt.name, b->opt.name, n, tol, out);
  MJOPTION_VECTORS
#undef X
  if (std::memcmp(&a->vis, &b->vis, sizeof a->vis) != 0) out.push_back("vis");
  compare("stat", &a->stat.meaninertia, &b->stat.meaninertia, sizeof a->stat / sizeof(mjtNum), tol, out);
  return out;
}

// The plant's knuckles (Plant::write_knuckles) for K0 = 100 N·mm/rad, α = 0.3 /psi and θ0 =
// (50°, 0, …), the pinch scenario's, on every knuckle actuator; the hinges at θ0.
constexpr double kK0 = 0.1, kAlpha = 0.3;
double neutral_rad(int j) { return j == 0 ? 50 * M_PI / 180 : 0.0; }
void write_knuckles(mjModel* m, const std::vector<int>& knuckles) {
  for (size_t j = 0; j < knuckles.size(); ++j) {
    const int a = knuckles[j];
    const double th0 = neutral_rad(static_cast<int>(j));
    mjtNum* g = m->actuator_gainprm + mjNGAIN * a;
    mjtNum* b = m->actuator_biasprm + mjNBIAS * a;
    g[0] = kK0 * kAlpha * th0, g[1] = -kK0 * kAlpha, g[2] = 0;
    b[0] = kK0 * th0, b[1] = -kK0, b[2] = 0;
  }
}

int id(const mjModel* m, mjtObj type, const std::string& name) {
  const int i = mj_name2id(m, type, name.c_str());
  EXPECT_GE(i, 0) << name;
  return i;
}

struct FingerIds {
  std::vector<int> jnt, knuckle;
  int tension = -1;
};
FingerIds finger_ids(const mjModel* m, int n, const std::string& prefix) {
  FingerIds f;
  for (int j = 0; j < n; ++j) {
    f.jnt.push_back(id(m, mjOBJ_JOINT, prefix + knuckle_joint_name(j, n)));
    f.knuckle.push_back(id(m, mjOBJ_ACTUATOR, prefix + "knuckle" + std::to_string(j + 1)));
  }
  f.tension = id(m, mjOBJ_ACTUATOR, prefix + "tension");
  return f;
}

// Simulates `seconds` from θ0 under pressures p (psi, knuckle j gets p_j) and tension t (N) on
// every finger, in air or water as the plant sets them; returns qpos at the end.
std::vector<double> run(mjModel* m, const std::vector<std::string>& prefixes, int n, const std::vector<double>& p, double t,
                        bool water, double seconds) {
  m->opt.density = water ? 1000 : 0;
  m->opt.viscosity = water ? 0.0009 : 0;
  DataPtr d = make_data(m);
  for (const std::string& prefix : prefixes) {
    const FingerIds f = finger_ids(m, n, prefix);
    write_knuckles(m, f.knuckle);
    for (int j = 0; j < n; ++j) {
      d->qpos[m->jnt_qposadr[f.jnt[j]]] = neutral_rad(j);
      d->ctrl[f.knuckle[j]] = p[j];
    }
    d->ctrl[f.tension] = t;
  }
  mj_forward(m, d.get());
  const long steps = std::lround(seconds / m->opt.timestep);
  for (long k = 0; k < steps; ++k) mj_step(m, d.get());
  return std::vector<double>(d->qpos, d->qpos + m->nq);
}

// The largest |a − b| of two state vectors of equal length.
double largest_difference(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double w = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) w = std::max(w, std::fabs(a[i] - b[i]));
  return w;
}

void expect_equivalent(const std::string& shipped_file, const std::string& generated, const std::vector<std::string>& prefixes) {
  ModelPtr shipped = load_mjcf_file(model(shipped_file)), made = load_mjcf_text(generated);
  ASSERT_TRUE(shipped && made);
  for (const std::string& d : model_differences(shipped.get(), made.get(), 1e-12)) ADD_FAILURE() << shipped_file << ": " << d;
  // The same grid of controls, ~2 s simulated in each: pressures mixed across the knuckles.
  int runs = 0;
  for (const bool water : {false, true})
    for (const double p : {0.0, 2.5, 5.0})
      for (const double t : {0.0, 40.0, 120.0}) {
        const std::vector<double> ps = {p, std::fmod(p + 1.5, 5.0), std::fmod(p + 3.0, 5.0)};
        const std::vector<double> a = run(shipped.get(), prefixes, 3, ps, t, water, 2.0);
        const std::vector<double> b = run(made.get(), prefixes, 3, ps, t, water, 2.0);
        EXPECT_LE(largest_difference(a, b), 1e-9) << shipped_file << " P " << p << " T " << t << (water ? " water" : " air");
        ++runs;
      }
  EXPECT_EQ(runs, 18);
}

}  // namespace

TEST(MjcfWriter, JointNamesFollowTheKnuckleCount) {
  EXPECT_EQ(knuckle_joint_name(0, 1), "proximal");
  EXPECT_EQ(knuckle_joint_name(0, 2) + " " + knuckle_joint_name(1, 2), "proximal distal");
  EXPECT_EQ(knuckle_joint_name(1, 3), "middle");
  std::string six;
  for (int j = 0; j < 6; ++j) six += knuckle_joint_name(j, 6) + " ";
  EXPECT_EQ(six, "proximal middle1 middle2 middle3 middle4 distal ");
  EXPECT_THROW(knuckle_joint_name(3, 3), std::out_of_range);
  EXPECT_THROW(knuckle_joint_name(-1, 3), std::out_of_range);
}

TEST(MjcfWriter, TheDefaultDescriptionIsTheShippedFingerInEveryArrayAndEveryStep) {
  expect_equivalent("finger.xml", finger_mjcf(FingerDescription{}), {""});
}

TEST(MjcfWriter, TheDefaultDescriptionIsTheShippedGripperInEveryArrayAndEveryStep) {
  expect_equivalent("gripper.xml", gripper_mjcf(FingerDescription{}), {"left_", "right_"});
}

// The comparison itself: a middle link 1 µm longer shows in the arrays and in the motion.
TEST(MjcfWriter, TheComparisonSeesAOneMicronChange) {
  FingerDescription d;
  d.link_length_mm[1] = 35.001;
  ModelPtr shipped = load_mjcf_file(model("finger.xml")), made = load_mjcf_text(finger_mjcf(d));
  ASSERT_TRUE(shipped && made);
  std::string all;
  for (const std::string& line : model_differences(shipped.get(), made.get(), 1e-12)) all += line + "\n";
  EXPECT_NE(all.find("body_pos["), std::string::npos) << all;
  EXPECT_NE(all.find("geom_size["), std::string::npos) << all;
  EXPECT_NE(all.find("body_mass["), std::string::npos) << all;
  const std::vector<double> ps = {2.5, 1, 4};
  EXPECT_GT(largest_difference(run(shipped.get(), {""}, 3, ps, 40, false, 2.0), run(made.get(), {""}, 3, ps, 40, false, 2.0)), 1e-9);
}

TEST(MjcfWriter, TheDescriptionReachesTheModel) {
  FingerDescription d;
  d.link_length_mm = {40, 30, 20};
  d.moment_arm_mm = {1.5, 1, 0.5};
  d.range_hi_deg = {90, 80, 70};
  d.pressure_max_psi = 8, d.tension_max_n = 60, d.fill_time_s = 0.1;
  ModelPtr m = load_mjcf_text(finger_mjcf(d));
  ASSERT_TRUE(m);
  const FingerIds f = finger_ids(m.get(), 3, "");
  const int tendon = id(m.get(), mjOBJ_TENDON, "flexor");
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * f.jnt[j] + 1], d.range_hi_deg[j] * M_PI / 180);
    EXPECT_DOUBLE_EQ(m->wrap_prm[m->tendon_adr[tendon] + j], -d.moment_arm_mm[j] / 1000);
    EXPECT_DOUBLE_EQ(m->geom_size[3 * id(m.get(), mjOBJ_GEOM, knuckle_joint_name(j, 3)) + 1], d.link_length_mm[j] / 2000);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * f.knuckle[j] + 1], 8);
    EXPECT_DOUBLE_EQ(m->actuator_dynprm[mjNDYN * f.knuckle[j]], 0.1);
  }
  EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * f.tension + 1], 60);
  // The tip site at the distal link's end (its length and its capsule's cap).
  EXPECT_DOUBLE_EQ(m->site_pos[3 * id(m.get(), mjOBJ_SITE, "tip")], (20 + 6) / 1000.0);
}

TEST(MjcfWriter, ABadDescriptionIsRefusedNamingTheField) {
  FingerDescription d;
  EXPECT_EQ(finger_description_error(d), "");
  d.link_radius_mm[2] = 0;
  EXPECT_EQ(finger_description_error(d), "link_radius_mm[2] = 0: expected > 0 and at most 40 mm");
  EXPECT_THROW(finger_mjcf(d), std::invalid_argument);
  EXPECT_THROW(gripper_mjcf(d), std::invalid_argument);
  d = FingerDescription{};
  d.moment_arm_mm.pop_back();
  EXPECT_NE(finger_description_error(d).find("moment_arm_mm has 2 entries: expected 3"), std::string::npos)
      << finger_description_error(d);
  d = described(7);
  EXPECT_NE(finger_description_error(d).find("expected 1 to 6 knuckles"), std::string::npos);
  d = FingerDescription{};
  d.range_lo_deg[1] = 115;
  EXPECT_NE(finger_description_error(d).find("expected lo < hi"), std::string::npos);
  d = FingerDescription{};
  d.fill_time_s = std::nan("");
  EXPECT_NE(finger_description_error(d).find("fill_time_s"), std::string::npos);
}

// For 1 to 6 knuckles: N hinges, N knuckles and the tension per finger; at T > 0 (gravity off,
// no pressure) every hinge flexes to Eq. 1's θ_j = θ0_j + r_j T / K0_j and the tip turns to the
// palm side (−z).
TEST(MjcfWriter, EveryKnuckleCountLoadsAndFlexesEveryJointAsEq1Says) {
  for (const bool long_links : {false, true})
    for (int n = 1; n <= 6; ++n) {
      SCOPED_TRACE("N = " + std::to_string(n) + (long_links ? ", long links" : ""));
      const FingerDescription desc = described(n, long_links);
      ModelPtr m = load_mjcf_text(finger_mjcf(desc));
      ASSERT_TRUE(m);
      EXPECT_EQ(m->njnt, n);
      EXPECT_EQ(m->nu, n + 1);
      EXPECT_EQ(m->na, n);
      EXPECT_EQ(finger_model_mismatch(m.get(), n, ""), "");
      const FingerIds f = finger_ids(m.get(), n, "");
      for (int j = 0; j < n; ++j) EXPECT_EQ(m->jnt_type[f.jnt[j]], mjJNT_HINGE);
      m->opt.gravity[2] = 0;
      DataPtr d = make_data(m.get());
      for (int j = 0; j < n; ++j) {
        const int a = f.knuckle[j];
        m->actuator_gainprm[mjNGAIN * a + 1] = -kK0 * kAlpha, m->actuator_biasprm[mjNBIAS * a + 1] = -kK0;
      }
      const double t = 20;
      d->ctrl[f.tension] = t;
      // Until settled (every joint slower than 1e-8 rad/s for 0.1 s), at most 30 s: a long finger's
      // period grows with its inertia.
      double still = 0;
      for (long k = 0; k < 30000 && still < 0.1; ++k) {
        mj_step(m.get(), d.get());
        double v = 0;
        for (int i = 0; i < m->nv; ++i) v = std::max(v, std::fabs(d->qvel[i]));
        still = v < 1e-8 ? still + m->opt.timestep : 0;
      }
      EXPECT_GE(still, 0.1) << "did not settle";
      for (int j = 0; j < n; ++j) {
        const double eq1 = desc.moment_arm_mm[j] * 1e-3 * t / kK0;
        EXPECT_GT(d->qpos[m->jnt_qposadr[f.jnt[j]]], 0) << j;
        EXPECT_NEAR(d->qpos[m->jnt_qposadr[f.jnt[j]]], eq1, 1e-6) << j;
      }
      const int tip = id(m.get(), mjOBJ_SITE, "tip"), base = id(m.get(), mjOBJ_BODY, "base");
      EXPECT_LT(d->site_xpos[3 * tip + 2], d->xpos[3 * base + 2]);
    }
}

// The lowest point of the links (the models' only capsules) over the pose pointing straight down
// and poses drawn within the joint limits, with the slides at `slide_q`.
double lowest_link_point(const mjModel* m, double slide_q) {
  DataPtr d = make_data(m);
  std::mt19937 rng(7);
  double low = 1e9;
  for (int pose = 0; pose < 2000; ++pose) {
    for (int j = 0; j < m->njnt; ++j) {
      const double* r = m->jnt_range + 2 * j;
      const std::string name = mj_id2name(m, mjOBJ_JOINT, j);
      const bool proximal = name.size() >= 8 && name.compare(name.size() - 8, 8, "proximal") == 0;
      if (m->jnt_type[j] == mjJNT_HINGE)
        d->qpos[m->jnt_qposadr[j]] = pose == 0 ? (proximal ? M_PI / 2 : 0) : std::uniform_real_distribution<double>(r[0], r[1])(rng);
      else if (m->jnt_type[j] == mjJNT_SLIDE)
        d->qpos[m->jnt_qposadr[j]] = slide_q;
    }
    mj_kinematics(m, d.get());
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] != mjGEOM_CAPSULE) continue;
      const double* x = d->geom_xpos + 3 * g;
      const double half = m->geom_size[3 * g + 1], r = m->geom_size[3 * g];
      const double axis_z = d->geom_xmat[9 * g + 8];  // the capsule's axis (its z) in world z
      low = std::min(low, x[2] - std::fabs(axis_z) * half - r);
    }
  }
  return low;
}

// The scene rule (docs/DESIGN.md §3): the single finger's reach ends above the floor (z = 0), its
// base as shipped unless it must rise; the gripper's palm rides ΣL above the table top, so a
// finger pointing straight down ends on the table top and never reaches the floor, even with the
// lift at its lowest. The floor extends beyond the reach.
TEST(MjcfWriter, LongFingersStillFitTheScene) {
  for (const bool long_links : {false, true})
    for (int n = 1; n <= 6; ++n) {
      SCOPED_TRACE("N = " + std::to_string(n) + (long_links ? ", long links" : ""));
      const FingerDescription desc = described(n, long_links);
      double total_m = 0;
      for (double l : desc.link_length_mm) total_m += l / 1000;
      ModelPtr f = load_mjcf_text(finger_mjcf(desc)), g = load_mjcf_text(gripper_mjcf(desc));
      ASSERT_TRUE(f && g);
      EXPECT_GT(lowest_link_point(f.get(), 0), 0.0039);
      const int base = id(f.get(), mjOBJ_BODY, "base");
      EXPECT_GE(f->body_pos[3 * base + 2], 0.12);
      const int floor = id(f.get(), mjOBJ_GEOM, "floor");
      EXPECT_GT(f->geom_size[3 * floor], total_m + 0.05);

      const int lift = id(g.get(), mjOBJ_JOINT, "lift"), palm = id(g.get(), mjOBJ_BODY, "palm");
      const int table = id(g.get(), mjOBJ_GEOM, "table");
      const double table_top = g->geom_pos[3 * table + 2] + g->geom_size[3 * table + 2];
      EXPECT_NEAR(table_top, 0.10, 1e-12);  // where the plant places the objects
      EXPECT_NEAR(g->body_pos[3 * palm + 2], table_top + total_m, 1e-12);
      EXPECT_GT(lowest_link_point(g.get(), g->jnt_range[2 * lift]), 0.0);
    }
}

// The gripper for 1 to 6 knuckles: each finger the checked N-knuckle finger with a touch sensor per
// link; under the same controls the left finger is the right one mirrored in x (gravity on, the
// objects parked far away), and the palm holds its height under the servo (sag < 1 mm).
TEST(MjcfWriter, EveryKnuckleCountGivesAGripperOfMirroredFingers) {
  for (const bool long_links : {false, true})
    for (int n = 1; n <= 6; ++n) {
      SCOPED_TRACE("N = " + std::to_string(n) + (long_links ? ", long links" : ""));
      ModelPtr m = load_mjcf_text(gripper_mjcf(described(n, long_links)));
      ASSERT_TRUE(m);
      int hinges = 0;
      for (int j = 0; j < m->njnt; ++j) hinges += m->jnt_type[j] == mjJNT_HINGE;
      EXPECT_EQ(hinges, 2 * n);
      EXPECT_EQ(m->nu, 2 * n + 3);
      EXPECT_EQ(m->na, 2 * n);
      EXPECT_EQ(m->nsensor, 2 * n);
      for (const char* side : {"left_", "right_"}) {
        EXPECT_EQ(finger_model_mismatch(m.get(), n, side), "") << side;
        for (int j = 0; j < n; ++j)
          EXPECT_EQ(m->sensor_type[id(m.get(), mjOBJ_SENSOR, side + knuckle_joint_name(j, n) + "_touch")], mjSENS_TOUCH);
      }
      const FingerIds left = finger_ids(m.get(), n, "left_"), right = finger_ids(m.get(), n, "right_");
      DataPtr d = make_data(m.get());
      for (const char* object : {"ball", "can", "box"}) {
        mjtNum* q = d->qpos + m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, object)];
        q[0] = 5, q[1] = object[0] == 'b' ? (object[1] == 'a' ? 5 : -5) : 0;
      }
      for (const FingerIds* f : {&left, &right}) {
        write_knuckles(m.get(), f->knuckle);
        for (int j = 0; j < n; ++j) d->ctrl[f->knuckle[j]] = 1 + j % 3;
        d->ctrl[f->tension] = 30;
      }
      for (int k = 0; k < 2000; ++k) mj_step(m.get(), d.get());
      for (int j = 0; j < n; ++j) {
        const double ql = d->qpos[m->jnt_qposadr[left.jnt[j]]], qr = d->qpos[m->jnt_qposadr[right.jnt[j]]];
        EXPECT_GT(qr, 0) << j;
        EXPECT_NEAR(ql, qr, 1e-9) << j;
        const double* xl = d->xpos + 3 * m->jnt_bodyid[left.jnt[j]];
        const double* xr = d->xpos + 3 * m->jnt_bodyid[right.jnt[j]];
        EXPECT_NEAR(xl[0], -xr[0], 1e-9) << j;
        EXPECT_NEAR(xl[1], xr[1], 1e-9) << j;
        EXPECT_NEAR(xl[2], xr[2], 1e-9) << j;
      }
      const int palm = id(m.get(), mjOBJ_BODY, "palm");
      EXPECT_NEAR(d->xpos[3 * palm + 2], m->body_pos[3 * palm + 2], 1e-3);
    }
}
