// An MJCF model file checked before MuJoCo reads it. MuJoCo 2.2.2 allocates what a model's sizes
// ask for before it checks them (a huge height field costs gigabytes and seconds before its error;
// a huge offscreen buffer fails inside OpenGL with a message naming neither file nor attribute),
// opening a FIFO blocks it for ever, and it has no API to look at a model before compiling it. So
// the XML is scanned here (a small tokenizer: elements and their attributes, the files it
// includes) for every size that makes MuJoCo allocate in proportion to a number, and each is held
// to a limit. No MuJoCo here.
#pragma once

#include <string>

#include "knuckle/scenario/render_settings.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/sim/mjcf_writer.h"

namespace knuckle {

// The limits, each far above what a finger, a gripper or their scenes need.
struct ModelLimits {
  // <visual><global offwidth offheight>: the offscreen framebuffer MuJoCo allocates for a render
  // context; knuckle never renders larger than kMaxPixels, so no larger buffer is of any use.
  static constexpr long long kOffscreenPixels = kMaxPixels;
  // <visual><quality shadowsize>: a shadowsize² depth texture (8192²: 256 MiB); offsamples: the
  // multisampled copy of the offscreen buffer; numslices, numstacks, numquads: the built-in shapes'
  // meshes, made for every render context.
  static constexpr long long kShadowSize = 8192, kOffSamples = 16, kShapeDivisions = 1024;
  // <asset><hfield nrow ncol> and a height field file's own size: 2^24 heights (64 MiB of floats).
  static constexpr long long kHfieldSamples = 1LL << 24;
  // <asset><texture width height> (every face of a cube or skybox) and a texture file's image:
  // 2^26 texels (192 MiB of RGB).
  static constexpr long long kTexturePixels = 1LL << 26;
  // <size>: njmax rows of constraints (mjData holds an njmax × njmax matrix: 4096² is 128 MiB),
  // nconmax contacts, nstack and nuserdata numbers (2^25: 256 MiB), nkey keyframes, nuser_* numbers
  // per element.
  static constexpr long long kConstraintRows = 4096, kContacts = 100000, kStackNumbers = 1LL << 25,
                             kKeyframes = 10000, kUserNumbers = 1000;
  // <composite count>: the bodies one composite makes.
  static constexpr long long kCompositeBodies = 10000;
  // The XML itself (and each file it includes), and how deeply includes nest.
  static constexpr long long kXmlBytes = 64LL << 20;
  static constexpr int kIncludeDepth = 8;
};

// Refuses (InputError naming the file, the element and its attribute, the limit) a model that is
// missing, is not a regular file (a FIFO would block MuJoCo for ever), or asks for more than
// ModelLimits allows; the files it includes and the asset files it names are held to the same
// rules. Anything the scan cannot read it leaves to MuJoCo's own parser and its message.
void check_model_file(const std::string& path);

// The description the MJCF writer takes, from the scenario's finger (mm, deg) and the plant's fill time.
FingerDescription finger_description(const FingerParams& f, const PlantParams& p);

// The MJCF file a scenario's plant and renderer load: plant.model as the scenario gives it, or,
// with plant.model: generated (the default), the single finger's or (`gripper`) the gripper's model
// written from the finger description (mjcf_writer.h) into a file named by a hash of its text, in
// a folder of this user's under the system's temporary folder (written atomically on every call,
// so a file there is always what this call wrote). Throws InputError naming the key.
std::string scenario_model_file(const FingerParams& f, const PlantParams& p, bool gripper);
inline std::string scenario_model_file(const Scenario& s) {
  return scenario_model_file(s.finger, s.plant, s.gripper.enabled);
}

// MuJoCo's load error as one line (its messages span lines: "XML parse error 3:\nError=…").
std::string one_line(const std::string& mujoco_message);

}  // namespace knuckle
