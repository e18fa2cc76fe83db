#include "knuckle/model/contact_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace knuckle {
namespace {

constexpr double kMaxStepRad = 0.5 * M_PI / 180;
constexpr double kKappa = kContactStiffnessNPerMm;

// The finger's energy at tension t with the object's penalty (κ d²/2 for each link pressed in by
// d), and its gradient and Hessian: what the equilibrium minimises.
struct Penalised {
  const Joints& k;
  const Joints th0, r;
  const FingerGeometry& geo;
  const PlanarObject& obj;

  double merit(const Joints& th, double t) const {
    double u = 0;
    for (int j = 0; j < k.size(); ++j) u += 0.5 * k[j] * (th[j] - th0[j]) * (th[j] - th0[j]) - t * r[j] * th[j];
    if (obj.present)
      for (int i = 0; i < geo.links(); ++i) {
        const double d = link_gap_mm(th, geo, obj, i);
        if (d < 0) u += 0.5 * kKappa * d * d;
      }
    return u;
  }
  void derivatives(const Joints& th, double t, Joints& g, JointMatrix& h) const {
    g = k.cwiseProduct(th - th0) - t * r;
    h = k.asDiagonal().toDenseMatrix();
    if (obj.present)
      for (int i = 0; i < geo.links(); ++i) {
        Joints gd;
        const double d = link_gap_mm(th, geo, obj, i, nullptr, nullptr, &gd);
        if (d < 0) {
          g += kKappa * d * gd;
          h += kKappa * gd * gd.transpose();
        }
      }
  }
};

// Newton's method with a backtracking line search on one stage's tension t, from `th` (left at
// the solution). False if the solve stalled.
bool solve_stage(const Penalised& e, double t, Joints& th) {
  for (int it = 0; it < 200; ++it) {
    Joints g;
    JointMatrix h;
    e.derivatives(th, t, g, h);
    Joints step = -h.ldlt().solve(g);
    // A trust region of 0.5° a step: the solution follows the path the finger takes, and does not
    // jump past the object into another basin.
    const double longest = step.cwiseAbs().maxCoeff();
    if (longest > kMaxStepRad) step *= kMaxStepRad / longest;
    if (step.cwiseAbs().maxCoeff() < 1e-12) return true;
    const double m0 = e.merit(th, t);
    double a = 1;
    Joints next = th + step;
    bool descended = false;
    while (a > 1e-8) {
      if (e.merit(next, t) <= m0 + 1e-4 * a * g.dot(step)) {
        descended = true;
        break;
      }
      a *= 0.5;
      next = th + a * step;
    }
    // A line search that finds no descent is a stalled solve (not converged, the step not taken)
    // unless the step is below what the merit's rounding can resolve.
    if (!descended) return step.cwiseAbs().maxCoeff() < 1e-8;
    th = next;
    if ((a * step).cwiseAbs().maxCoeff() < 1e-11) return true;
  }
  return false;
}

}  // namespace

ContactEquilibrium contact_equilibrium(const FingerParams& f, const Joints& k, double t_n,
                                       const FingerGeometry& geo, const PlanarObject& obj, const ContactEquilibrium* from,
                                       double from_t_n) {
  const Joints th0 = f.neutral_rad, r = f.moment_arm_mm;
  const Penalised e{k, th0, r, geo, obj};
  ContactEquilibrium out;
  Joints th = from ? from->theta_rad : th0;
  const double t_start = from ? from_t_n : 0.0;
  // Stages of at most ~0.5° of free flexion on the softest joint each.
  const double free_deg = ((t_n - t_start) * r.cwiseQuotient(k)).cwiseAbs().maxCoeff() * 180 / M_PI;
  const int stages = obj.present ? std::max(1, static_cast<int>(std::ceil(2 * free_deg))) : 1;
  bool ok = true;
  for (int s = 1; s <= stages; ++s) ok &= solve_stage(e, t_start + (t_n - t_start) * s / stages, th);
  out.theta_rad = th;
  // The contact forces are the penalty's (λ = −κ d), and what is left of the torque balance.
  Joints balance = k.cwiseProduct(th - th0) - t_n * r;
  for (int i = 0; i < geo.links(); ++i) {
    LinkContactState& c = out.link[i];
    if (!obj.present) continue;
    Joints gd;
    c.gap_mm = link_gap_mm(th, geo, obj, i, &c.point_mm, &c.normal, &gd);
    // Touching: pressed in, or within 1e-6 mm of the surface.
    c.touching = c.gap_mm < 1e-6;
    c.normal_n = c.gap_mm < 0 ? -kKappa * c.gap_mm : 0.0;
    balance -= c.normal_n * gd;
  }
  out.residual_nmm = balance.cwiseAbs().maxCoeff();
  out.converged = ok;
  return out;
}

double object_weight_n(const GripperParams& g) {
  const double r = g.object_radius_mm * 1e-3, len = g.object_length_mm * 1e-3;
  double v = 0;
  if (g.object == "ball") v = 4.0 / 3.0 * M_PI * r * r * r;
  if (g.object == "can") v = M_PI * r * r * len;
  if (g.object == "box") v = 4 * r * r * len;
  return g.object_density * v * kGravityM_S2;
}

}  // namespace knuckle
