#include "knuckle/render/renderer.h"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cstring>

#include "knuckle/sim/model_file.h"
#include "knuckle/sim/plant.h"

namespace knuckle {

struct Renderer::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;      // the finger as simulated
  mjData* ghost = nullptr;  // posed for each ghost in turn
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> osmesa_buffer;
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjvPerturb pert;
  mjrContext con;
  bool scene_made = false, context_made = false;
  int width = 0, height = 0;
  std::vector<JointIndices> finger_qadr;  // each finger's hinge addresses ("", left_, right_)
  std::vector<bool> finger_body;                // per body: a finger link (ghosts show only those)
  int finger_knuckles = 0;                      // hinges per finger

  // Makes this renderer's context current on the calling thread: several renderers may live in
  // one process (the Python bindings keep one per environment), and GL draws into whichever
  // context is current.
  void make_current() {
    if (!OSMesaMakeCurrent(ctx, osmesa_buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw RenderError("OSMesa: cannot make the context current");
  }

  ~Impl() {
    // Free the GL objects in this context, not in whichever is current.
    if (context_made && OSMesaMakeCurrent(ctx, osmesa_buffer.data(), GL_UNSIGNED_BYTE, width, height))
      mjr_freeContext(&con);
    if (scene_made) mjv_freeScene(&scn);
    if (ctx) OSMesaDestroyContext(ctx);
    if (ghost) mj_deleteData(ghost);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  // Adds the model's moving geoms posed at `q` as a translucent copy in one colour.
  void find_fingers() {
    finger_body.assign(m->nbody, false);
    // A finger's hinges are named as knuckle_name names them (proximal … distal): the longest
    // such chain the model has is the finger.
    for (const char* prefix : {"", "left_", "right_"})
      for (int n = kMaxKnuckles; n >= 1; --n) {
        JointIndices adr{};
        bool ok = true;
        for (int j = 0; j < n && ok; ++j) {
          const int id = mj_name2id(m, mjOBJ_JOINT, (std::string(prefix) + knuckle_name(j, n)).c_str());
          ok = id >= 0;
          if (ok) adr[j] = m->jnt_qposadr[id];
        }
        if (!ok) continue;
        for (int j = 0; j < n; ++j)
          finger_body[m->jnt_bodyid[mj_name2id(m, mjOBJ_JOINT, (std::string(prefix) + knuckle_name(j, n)).c_str())]] = true;
        finger_qadr.push_back(adr);
        finger_knuckles = n;
        break;
      }
  }

  // Adds every finger's links posed at `q` (the rest as simulated) as a translucent copy.
  void add_ghost(const Joints& q, const float rgba[4]) {
    mju_copy(ghost->qpos, d->qpos, m->nq);
    for (const auto& adr : finger_qadr)
      for (int j = 0; j < finger_knuckles && j < q.size(); ++j) ghost->qpos[adr[j]] = q[j];
    mj_kinematics(m, ghost);
    const int first = scn.ngeom;
    mjv_addGeoms(m, ghost, &opt, &pert, mjCAT_DYNAMIC, &scn);
    int kept = first;
    for (int i = first; i < scn.ngeom; ++i) {
      mjvGeom g = scn.geoms[i];
      if (g.objtype != mjOBJ_GEOM || g.objid < 0 || !finger_body[m->geom_bodyid[g.objid]]) continue;
      std::memcpy(g.rgba, rgba, sizeof(float) * 4);
      g.segid = -1;
      // A shade larger than the finger, so that a ghost over the finger does not z-fight with it.
      for (float& s : g.size) s *= 1.02f;
      scn.geoms[kept++] = g;
    }
    scn.ngeom = kept;
  }
};

Renderer::Renderer(const std::string& model_path, int width, int height, CameraSettings c)
    : impl_(std::make_unique<Impl>()), w_(width), h_(height) {
  install_mujoco_handlers();
  Impl& r = *impl_;
  try {
    check_model_file(model_path);  // before MuJoCo opens it or allocates what it asks for
  } catch (const InputError& e) {
    throw RenderError(e.file(), e.where(), e.detail());
  }
  char err[4096] = "";
  r.m = mj_loadXML(model_path.c_str(), nullptr, err, sizeof err);
  if (!r.m) throw RenderError(model_path + ": cannot load the MJCF model: " + (err[0] ? one_line(err) : std::string("unknown error")));
  take_mujoco_warnings();
  const int offw = r.m->vis.global.offwidth, offh = r.m->vis.global.offheight;
  if (width < 16 || height < 16 || width > offw || height > offh)
    throw RenderError("resolution " + std::to_string(width) + "x" + std::to_string(height) + " is outside 16x16 … " +
                      std::to_string(offw) + "x" + std::to_string(offh) + ", the offscreen buffer of " + model_path +
                      " (<visual><global offwidth offheight>)");
  r.d = mj_makeData(r.m);
  r.ghost = mj_makeData(r.m);
  r.find_fingers();

  // OSMesa renders into memory: MuJoCo's GL loader finds its functions in this process.
  r.ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!r.ctx) throw RenderError("OSMesa: cannot create a context (is libosmesa6 installed?)");
  r.osmesa_buffer.resize(static_cast<size_t>(width) * height * 4);
  r.width = width, r.height = height;
  r.make_current();

  mjv_defaultScene(&r.scn);
  mjv_makeScene(r.m, &r.scn, 2000);
  r.scene_made = true;
  mjv_defaultOption(&r.opt);
  mjv_defaultPerturb(&r.pert);
  mjv_defaultCamera(&r.cam);
  r.cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) r.cam.lookat[i] = c.lookat[i];
  r.cam.distance = c.distance_m;
  r.cam.azimuth = c.azimuth_deg;
  r.cam.elevation = c.elevation_deg;
  mjr_defaultContext(&r.con);
  // Text about the same share of the frame at every size.
  mjr_makeContext(r.m, &r.con, height >= 1000 ? mjFONTSCALE_200 : height >= 640 ? mjFONTSCALE_150 : mjFONTSCALE_100);
  r.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
  if (r.con.currentBuffer != mjFB_OFFSCREEN) throw RenderError("MuJoCo: the offscreen framebuffer is not available");
  const std::string w = take_mujoco_warnings();
  if (!w.empty()) throw RenderError("MuJoCo warned while making the render context: " + w);
}

Renderer::~Renderer() = default;

int Renderer::nq() const { return impl_->m->nq; }

size_t Renderer::state_size() const {
  const mjModel* m = impl_->m;
  return static_cast<size_t>(1 + m->nq + m->nv + m->na);
}

void Renderer::render(const Frame& f, std::vector<unsigned char>& rgb) {
  Impl& r = *impl_;
  r.make_current();
  for (size_t i = 0; i < f.qpos.size() && static_cast<int>(i) < r.m->nq; ++i) r.d->qpos[i] = f.qpos[i];
  mj_forward(r.m, r.d);
  mjv_updateScene(r.m, r.d, &r.opt, nullptr, &r.cam, mjCAT_ALL, &r.scn);
  static const float goal_rgba[4] = {0.15f, 0.85f, 0.3f, 0.28f}, pred_rgba[4] = {0.25f, 0.45f, 1.0f, 0.22f};
  if (f.goal_rad) r.add_ghost(*f.goal_rad, goal_rgba);
  if (f.predicted_rad) r.add_ghost(*f.predicted_rad, pred_rgba);
  const mjrRect viewport{0, 0, w_, h_};
  mjr_render(viewport, &r.scn, &r.con);
  if (!f.overlay_labels.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, f.overlay_labels.c_str(), f.overlay_values.c_str(), &r.con);
  if (!f.legend.empty()) mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, f.legend.c_str(), nullptr, &r.con);
  rgb.resize(static_cast<size_t>(w_) * h_ * 3);
  mjr_readPixels(rgb.data(), nullptr, viewport, &r.con);
  // OpenGL rows come bottom-up; images go top-down.
  const size_t row = static_cast<size_t>(w_) * 3;
  std::vector<unsigned char> tmp(row);
  for (int y = 0; y < h_ / 2; ++y) {
    unsigned char* a = rgb.data() + y * row;
    unsigned char* b = rgb.data() + (h_ - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
  const std::string w = take_mujoco_warnings();
  if (!w.empty()) throw RenderError("MuJoCo warned while rendering: " + w);
}

}  // namespace knuckle
