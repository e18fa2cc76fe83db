#include "knuckle/sim/mjcf_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "knuckle/scenario/scenario.h"

namespace knuckle {
namespace {

// What the shipped models hold and the description does not set.
constexpr double kDensity = kLinkDensityKgM3;  // kg/m³, the links' (finger.xml says why)
constexpr double kArmature = 1e-5;         // kg·m², every hinge's
constexpr double kDamping = 0.005;         // N·m·s/rad, the hinges' default
constexpr double kFloorClearanceMm = 4;    // the single finger: its reach ends this far above the floor
constexpr double kBaseZMm = 120;           // the single finger's base in finger.xml
constexpr double kBaseMarginMm = 4;        // the base box is this much thicker than the proximal link
constexpr double kTableTopMm = 100;        // the gripper's table top: the plant places objects on it
constexpr double kGapMm = 75;              // the gripper's base gap (gripper.gap_mm's default; the plant writes it)
constexpr double kLiftLoMm = -50;          // the palm slide's lower limit
constexpr double kPalmMassKg = 0.2;
constexpr double kMaxRadiusMm = 40;        // below the gripper's table height minus the lift's travel down

// The shortest text that reads back as the same double (MuJoCo parses with strtod), so that
// 35 mm / 1000 is written "0.035", exactly the double finger.xml's "0.035" gives.
std::string num(double x) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, x);
  return std::string(b, r.ptr);
}
std::string m(double mm) { return num(mm / 1000.0); }
// A derived value (a scaled damping or gain), to four digits.
std::string num4(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

std::string list_mm(const std::vector<double>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s;
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

// How far from the proximal joint the finger can reach (mm): the farthest surface point of any
// link's capsule with the links in line. Every pose stays inside this sphere.
double reach_mm(const FingerDescription& d) {
  double r = 0, end = 0;
  for (int j = 0; j < d.knuckles(); ++j) {
    end += d.link_length_mm[j];
    r = std::max(r, end + d.link_radius_mm[j]);
  }
  return r;
}

// A capsule link of density kDensity from its joint along x: its mass (kg) and its inertia about
// a transverse axis through its centre (kg·m²; a cylinder and two hemispheres).
struct LinkMass {
  double kg, centre_inertia;
};
LinkMass link_mass(double length_mm, double radius_mm) {
  const double l = length_mm / 1000, r = radius_mm / 1000;
  const double cyl = kDensity * M_PI * r * r * l, hemi = kDensity * 2.0 / 3.0 * M_PI * r * r * r;
  const double d = l / 2 + 3 * r / 8;  // a hemisphere's centroid from the capsule's centre
  const double i = cyl * (l * l / 12 + r * r / 4) + 2 * hemi * (83.0 / 320.0 * r * r + d * d);
  return {cyl + 2 * hemi, i};
}
double finger_mass_kg(const FingerDescription& d) {
  double kg = 0;
  for (int j = 0; j < d.knuckles(); ++j) kg += link_mass(d.link_length_mm[j], d.link_radius_mm[j]).kg;
  return kg;
}
// The inertia (kg·m²) about joint j of the links it carries, in line, with the hinge's armature.
double chain_inertia(const FingerDescription& d, int j) {
  double i = kArmature, x = 0;
  for (int k = j; k < d.knuckles(); ++k) {
    const LinkMass lm = link_mass(d.link_length_mm[k], d.link_radius_mm[k]);
    const double c = (x + d.link_length_mm[k] / 2) / 1000;
    i += lm.centre_inertia + lm.kg * c * c;
    x += d.link_length_mm[k];
  }
  return i;
}

// Joint j's damping: the shipped proximal joint's damping ratio (c ∝ sqrt(K I) at equal K), never
// less than the shipped 0.005. The default finger's joints carry no more than its proximal chain,
// so every one keeps the default and no joint writes its own.
double damping(const FingerDescription& d, int j) {
  static const double shipped = chain_inertia(FingerDescription{}, 0);
  return kDamping * std::max(1.0, std::sqrt(chain_inertia(d, j) / shipped));
}

// The gripper's lift scales with the mass it moves (the palm and both fingers): gain, damping and
// armature alike, so the palm moves and sags (m g / kp) as in the shipped model.
double lift_scale(const FingerDescription& d) {
  static const double shipped = kPalmMassKg + 2 * finger_mass_kg(FingerDescription{});
  return std::max(1.0, (kPalmMassKg + 2 * finger_mass_kg(d)) / shipped);
}

std::string check_each(const std::vector<double>& v, const char* field, double lo, bool lo_open, double hi,
                       const char* unit) {
  for (size_t i = 0; i < v.size(); ++i) {
    const double x = v[i];
    if (std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi) continue;
    return std::string(field) + "[" + std::to_string(i) + "] = " + num(x) + ": expected " + (lo_open ? "> " : "at least ") +
           num(lo) + " and at most " + num(hi) + " " + unit;
  }
  return "";
}

std::string check_positive(double x, const char* field, const char* unit) {
  if (std::isfinite(x) && x > 0) return "";
  return std::string(field) + " = " + num(x) + ": expected a finite value > 0 " + unit;
}

// The parts the finger and the gripper share.
struct Writer {
  const FingerDescription& d;
  const int n;
  std::string out;

  explicit Writer(const FingerDescription& desc) : d(desc), n(desc.knuckles()) {
    if (const std::string e = finger_description_error(d); !e.empty()) throw std::invalid_argument(e);
  }
  void line(int indent, const std::string& s) { out += std::string(static_cast<size_t>(indent), ' ') + s + "\n"; }

  std::string links_sentence() const {
    return std::string(n == 1 ? "One capsule link" : std::to_string(n) + " capsule links") + " (" + list_mm(d.link_length_mm) +
           " mm long, radius " + list_mm(d.link_radius_mm) + " mm)";
  }

  void visual(bool comment) {
    line(2, "<visual>");
    if (comment) line(4, "<!-- Offscreen buffer for headless rendering (fixed at context creation). -->");
    line(4, "<global offwidth=\"1920\" offheight=\"1080\"/>");
    line(4, "<quality shadowsize=\"2048\"/>");
    line(2, "</visual>");
  }
  void assets() {
    line(2, "<asset>");
    line(4, "<texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.92 0.93 0.95\" rgb2=\"0.82 0.84 0.88\" width=\"256\" height=\"256\"/>");
    line(4, "<material name=\"grid\" texture=\"grid\" texrepeat=\"8 8\" reflectance=\"0\"/>");
    line(4, "<texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.86 0.89 0.94\" rgb2=\"0.42 0.47 0.56\" width=\"256\" height=\"256\"/>");
    line(2, "</asset>");
  }
  void joint_default(int indent) {
    line(indent, "<joint type=\"hinge\" axis=\"0 1 0\" damping=\"0.005\" armature=\"1e-5\" limited=\"true\"/>");
  }
  std::string joint_attrs(int j) const {
    std::string s = "range=\"" + num(d.range_lo_deg[j]) + " " + num(d.range_hi_deg[j]) + "\"";
    if (const double c = damping(d, j); c > kDamping) s += " damping=\"" + num4(c) + "\"";
    return s;
  }

  // The links as nested bodies, each on its hinge, at `indent`. `prefix` names them ("left_");
  // `gripper`: the link class and a touch site per link; else the tip site on the distal link.
  void links(int indent, const std::string& prefix, bool gripper, int j = 0) {
    const std::string name = prefix + knuckle_joint_name(j, n);
    const std::string pos = j == 0 ? "" : " pos=\"" + m(d.link_length_mm[j - 1]) + " 0 0\"";
    const std::string fromto = "fromto=\"0 0 0 " + m(d.link_length_mm[j]) + " 0 0\"";
    const int in = indent + 2;
    line(indent, "<body name=\"" + name + "\"" + pos + ">");
    line(in, "<joint name=\"" + name + "\" " + joint_attrs(j) + "/>");
    line(in, "<geom name=\"" + name + "\"" + (gripper ? " class=\"link\" " : " ") + fromto + " size=\"" +
                 m(d.link_radius_mm[j]) + "\"/>");
    if (gripper)
      line(in, "<site name=\"" + name + "_touch\" class=\"touch\" " + fromto + " size=\"" + m(d.link_radius_mm[j] + 2) + "\"/>");
    if (j + 1 < n) links(in, prefix, gripper, j + 1);
    else if (!gripper) line(in, "<site name=\"tip\" pos=\"" + m(d.link_length_mm[j] + d.link_radius_mm[j]) + " 0 0\"/>");
    line(indent, "</body>");
  }

  void tendon(int indent, const std::string& prefix) {
    line(indent, "<fixed name=\"" + prefix + "flexor\">");
    for (int j = 0; j < n; ++j)
      line(indent + 2, "<joint joint=\"" + prefix + knuckle_joint_name(j, n) + "\" coef=\"" + m(-d.moment_arm_mm[j]) + "\"/>");
    line(indent, "</fixed>");
  }
  void tension(int indent, const std::string& prefix) {
    line(indent, "<motor name=\"" + prefix + "tension\" tendon=\"" + prefix + "flexor\" gear=\"-1\" ctrllimited=\"true\" ctrlrange=\"0 " +
                     num(d.tension_max_n) + "\"/>");
  }
  void knuckles(int indent, const std::string& prefix) {
    for (int j = 0; j < n; ++j) {
      line(indent, "<general name=\"" + prefix + "knuckle" + std::to_string(j + 1) + "\" joint=\"" + prefix +
                       knuckle_joint_name(j, n) + "\" dyntype=\"filter\" dynprm=\"" + num(d.fill_time_s) +
                       "\" gaintype=\"affine\" gainprm=\"0 -0.03 0\"");
      line(indent + 9, "biastype=\"affine\" biasprm=\"0 -0.1 0\" ctrllimited=\"true\" ctrlrange=\"0 " + num(d.pressure_max_psi) + "\"/>");
    }
  }
};

}  // namespace

std::string knuckle_joint_name(int j, int n) {
  if (n < 1 || j < 0 || j >= n)
    throw std::out_of_range("knuckle_joint_name(" + std::to_string(j) + ", " + std::to_string(n) + "): expected 0 <= j < n");
  return knuckle_name(j, n);
}

std::string finger_description_error(const FingerDescription& d) {
  const int n = d.knuckles();
  if (n < kMinKnuckles || n > kMaxKnuckles)
    return "link_length_mm has " + std::to_string(n) + " entries: expected " + std::to_string(kMinKnuckles) + " to " +
           std::to_string(kMaxKnuckles) + " knuckles";
  const std::pair<const char*, const std::vector<double>*> fields[] = {
      {"link_radius_mm", &d.link_radius_mm}, {"range_lo_deg", &d.range_lo_deg}, {"range_hi_deg", &d.range_hi_deg},
      {"moment_arm_mm", &d.moment_arm_mm}};
  for (const auto& [name, v] : fields)
    if (static_cast<int>(v->size()) != n)
      return std::string(name) + " has " + std::to_string(v->size()) + " entries: expected " + std::to_string(n) +
             ", one per knuckle as in link_length_mm";
  std::string e = check_each(d.link_length_mm, "link_length_mm", 0, true, 500, "mm");
  if (e.empty()) e = check_each(d.link_radius_mm, "link_radius_mm", 0, true, kMaxRadiusMm, "mm");
  if (e.empty()) e = check_each(d.moment_arm_mm, "moment_arm_mm", 0, true, 50, "mm");
  if (e.empty()) e = check_each(d.range_lo_deg, "range_lo_deg", -180, false, 180, "deg");
  if (e.empty()) e = check_each(d.range_hi_deg, "range_hi_deg", -180, false, 180, "deg");
  for (int j = 0; e.empty() && j < n; ++j)
    if (!(d.range_lo_deg[j] < d.range_hi_deg[j]))
      e = "range_lo_deg[" + std::to_string(j) + "] = " + num(d.range_lo_deg[j]) + " and range_hi_deg[" + std::to_string(j) +
          "] = " + num(d.range_hi_deg[j]) + ": expected lo < hi";
  if (e.empty()) e = check_positive(d.pressure_max_psi, "pressure_max_psi", "psi");
  if (e.empty()) e = check_positive(d.tension_max_n, "tension_max_n", "N");
  if (e.empty()) e = check_positive(d.fill_time_s, "fill_time_s", "s");
  return e;
}

std::string finger_mjcf(const FingerDescription& d) {
  Writer w(d);
  const double reach = reach_mm(d);
  // The scene: the base as shipped (z = 0.12 m) unless the finger could reach the floor from
  // there; then it rises so that the reach ends kFloorClearanceMm above the floor. The light keeps
  // its place relative to the base; the floor extends 0.1 m beyond the reach.
  const double base_z = std::max(kBaseZMm, reach + kFloorClearanceMm);
  const double floor_half = std::max(300.0, reach + 100);
  const double base_half = d.link_radius_mm[0] + kBaseMarginMm;
  w.line(0, "<!-- knuckle: the finger as MuJoCo ground truth (docs/DESIGN.md §3), written by knuckle::finger_mjcf");
  w.line(0, "     (sim/mjcf_writer.h) from a finger description. SI units: m, kg, N, s, rad.");
  w.line(0, "");
  w.line(0, "     " + w.links_sentence() + " on hinge joints about +y,");
  w.line(0, "     in the vertical x-z plane. Positive angles flex the finger: they turn +x towards -z, the palm side,");
  w.line(0, "     where the tendon runs. The base sits " + num4(base_z) + " mm above the floor: the finger's reach (" + num4(reach) +
                " mm,");
  w.line(0, "     links in line) ends at least 4 mm above it.");
  w.line(0, "     The plant writes K0, α, θ0, the fill time, the moment arms and the noise onto the loaded");
  w.line(0, "     model; the numbers below are placeholders with θ0 = 0, K0 = 0.1 N·m/rad, α = 0.3 /psi.");
  w.line(0, "-->");
  w.line(0, "<mujoco model=\"knuckle finger\">");
  w.line(2, "<compiler angle=\"degree\"/>");
  w.line(2, "<!-- 1 ms steps: the stiffest joint (250 N·mm/rad) with the armature below has ω·dt ≈ 0.15,");
  w.line(2, "     well inside explicit stability for the actuators' spring forces; Euler treats joint damping");
  w.line(2, "     implicitly, so heavy damping costs nothing in stability. -->");
  w.line(2, "<option timestep=\"0.001\" integrator=\"Euler\" gravity=\"0 0 -9.81\"/>");
  w.visual(true);
  w.line(2, "<default>");
  w.line(4, "<!-- damping 0.005 N·m·s/rad, the shipped finger's: critical damping 2 sqrt(K I) at K0 = 0.1 N·m/rad is");
  w.line(4, "     0.002 for its distal joint and 0.006 for its proximal chain (I ≈ 1e-4 kg·m²), where a tension step");
  w.line(4, "     overshoots ~4 %. A joint that carries more inertia than that chain has its own damping, scaled by");
  w.line(4, "     sqrt(I / I_shipped): the same damping ratio, so a long finger settles as the shipped one does.");
  w.line(4, "     armature 1e-5 kg·m²: the links' own inertia about their joints is only 1e-6 to 1e-5 kg·m²;");
  w.line(4, "     without it the explicit spring forces ring at ~300 rad/s and a 1 ms step is marginal.");
  w.line(4, "     Ranges: the description's (deg); a finger bends a little backwards and up to 110-120°. -->");
  w.joint_default(4);
  w.line(4, "<!-- Silicone-and-plastic density (Dragonskin 10 is 1070 kg/m³, printed PLA 1240; the paper gives");
  w.line(4, "     neither its links' material nor their sizes, so 1100 is an assumption).");
  w.line(4, "     Under water (plant.medium) a link weighs (1100 − 1000)/1100 = 9 % of its weight in air.");
  w.line(4, "     fluidshape=\"ellipsoid\": the geom meets the medium (MuJoCo's drag and added mass; the plant");
  w.line(4, "     adds its buoyancy, which 2.2.2's fluid model lacks). The finger's geoms never collide. -->");
  w.line(4, "<geom type=\"capsule\" density=\"1100\" contype=\"0\" conaffinity=\"0\" rgba=\"0.93 0.78 0.62 1\" fluidshape=\"ellipsoid\"/>");
  w.line(4, "<site size=\"0.0015\" rgba=\"0.9 0.2 0.2 1\"/>");
  w.line(2, "</default>");
  w.assets();
  w.line(2, "<worldbody>");
  w.line(4, "<light pos=\"0.05 -0.4 " + m(base_z + 380) + "\" dir=\"0 0.6 -0.8\" diffuse=\"0.8 0.8 0.8\"/>");
  w.line(4, "<geom name=\"floor\" type=\"plane\" pos=\"0 0 0\" size=\"" + m(floor_half) + " " + m(floor_half) +
             " 0.01\" material=\"grid\" contype=\"0\" conaffinity=\"0\"/>");
  w.line(4, "<body name=\"base\" pos=\"0 0 " + m(base_z) + "\">");
  w.line(6, "<geom name=\"base\" type=\"box\" size=\"0.015 " + m(base_half) + " " + m(base_half) +
             "\" pos=\"-0.015 0 0\" rgba=\"0.3 0.3 0.35 1\"/>");
  w.links(6, "", false);
  w.line(4, "</body>");
  w.line(2, "</worldbody>");
  w.line(2, "<tendon>");
  w.line(4, "<!-- Eq. 1's tendon: length changes by -r_j per radian of flexion at every pose (r_j in m;");
  w.line(4, "     the plant writes the scenario's moment arms here). -->");
  w.tendon(4, "");
  w.line(2, "</tendon>");
  w.line(2, "<actuator>");
  std::string controls = "T";
  for (int j = 0; j < w.n; ++j) controls += ", P" + std::to_string(j + 1);
  w.line(4, "<!-- Stateless before stateful: the control vector is [" + controls + "]; address by name.");
  w.line(4, "     gear -1 on a tendon that shortens with flexion: positive tension flexes (qfrc_j = +r_j T). -->");
  w.tension(4, "");
  w.line(4, "<!-- τ = gain·act + bias = -K0 (1 + α P)(θ - θ0): gainprm = [K0 α θ0, -K0 α, 0],");
  w.line(4, "     biasprm = [K0 θ0, -K0, 0]; act follows P (psi) with the hydraulic fill time constant (s). -->");
  w.knuckles(4, "");
  w.line(2, "</actuator>");
  w.line(0, "</mujoco>");
  return w.out;
}

std::string gripper_mjcf(const FingerDescription& d) {
  Writer w(d);
  const int n = w.n;
  const double reach = reach_mm(d), total = sum(d.link_length_mm);
  // The scene: the table stays (the plant puts the objects on its top, 0.10 m); the palm rides
  // ΣL above it, so a finger pointing straight down ends on the table top, as in the shipped
  // model. Even with the lift at its lowest the reach then ends 50 mm − (reach − ΣL) > 10 mm
  // above the floor (every radius is at most 40 mm).
  const double palm_z = kTableTopMm + total;
  const double floor_half = std::max(400.0, kGapMm / 2 + reach + 100);
  const double s = lift_scale(d);
  std::string order;
  for (int j = 0; j < n; ++j) order += (j ? ", " : "") + knuckle_joint_name(j, n);
  w.line(0, "<!-- knuckle: the paper's gripper (docs/gripper.md), written by knuckle::gripper_mjcf (sim/mjcf_writer.h):");
  w.line(0, "     two copies of the finger on a palm, facing each other, and an object on a table. SI units: m, kg, N, s, rad.");
  w.line(0, "");
  w.line(0, "     Each finger: " + w.links_sentence() + ".");
  w.line(0, "     Each finger's zero pose points outward and horizontal, and flexion turns it down, then inward");
  w.line(0, "     (hinges about the finger's own +y, exactly as in the single finger). So, relative to gravity, each");
  w.line(0, "     finger is the single finger: without an object both reach its angles. The left finger is the");
  w.line(0, "     right one turned 180° about z.");
  w.line(0, "     The palm rides ΣL = " + num4(total) + " mm above the table top: a finger pointing straight down ends there.");
  w.line(0, "     The plant writes from the scenario: the gap between the finger bases (body_pos of left_base and");
  w.line(0, "     right_base), the object (which of ball/can/box is used, its size, mass and offset, the friction");
  w.line(0, "     of links and object), the palm's height.");
  w.line(0, "     Contact (docs/DESIGN.md §3, what held objects in 2.2.2): elliptic cones, impratio 10, condim 4,");
  w.line(0, "     10 noslip iterations (without them a held object creeps down: static friction is soft);");
  w.line(0, "     the objects' contacts stiffer than the default (solref 0.004 s: at 0.02 s a light link");
  w.line(0, "     sank 1.6 mm into the object). Each link has a touch sensor on an invisible site.");
  w.line(0, "     Collision bits: links contype 2 / conaffinity 0 (never each other, never the palm), objects");
  w.line(0, "     contype 1 / conaffinity 2|1 (the links and the table), table 1/1, palm none.");
  w.line(0, "-->");
  w.line(0, "<mujoco model=\"knuckle gripper\">");
  w.line(2, "<compiler angle=\"degree\"/>");
  w.line(2, "<!-- The finger's timestep, integrator and joint defaults (the single finger's model says why). -->");
  w.line(2, "<option timestep=\"0.001\" integrator=\"Euler\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\"10\" noslip_iterations=\"10\"/>");
  w.visual(false);
  w.line(2, "<default>");
  w.joint_default(4);
  w.line(4, "<default class=\"link\">");
  w.line(6, "<geom type=\"capsule\" density=\"1100\" contype=\"2\" conaffinity=\"0\" condim=\"4\" friction=\"1 0.005 0.0001\"");
  w.line(12, "rgba=\"0.93 0.78 0.62 1\" fluidshape=\"ellipsoid\"/>");
  w.line(4, "</default>");
  w.line(4, "<!-- A touch sensor's volume: the link's capsule grown by 2 mm (a contact point lies half-way into");
  w.line(4, "     the penetration, inside it). Invisible. -->");
  w.line(4, "<default class=\"touch\">");
  w.line(6, "<site type=\"capsule\" rgba=\"0 0 0 0\" group=\"4\"/>");
  w.line(4, "</default>");
  w.line(4, "<default class=\"object\">");
  w.line(6, "<geom contype=\"1\" conaffinity=\"3\" condim=\"4\" friction=\"1 0.005 0.0001\" density=\"100\" rgba=\"0.85 0.35 0.2 1\" fluidshape=\"ellipsoid\"");
  w.line(12, "solref=\"0.004 1\" priority=\"1\"/>");
  w.line(4, "</default>");
  w.line(2, "</default>");
  w.assets();
  w.line(2, "<worldbody>");
  w.line(4, "<light pos=\"0.05 -0.4 " + m(palm_z + 390) + "\" dir=\"0 0.6 -0.8\" diffuse=\"0.8 0.8 0.8\"/>");
  w.line(4, "<geom name=\"floor\" type=\"plane\" size=\"" + m(floor_half) + " " + m(floor_half) +
             " 0.01\" material=\"grid\" contype=\"0\" conaffinity=\"0\"/>");
  w.line(4, "<geom name=\"table\" type=\"box\" pos=\"0 0 0.05\" size=\"0.2 0.12 0.05\" contype=\"1\" conaffinity=\"1\" rgba=\"0.55 0.45 0.35 1\"/>");
  w.line(4, "<body name=\"palm\" pos=\"0 0 " + m(palm_z) + "\">");
  w.line(6, "<!-- The palm rides a vertical slide under a stiff position servo (sag m g / kp < 1 mm). Its gain,");
  w.line(6, "     damping and armature scale with the mass it moves where that exceeds the shipped gripper's" +
                (s > 1 ? " (× " + num4(s) + " here)" : std::string()) + ". -->");
  w.line(6, "<joint name=\"lift\" type=\"slide\" axis=\"0 0 1\" range=\"" + m(kLiftLoMm) + " 0.15\" damping=\"" + num4(20 * s) +
             "\" armature=\"" + num4(0.01 * s) + "\"/>");
  w.line(6, "<geom name=\"palm\" type=\"box\" pos=\"0 0 0.012\" size=\"0.06 0.02 0.01\" mass=\"" + num(kPalmMassKg) +
             "\" contype=\"0\" conaffinity=\"0\"");
  w.line(12, "rgba=\"0.3 0.3 0.35 1\"/>");
  w.line(6, "<body name=\"left_base\" pos=\"" + m(-kGapMm / 2) + " 0 0\" quat=\"0 0 0 1\">");
  w.links(8, "left_", true);
  w.line(6, "</body>");
  w.line(6, "<body name=\"right_base\" pos=\"" + m(kGapMm / 2) + " 0 0\">");
  w.links(8, "right_", true);
  w.line(6, "</body>");
  w.line(4, "</body>");
  w.line(4, "<!-- The objects: the plant uses one and parks the others off the table's far end. -->");
  w.line(4, "<body name=\"ball\" pos=\"0 0 0.11\">");
  w.line(6, "<freejoint name=\"ball\"/>");
  w.line(6, "<geom name=\"ball\" class=\"object\" type=\"sphere\" size=\"0.01\"/>");
  w.line(4, "</body>");
  w.line(4, "<body name=\"can\" pos=\"0.5 0 0.145\">");
  w.line(6, "<freejoint name=\"can\"/>");
  w.line(6, "<geom name=\"can\" class=\"object\" type=\"cylinder\" size=\"0.045 0.02\" quat=\"0.7071068 0.7071068 0 0\"");
  w.line(12, "rgba=\"0.25 0.45 0.8 1\"/>");
  w.line(4, "</body>");
  w.line(4, "<body name=\"box\" pos=\"0.5 0.2 0.145\">");
  w.line(6, "<freejoint name=\"box\"/>");
  w.line(6, "<geom name=\"box\" class=\"object\" type=\"box\" size=\"0.02 0.02 0.02\" rgba=\"0.3 0.65 0.35 1\"/>");
  w.line(4, "</body>");
  w.line(2, "</worldbody>");
  w.line(2, "<tendon>");
  w.line(4, "<!-- Each finger's Eq. 1 tendon, coefficients -r_j in m (the plant writes the scenario's). -->");
  w.tendon(4, "left_");
  w.tendon(4, "right_");
  w.line(2, "</tendon>");
  w.line(2, "<sensor>");
  w.line(4, "<!-- Per-link contact sensors: the summed normal force of the contacts inside each");
  w.line(4, "     link's touch site, N. Order: left " + order + ", then right. -->");
  for (const char* side : {"left_", "right_"})
    for (int j = 0; j < n; ++j) {
      const std::string name = side + knuckle_joint_name(j, n) + "_touch";
      w.line(4, "<touch name=\"" + name + "\" site=\"" + name + "\"/>");
    }
  w.line(2, "</sensor>");
  w.line(2, "<actuator>");
  w.line(4, "<!-- Stateless first: tensions and the lift; then the " + std::to_string(2 * n) +
                " filtered knuckles (pressure, psi). Address by name. -->");
  w.tension(4, "left_");
  w.tension(4, "right_");
  w.line(4, "<position name=\"lift\" joint=\"lift\" kp=\"" + num4(5000 * s) + "\" ctrllimited=\"true\" ctrlrange=\"" + m(kLiftLoMm) +
                " 0.15\"/>");
  w.knuckles(4, "left_");
  w.knuckles(4, "right_");
  w.line(2, "</actuator>");
  w.line(0, "</mujoco>");
  return w.out;
}

}  // namespace knuckle
