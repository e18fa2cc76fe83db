// The finger's links and the gripper's object as shapes in one finger's plane, and the gap between
// them: what the scenario's checks (the object must fit between the open fingers) and the contact
// model (model/contact_model.h, which states the frame) both measure.
#pragma once

#include <Eigen/Core>
#include <array>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The finger's links as the MJCF has them (the model is generated from the same description; a
// test checks the two agree).
struct FingerGeometry {
  Joints length_mm = (Joints(3) << 50, 35, 25).finished();
  Joints radius_mm = (Joints(3) << 8, 7, 6).finished();
  FingerGeometry() = default;
  explicit FingerGeometry(const FingerParams& f) : length_mm(f.link_length_mm), radius_mm(f.link_radius_mm) {}
  int links() const { return static_cast<int>(length_mm.size()); }
};

// The joints' positions (mm) and the links' directions at pose θ, in the finger's frame: joint[i] is
// the start of link i, joint[links] the tip; link i points along dir[i] = (cos φ_i, −sin φ_i).
struct LinkChain {
  std::array<Eigen::Vector2d, kMaxKnuckles + 1> joint;
  std::array<Eigen::Vector2d, kMaxKnuckles> dir;
};
LinkChain link_chain(const Joints& theta_rad, const FingerGeometry& geo);

enum class ObjectShape { circle, square };

struct PlanarObject {
  ObjectShape shape = ObjectShape::circle;
  double radius_mm = 10;                                  // a square's half-width
  Eigen::Vector2d centre_mm = Eigen::Vector2d(-37.5, -100);  // (x, z) in the finger's frame
  bool present = true;
};

// The gripper's object as finger `finger` (0 left, 1 right) sees it in its own frame.
PlanarObject object_for_finger(const GripperParams& g, int finger);

// The gap (mm, negative inside) between link `link` at pose θ and the object; the closest point on
// the link's surface (mm) and the unit normal from the link into the object there.
double link_gap_mm(const Joints& theta_rad, const FingerGeometry& geo, const PlanarObject& obj, int link,
                   Eigen::Vector2d* point_mm = nullptr, Eigen::Vector2d* normal = nullptr,
                   Joints* gradient_mm_per_rad = nullptr);

}  // namespace knuckle
