#include "knuckle/sim/model_check.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "knuckle/sim/mjcf_writer.h"

namespace knuckle {
namespace {

std::string name_of(const mjModel* m, mjtObj type, int id) {
  const char* s = mj_id2name(m, type, id);
  return s ? s : "";
}
std::string shown(const mjModel* m, mjtObj type, int id) {
  const std::string s = name_of(m, type, id);
  return s.empty() ? "(unnamed #" + std::to_string(id) + ")" : s;
}
std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}
std::string quoted(const std::string& s) { return "'" + s + "'"; }
std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

// Body b is `root` or below it.
bool under(const mjModel* m, int b, int root) {
  for (; b > 0; b = m->body_parentid[b])
    if (b == root) return true;
  return root == 0;
}

}  // namespace

std::string finger_model_mismatch(const mjModel* m, int n, const std::string& prefix) {
  const std::string counted = std::to_string(n) + (n == 1 ? " knuckle" : " knuckles") + " (finger.knuckles)";
  if (n < kMinKnuckles || n > kMaxKnuckles)
    return "the scenario's finger has " + counted + ": expected " + std::to_string(kMinKnuckles) + " to " +
           std::to_string(kMaxKnuckles);
  std::vector<std::string> expected;
  for (int j = 0; j < n; ++j) expected.push_back(prefix + knuckle_joint_name(j, n));

  // The finger's hinges: named with the prefix, or on a body under its proximal link.
  const int first = mj_name2id(m, mjOBJ_JOINT, expected[0].c_str());
  const int root = first >= 0 && m->jnt_type[first] == mjJNT_HINGE ? m->jnt_bodyid[first] : -1;
  std::vector<int> hinges;
  std::vector<std::string> names;
  for (int id = 0; id < m->njnt; ++id) {
    if (m->jnt_type[id] != mjJNT_HINGE) continue;
    const std::string name = name_of(m, mjOBJ_JOINT, id);
    if (name.compare(0, prefix.size(), prefix) != 0 && !(root >= 0 && under(m, m->jnt_bodyid[id], root))) continue;
    hinges.push_back(id);
    names.push_back(shown(m, mjOBJ_JOINT, id));
  }
  std::vector<std::string> sorted_names = names, sorted_expected = expected;
  std::sort(sorted_names.begin(), sorted_names.end());
  std::sort(sorted_expected.begin(), sorted_expected.end());
  if (sorted_names != sorted_expected)
    return "has " + std::to_string(hinges.size()) + (hinges.size() == 1 ? " hinge joint" : " hinge joints") +
           (prefix.empty() ? "" : " in the finger " + quoted(prefix)) + (hinges.empty() ? "" : " (" + joined(names) + ")") +
           " where the scenario's finger has " + counted + ": expected hinges " + joined(expected);

  // In a chain: each hinge on a link below the one before (the links' order is the knuckles').
  std::vector<int> jnt(n);
  for (int j = 0; j < n; ++j) jnt[j] = mj_name2id(m, mjOBJ_JOINT, expected[j].c_str());
  for (int j = 1; j < n; ++j) {
    const int b = m->jnt_bodyid[jnt[j]], above = m->jnt_bodyid[jnt[j - 1]];
    if (b == above || !under(m, b, above))
      return "has the hinge " + quoted(expected[j]) + " on a body that is not below " + quoted(expected[j - 1]) +
             "'s: expected the hinges in a chain from the base outward, " + joined(expected);
  }

  // One filtered knuckle actuator per hinge, on it, and no more.
  const std::string knuckles_expected = "general actuators " + prefix + "knuckle1 … " + prefix + "knuckle" + std::to_string(n) +
                                        " on " + joined(expected) + ", with dyntype filter and affine gain and bias";
  for (int j = 0; j < n; ++j) {
    const std::string an = prefix + "knuckle" + std::to_string(j + 1);
    const int a = mj_name2id(m, mjOBJ_ACTUATOR, an.c_str());
    if (a < 0) return "has no actuator " + quoted(an) + ": expected " + knuckles_expected;
    if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != jnt[j])
      return "has the actuator " + quoted(an) + " on something other than the hinge " + quoted(expected[j]) + ": expected " +
             knuckles_expected;
    if (m->actuator_dyntype[a] != mjDYN_FILTER || m->actuator_gaintype[a] != mjGAIN_AFFINE ||
        m->actuator_biastype[a] != mjBIAS_AFFINE)
      return "has the actuator " + quoted(an) + " without filter dynamics and affine gain and bias (the knuckle's Eq. 1): expected " +
             knuckles_expected;
  }
  const std::string extra = prefix + "knuckle" + std::to_string(n + 1);
  if (mj_name2id(m, mjOBJ_ACTUATOR, extra.c_str()) >= 0)
    return "has an actuator " + quoted(extra) + " beyond the scenario's " + counted + ": expected " + knuckles_expected;

  // The tendon over exactly the finger's hinges: a fixed tendon's joints as listed (the plant writes
  // their coefficients), a spatial tendon's where its length changes with the hinge at qpos0.
  const std::string tn = prefix + "flexor";
  const int t = mj_name2id(m, mjOBJ_TENDON, tn.c_str());
  const std::string over = "a tendon " + quoted(tn) + " over the hinges " + joined(expected) + " and nothing else";
  if (t < 0) return "has no tendon " + quoted(tn) + ": expected " + over;
  const bool fixed = m->tendon_num[t] > 0 && m->wrap_type[m->tendon_adr[t]] == mjWRAP_JOINT;
  std::vector<mjtNum> length_per_dof(m->nv, 0.0);  // a spatial tendon's ∂length/∂q at qpos0
  std::vector<int> spanned;                          // the joints the tendon spans
  if (fixed) {
    for (int w = m->tendon_adr[t]; w < m->tendon_adr[t] + m->tendon_num[t]; ++w)
      if (m->wrap_type[w] == mjWRAP_JOINT) spanned.push_back(m->wrap_objid[w]);
  } else {
    std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
    mj_forward(m, d.get());
    for (int v = 0; v < m->nv; ++v) {
      length_per_dof[v] = d->ten_J[t * m->nv + v];
      const int jid = m->dof_jntid[v];
      if (std::fabs(length_per_dof[v]) > 1e-12 && std::find(spanned.begin(), spanned.end(), jid) == spanned.end())
        spanned.push_back(jid);
    }
  }
  std::vector<int> want = jnt, got = spanned;
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  if (got != want) {
    std::vector<std::string> s;
    for (int jid : spanned) s.push_back(shown(m, mjOBJ_JOINT, jid));
    return "has the tendon " + quoted(tn) + (s.empty() ? " over no joint" : " over " + joined(s)) + ": expected " + over;
  }

  // A motor on it whose positive tension flexes every hinge: a fixed tendon's coefficients are −r
  // (shortening with flexion), so its gear must be negative; a spatial tendon's sign is its routing's.
  const std::string mn = prefix + "tension";
  const int a = mj_name2id(m, mjOBJ_ACTUATOR, mn.c_str());
  const std::string motor = "a motor " + quoted(mn) + " on the tendon " + quoted(tn) +
                            " with gear -1 (the tendon shortens as the finger flexes)";
  if (a < 0) return "has no actuator " + quoted(mn) + ": expected " + motor;
  if (m->actuator_trntype[a] != mjTRN_TENDON || m->actuator_trnid[2 * a] != t)
    return "has the actuator " + quoted(mn) + " on something other than the tendon " + quoted(tn) + ": expected " + motor;
  if (m->actuator_dyntype[a] != mjDYN_NONE || m->actuator_gaintype[a] != mjGAIN_FIXED || m->actuator_biastype[a] != mjBIAS_NONE)
    return "has the actuator " + quoted(mn) + " with dynamics, bias or a non-fixed gain: expected " + motor;
  const double push = m->actuator_gainprm[mjNGAIN * a] * m->actuator_gear[6 * a];
  for (int j = 0; j < n; ++j) {
    const double per_rad = fixed ? -1.0 : length_per_dof[m->jnt_dofadr[jnt[j]]];
    if (!(push * per_rad > 0))
      return "has the actuator " + quoted(mn) + " (gear " + num(m->actuator_gear[6 * a]) +
             ") extending the hinge " + quoted(expected[j]) + " under positive tension: expected " + motor;
  }
  return "";
}

}  // namespace knuckle
