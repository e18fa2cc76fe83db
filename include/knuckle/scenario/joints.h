// Per-knuckle quantities of a finger of 1 to kMaxKnuckles knuckles (docs/DESIGN.md §1).
//
// A finger's knuckle count is a scenario value, so per-knuckle vectors are sized at run time, but
// never beyond kMaxKnuckles: Joints keeps its numbers inline (no heap allocation in the planner's
// inner loops) and JointIndices is a plain array whose entries past the knuckle count stay 0, so
// two of them compare equal exactly when the knuckles' indices do.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdio>
#include <string>

namespace knuckle {

constexpr int kMaxKnuckles = 6;

// One number per knuckle (index 0 is the proximal knuckle).
using Joints = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxKnuckles, 1>;

// A matrix over the knuckles (the contact model's Hessian).
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxKnuckles, kMaxKnuckles>;

// One lattice index per knuckle; the entries from the knuckle count on are 0.
using JointIndices = std::array<int, kMaxKnuckles>;

// The actions of an n-knuckle finger: ±ΔP on each knuckle, then ±ΔT on the tendon.
constexpr int kMaxActions = 2 * kMaxKnuckles + 2;
constexpr int num_actions(int knuckles) { return 2 * knuckles + 2; }

// Every element through printf's `format`, times `scale`, joined by `sep`: "1.00, 2.00, 3.00".
inline std::string joined(const Joints& v, const char* format = "%.2f", double scale = 1, const char* sep = ", ") {
  std::string out;
  char b[64];
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    std::snprintf(b, sizeof b, format, v[j] * scale);
    if (j) out += sep;
    out += b;
  }
  return out;
}

// The same for angles in radians, written in degrees (θ × 180 / π, as rad2deg computes it).
inline std::string joined_deg(const Joints& v_rad, const char* format = "%.2f", const char* sep = ", ") {
  std::string out;
  char b[64];
  for (Eigen::Index j = 0; j < v_rad.size(); ++j) {
    std::snprintf(b, sizeof b, format, v_rad[j] * 180.0 / M_PI);
    if (j) out += sep;
    out += b;
  }
  return out;
}

// The per-knuckle columns of a table: ("p", "_psi", 3) gives "p1_psi,p2_psi,p3_psi".
inline std::string knuckle_columns(const char* prefix, const char* suffix, int n, const char* sep = ",") {
  std::string out;
  char b[16];
  for (int j = 0; j < n; ++j) {
    std::snprintf(b, sizeof b, "%d", j + 1);
    if (j) out += sep;
    out += prefix;
    out += b;
    out += suffix;
  }
  return out;
}

// Knuckle j's name in a finger of n: proximal, middle, distal for the paper's three; proximal and
// distal for two; proximal, middle1 … middle{n-2}, distal beyond three. The MJCF's hinge names.
inline std::string knuckle_name(int j, int n) {
  if (j == 0) return "proximal";
  if (j == n - 1) return "distal";
  if (n == 3) return "middle";
  char b[24];  // (std::string + to_string trips GCC 12's false -Wrestrict, PR 105651)
  std::snprintf(b, sizeof b, "middle%d", j);
  return b;
}

}  // namespace knuckle
