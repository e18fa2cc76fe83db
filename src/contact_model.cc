#include "knuckle/contact_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace knuckle {
namespace {

constexpr double kMaxStepRad = 0.5 * M_PI / 180;

// Signed distance (mm) from point p to the object, and its gradient (unit, pointing out).
double object_sdf(const PlanarObject& o, const Eigen::Vector2d& p, Eigen::Vector2d* grad) {
  const Eigen::Vector2d q = p - o.centre_mm;
  if (o.shape == ObjectShape::circle) {
    const double n = q.norm();
    if (grad) *grad = n > 1e-12 ? Eigen::Vector2d(q / n) : Eigen::Vector2d(1, 0);
    return n - o.radius_mm;
  }
  // An axis-aligned square of half-width r.
  const Eigen::Vector2d a = q.cwiseAbs() - Eigen::Vector2d::Constant(o.radius_mm);
  const Eigen::Vector2d s(q[0] < 0 ? -1.0 : 1.0, q[1] < 0 ? -1.0 : 1.0);
  if (a[0] > 0 || a[1] > 0) {
    const Eigen::Vector2d out = a.cwiseMax(0.0);
    const double n = out.norm();
    if (grad) *grad = Eigen::Vector2d(s[0] * out[0], s[1] * out[1]) / n;
    return n;
  }
  if (grad) *grad = a[0] > a[1] ? Eigen::Vector2d(s[0], 0) : Eigen::Vector2d(0, s[1]);
  return std::max(a[0], a[1]);
}

// The joints' positions and the links' directions at pose θ.
struct Chain {
  std::array<Eigen::Vector2d, 4> joint;  // joint[i]: the start of link i; joint[3]: the tip
  std::array<Eigen::Vector2d, 3> dir;
};
Chain chain(const Eigen::Vector3d& th, const FingerGeometry& g) {
  Chain c;
  c.joint[0] = Eigen::Vector2d::Zero();
  double phi = 0;
  for (int i = 0; i < 3; ++i) {
    phi += th[i];
    c.dir[i] = Eigen::Vector2d(std::cos(phi), -std::sin(phi));
    c.joint[i + 1] = c.joint[i] + g.length_mm[i] * c.dir[i];
  }
  return c;
}

}  // namespace

PlanarObject object_for_finger(const GripperParams& g, int finger) {
  PlanarObject o;
  o.present = g.object != "none";
  o.shape = g.object == "box" ? ObjectShape::square : ObjectShape::circle;
  o.radius_mm = g.object_radius_mm;
  // World x of the object is the offset; the right finger's base is at +gap/2 and its x points to
  // +x; the left finger is mirrored.
  const double x = finger == 1 ? g.object_offset_mm - 0.5 * g.gap_mm : -g.object_offset_mm - 0.5 * g.gap_mm;
  o.centre_mm = Eigen::Vector2d(x, -g.object_depth_mm);
  return o;
}

double link_gap_mm(const Eigen::Vector3d& theta_rad, const FingerGeometry& geo, const PlanarObject& obj, int link,
                   Eigen::Vector2d* point_mm, Eigen::Vector2d* normal, Eigen::Vector3d* gradient_mm_per_rad) {
  const Chain c = chain(theta_rad, geo);
  const Eigen::Vector2d a = c.joint[link], b = c.joint[link + 1];
  // The closest point of the link's axis: in closed form for a circle; a square's distance along the
  // segment is convex, so a golden-section search finds its least.
  double t = 0;
  if (obj.shape == ObjectShape::circle) {
    const Eigen::Vector2d ab = b - a;
    t = std::clamp((obj.centre_mm - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  } else {
    double lo = 0, hi = 1;
    const double gr = 0.5 * (std::sqrt(5.0) - 1);
    double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
    double f1 = object_sdf(obj, a + x1 * (b - a), nullptr), f2 = object_sdf(obj, a + x2 * (b - a), nullptr);
    for (int k = 0; k < 60; ++k) {
      if (f1 < f2) {
        hi = x2, x2 = x1, f2 = f1, x1 = hi - gr * (hi - lo), f1 = object_sdf(obj, a + x1 * (b - a), nullptr);
      } else {
        lo = x1, x1 = x2, f1 = f2, x2 = lo + gr * (hi - lo), f2 = object_sdf(obj, a + x2 * (b - a), nullptr);
      }
    }
    t = 0.5 * (lo + hi);
    // The ends too: the least may sit at a clamped end, where the search only approaches it.
    for (double e : {0.0, 1.0})
      if (object_sdf(obj, a + e * (b - a), nullptr) < object_sdf(obj, a + t * (b - a), nullptr)) t = e;
  }
  const Eigen::Vector2d p = a + t * (b - a);
  Eigen::Vector2d n;
  const double gap = object_sdf(obj, p, &n) - geo.radius_mm[link];
  if (point_mm) *point_mm = p - geo.radius_mm[link] * n;
  if (normal) *normal = -n;
  if (gradient_mm_per_rad) {
    // The closest point moves with the link (envelope theorem): turning joint j by dθ moves it by
    // dθ (p_z − a_z, −(p_x − a_x)) relative to that joint.
    for (int j = 0; j < 3; ++j) {
      if (j > link) {
        (*gradient_mm_per_rad)[j] = 0;
        continue;
      }
      const Eigen::Vector2d r = p - c.joint[j];
      (*gradient_mm_per_rad)[j] = n.dot(Eigen::Vector2d(r[1], -r[0]));
    }
  }
  return gap;
}

ContactEquilibrium contact_equilibrium(const FingerParams& f, const Eigen::Vector3d& k, double t_n,
                                       const FingerGeometry& geo, const PlanarObject& obj, const ContactEquilibrium* from,
                                       double from_t_n) {
  const Eigen::Vector3d th0 = f.neutral_rad, r = f.moment_arm_mm;
  ContactEquilibrium out;
  const double kappa = 1e4;  // N/mm: the penalty's stiffness (1 N presses 1e-4 mm in)
  auto merit = [&](const Eigen::Vector3d& th, double t) {
    double u = 0;
    for (int j = 0; j < 3; ++j) u += 0.5 * k[j] * (th[j] - th0[j]) * (th[j] - th0[j]) - t * r[j] * th[j];
    if (obj.present)
      for (int i = 0; i < 3; ++i) {
        const double d = link_gap_mm(th, geo, obj, i);
        if (d < 0) u += 0.5 * kappa * d * d;
      }
    return u;
  };
  Eigen::Vector3d th = from ? from->theta_rad : th0;
  const double t_start = from ? from_t_n : 0.0;
  // Stages of at most ~0.5° of free flexion on the softest joint each.
  const double free_deg = ((t_n - t_start) * r.cwiseQuotient(k)).cwiseAbs().maxCoeff() * 180 / M_PI;
  const int stages = obj.present ? std::max(1, static_cast<int>(std::ceil(2 * free_deg))) : 1;
  bool ok = true;
  for (int s = 1; s <= stages; ++s) {
    const double t = t_start + (t_n - t_start) * s / stages;
    bool stage_ok = false;
    for (int it = 0; it < 200; ++it) {
      Eigen::Vector3d g = k.cwiseProduct(th - th0) - t * r;
      Eigen::Matrix3d h = k.asDiagonal();
      if (obj.present)
        for (int i = 0; i < 3; ++i) {
          Eigen::Vector3d gd;
          const double d = link_gap_mm(th, geo, obj, i, nullptr, nullptr, &gd);
          if (d < 0) {
            g += kappa * d * gd;
            h += kappa * gd * gd.transpose();
          }
        }
      Eigen::Vector3d step = -h.ldlt().solve(g);
      // A trust region of 0.5° a step: the solution follows the path the finger takes, and does not
      // jump past the object into another basin.
      const double longest = step.cwiseAbs().maxCoeff();
      if (longest > kMaxStepRad) step *= kMaxStepRad / longest;
      if (step.cwiseAbs().maxCoeff() < 1e-12) {
        stage_ok = true;
        break;
      }
      const double m0 = merit(th, t);
      double a = 1;
      Eigen::Vector3d next = th + step;
      bool descended = false;
      while (a > 1e-8) {
        if (merit(next, t) <= m0 + 1e-4 * a * g.dot(step)) {
          descended = true;
          break;
        }
        a *= 0.5;
        next = th + a * step;
      }
      // A line search that finds no descent is a stalled solve (not converged, the step not taken)
      // unless the step is below what the merit's rounding can resolve.
      if (!descended) {
        stage_ok = step.cwiseAbs().maxCoeff() < 1e-8;
        break;
      }
      th = next;
      if ((a * step).cwiseAbs().maxCoeff() < 1e-11) {
        stage_ok = true;
        break;
      }
    }
    ok &= stage_ok;
  }
  out.theta_rad = th;
  // The contact forces are the penalty's (λ = −κ d), and what is left of the torque balance.
  Eigen::Vector3d balance = k.cwiseProduct(th - th0) - t_n * r;
  for (int i = 0; i < 3; ++i) {
    LinkContactState& c = out.link[i];
    if (!obj.present) continue;
    Eigen::Vector3d gd;
    c.gap_mm = link_gap_mm(th, geo, obj, i, &c.point_mm, &c.normal, &gd);
    // Touching: pressed in, or within 1e-6 mm of the surface.
    c.touching = c.gap_mm < 1e-6;
    c.normal_n = c.gap_mm < 0 ? -kappa * c.gap_mm : 0.0;
    balance -= c.normal_n * gd;
  }
  out.residual_nmm = balance.cwiseAbs().maxCoeff();
  out.converged = ok;
  return out;
}

double contact_support_n(const LinkContactState& c, double mu) {
  if (!c.touching) return 0;
  // The tangent in the plane, either way along the surface: friction may act up or down it.
  const Eigen::Vector2d t(-c.normal[1], c.normal[0]);
  return c.normal_n * (c.normal[1] + mu * std::fabs(t[1]));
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
