#include "knuckle/scenario/geometry.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace knuckle {
namespace {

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

}  // namespace

LinkChain link_chain(const Joints& th, const FingerGeometry& g) {
  LinkChain c;
  c.joint[0] = Eigen::Vector2d::Zero();
  double phi = 0;
  for (int i = 0; i < g.links(); ++i) {
    phi += th[i];
    c.dir[i] = Eigen::Vector2d(std::cos(phi), -std::sin(phi));
    c.joint[i + 1] = c.joint[i] + g.length_mm[i] * c.dir[i];
  }
  return c;
}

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

double link_gap_mm(const Joints& theta_rad, const FingerGeometry& geo, const PlanarObject& obj, int link,
                   Eigen::Vector2d* point_mm, Eigen::Vector2d* normal, Joints* gradient_mm_per_rad) {
  const LinkChain c = link_chain(theta_rad, geo);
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
    gradient_mm_per_rad->setZero(geo.links());
    for (int j = 0; j < geo.links(); ++j) {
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

}  // namespace knuckle
