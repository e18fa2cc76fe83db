#include "knuckle/model/hold_model.h"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "knuckle/model/equilibrium.h"
#include "knuckle/scenario/geometry.h"

namespace knuckle {
namespace {

constexpr double kKappaNormal = kContactStiffnessNPerMm;
constexpr double kKappaSurface = kContactStiffnessNPerMm;  // a stuck contact's spring along the surface
constexpr double kMaxJointStepRad = 0.5 * M_PI / 180;
constexpr double kMaxObjectStepMm = 0.25;
constexpr double kMaxRollStepRad = 1.0 * M_PI / 180;
constexpr int kMaxNewtonSteps = 400;
// At rest: every joint's torque within this (N·mm), the object's force within this / 10 mm (N).
constexpr double kRestTol = 1e-6;
constexpr double kLeverMm = 10;
constexpr int kMaxHeldTried = 4;  // a stall's sliding contacts held stuck: every subset, for at most this many
constexpr double kSqueezeStepN = 5;    // the squeeze with friction's tension steps, at most
constexpr double kLoadStep = 0.1;  // the load's steps (× the weight) before the capacity is bisected

// Finger k's frame in the gripper's plane: world = base + (side · x, z).
struct Side {
  double s = 1;
  Eigen::Vector2d base;
  Eigen::Vector2d world(const Eigen::Vector2d& p) const { return base + Eigen::Vector2d(s * p[0], p[1]); }
  Eigen::Vector2d direction(const Eigen::Vector2d& v) const { return Eigen::Vector2d(s * v[0], v[1]); }
  Eigen::Vector2d own(const Eigen::Vector2d& w) const { return Eigen::Vector2d(s * (w[0] - base[0]), w[1] - base[1]); }
};

Eigen::Vector2d perp(const Eigen::Vector2d& v) { return Eigen::Vector2d(-v[1], v[0]); }  // turned +90° in (x, z)
Eigen::Vector2d rotated(const Eigen::Vector2d& v, double a) {
  return Eigen::Vector2d(std::cos(a) * v[0] - std::sin(a) * v[1], std::sin(a) * v[0] + std::cos(a) * v[1]);
}

// A touching contact's surface spring: the material points that met (on the link in its own frame,
// u along it and v across; on the object from its centre at no roll), the surface's tangent (world,
// fixed during a load step) and the spring's rest offset along it.
struct Stick {
  int finger = 0, link = 0;
  double u = 0, v = 0;
  Eigen::Vector2d w = Eigen::Vector2d::Zero();
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();
  double anchor = 0;
  bool held = false;  // stuck whatever its cone says (a stall's fallback: HoldSolver::solve_step)
};

enum class Rest { at_rest, dropped, stalled };

class HoldSolver {
 public:
  HoldSolver(const FingerParams& f, const GripperParams& g, const std::array<Joints, 2>& k, const std::array<double, 2>& t,
             double weight_n, const Joints& link_weight_n, double max_slip_mm)
      : f_(f), geo_(f), g_(g), k_(k), t_(t), weight_(weight_n), max_slip_(max_slip_mm), n_(f.knuckles()),
        round_(g.object != "box"), m_(2 * n_ + 2 + (round_ ? 1 : 0)) {
    // The rest's tolerance, no finer than the joints' torque can be computed: K (θ − θ0) rounds
    // to about 1e-16 K.
    for (const Joints& kk : k) rest_tol_ = std::max(rest_tol_, 1e-15 * kk.maxCoeff());
    f_.statics = StaticTerms{};
    f_.statics.link_weight_n = link_weight_n;
    for (int k2 = 0; k2 < 2; ++k2) {
      side_[k2].s = k2 == 1 ? 1.0 : -1.0;
      side_[k2].base = Eigen::Vector2d(side_[k2].s * 0.5 * g.gap_mm, 0);
    }
  }

  int size() const { return m_; }
  int cx() const { return 2 * n_; }
  int cz() const { return 2 * n_ + 1; }

  // The residual (generalised force left over: N·mm on joints and roll, N on the object's place)
  // at q under `load` × the weight; its Jacobian if asked. With `pinned` the object stays put and
  // the contacts are frictionless (the squeeze on the table).
  void evaluate(const Eigen::VectorXd& q, double load, bool pinned, Eigen::VectorXd& r, Eigen::MatrixXd* jac,
                std::vector<HoldContact>* contacts = nullptr, std::vector<Stick>* touching = nullptr) const {
    r.setZero(m_);
    if (jac) jac->setZero(m_, m_);
    const Eigen::Vector2d c(q[cx()], q[cz()]);
    const double roll = round_ ? q[m_ - 1] : 0.0;
    for (int k = 0; k < 2; ++k) {
      const Joints th = q.segment(k * n_, n_);
      const Joints gt = gravity_torque_nmm(f_, th);
      r.segment(k * n_, n_) += k_[k].cwiseProduct(th - f_.neutral_rad) - t_[k] * f_.moment_arm_mm - gt;
      if (jac) {
        for (int j = 0; j < n_; ++j) (*jac)(k * n_ + j, k * n_ + j) += k_[k][j];
        if (f_.statics.link_weight_n.size() > 0)
          for (int j = 0; j < n_; ++j) {  // −∂G/∂θ by central differences (G is a few cosines)
            Joints a = th, b = th;
            a[j] += 1e-6, b[j] -= 1e-6;
            jac->block(k * n_, k * n_ + j, n_, 1) -= (gravity_torque_nmm(f_, a) - gravity_torque_nmm(f_, b)) / 2e-6;
          }
      }
      PlanarObject obj = object_for_finger(g_, k);
      obj.centre_mm = side_[k].own(c);
      const LinkChain ch = link_chain(th, geo_);
      for (int i = 0; i < n_; ++i) {
        Eigen::Vector2d pt, nrm;
        Joints gd;
        const double d = link_gap_mm(th, geo_, obj, i, &pt, &nrm, &gd);
        if (d >= 0) continue;
        const double fn = -kKappaNormal * d;
        Eigen::VectorXd grad_d = Eigen::VectorXd::Zero(m_);
        grad_d.segment(k * n_, n_) = gd;
        const Eigen::Vector2d nw = side_[k].direction(nrm);
        grad_d[cx()] = nw[0];
        if (!pinned) grad_d[cz()] = nw[1];
        r -= fn * grad_d;
        if (jac) *jac += kKappaNormal * grad_d * grad_d.transpose();
        HoldContact hc{k, i, fn, 0, false};
        const Stick* st = pinned && !table_friction_ ? nullptr : find(k, i);
        if (st) {
          const Eigen::Vector2d xl_own = ch.joint[i] + st->u * ch.dir[i] + st->v * perp(ch.dir[i]);
          const Eigen::Vector2d xl = side_[k].world(xl_own);
          const Eigen::Vector2d rw = rotated(st->w, roll);
          const Eigen::Vector2d xo = c + rw;
          const double s = st->tangent.dot(xo - xl);
          Eigen::VectorXd grad_s = Eigen::VectorXd::Zero(m_);
          for (int j = 0; j <= i; ++j) {
            const Eigen::Vector2d arm = xl_own - ch.joint[j];
            grad_s[k * n_ + j] = -st->tangent.dot(side_[k].direction(Eigen::Vector2d(arm[1], -arm[0])));
          }
          grad_s[cx()] = st->tangent[0], grad_s[cz()] = st->tangent[1];
          if (round_) grad_s[m_ - 1] = st->tangent.dot(perp(rw));
          const double trial = -kKappaSurface * (s - st->anchor), cap = g_.friction * fn;
          double ft = trial;
          if (st->held || std::fabs(trial) <= cap) {
            if (jac) *jac += kKappaSurface * grad_s * grad_s.transpose();
          } else {
            const double sg = trial > 0 ? 1.0 : -1.0;
            ft = sg * cap;
            hc.sliding = true;
            if (jac) *jac += sg * g_.friction * kKappaNormal * grad_s * grad_d.transpose();
          }
          r -= ft * grad_s;
          hc.friction_n = ft;
        }
        if (contacts) contacts->push_back(hc);
        if (touching) {
          // A spring made here: the material points at the contact, its force kept.
          Stick ns;
          ns.finger = k, ns.link = i;
          const Eigen::Vector2d rel = pt - ch.joint[i];
          ns.u = rel.dot(ch.dir[i]), ns.v = rel.dot(perp(ch.dir[i]));
          ns.w = rotated(side_[k].world(pt) - c, -roll);
          ns.tangent = perp(nw);
          ns.anchor = hc.friction_n / kKappaSurface;  // s is 0 where the two points meet: −κ (0 − a) = F
          touching->push_back(ns);
        }
      }
    }
    if (!pinned) r[cz()] += load * weight_;
    if (jac) {
      for (int a = 2 * n_; a < m_; ++a) (*jac)(a, a) += 1e-6;
      if (pinned)
        for (int a = cz(); a < m_; ++a) jac->row(a).setZero(), jac->col(a).setZero(), (*jac)(a, a) = 1;
    }
    if (pinned)
      for (int a = cz(); a < m_; ++a) r[a] = 0;
  }

  double merit(const Eigen::VectorXd& r) const {
    double e = 0;
    for (int a = 0; a < m_; ++a) e = std::max(e, std::fabs(r[a]) * (a == cx() || a == cz() ? kLeverMm : 1.0));
    return e;
  }

  // Damped Newton from q to rest under `load`. The object counts as dropped once it has sunk more
  // than the slip limit below `z0`, or been pushed sideways out from between the fingers.
  Rest solve(Eigen::VectorXd& q, double load, bool pinned, double x0, double z0) const {
    Eigen::VectorXd r, rt;
    Eigen::MatrixXd jac;
    bool exact = false;  // the Jacobian by differences, after a step that did not lower the residual
    for (int it = 0; it < kMaxNewtonSteps; ++it) {
      evaluate(q, load, pinned, r, &jac);
      const double m0 = merit(r);
      if (m0 < rest_tol_) return Rest::at_rest;
      if (exact) difference_jacobian(q, load, pinned, jac);
      Eigen::VectorXd dq = -jac.partialPivLu().solve(r);
      if (!dq.allFinite()) return Rest::stalled;
      double scale = 1;
      for (int a = 0; a < m_; ++a) {
        const double cap = a < 2 * n_ ? kMaxJointStepRad : a < m_ - (round_ ? 1 : 0) ? kMaxObjectStepMm : kMaxRollStepRad;
        if (std::fabs(dq[a]) * scale > cap) scale = cap / std::fabs(dq[a]);
      }
      dq *= scale;
      // Halve the step until the residual falls; a falling object's residual does not (its weight
      // is unopposed), so after six halvings the last is taken anyway, and the next step's
      // Jacobian is taken by differences.
      double a = 1;
      bool fell = false;
      for (int h = 0; h < 6; ++h, a *= 0.5) {
        evaluate(q + a * dq, load, pinned, rt, nullptr);
        if ((fell = merit(rt) < m0)) break;
      }
      exact = !fell;
      q += a * dq;
      if ((!pinned && z0 - q[cz()] > max_slip_) || std::fabs(q[cx()] - x0) > 0.5 * g_.gap_mm) return Rest::dropped;
    }
    return Rest::stalled;
  }

  // One load step from q. Where Newton stalls with contacts sliding (its steps chatter across a
  // cone's edge, or two sliding contacts leave a round object's roll without stiffness: their
  // friction does not change as it turns), the step's rest, if it has one, has some of them stuck,
  // such as the object rolling on one contact and sliding on the other. So the sliding contacts are
  // held stuck, fewer first and among as many the most pressed first, each solved from the step's
  // start; a rest counts only if every contact held stuck is inside its cone there, so that it is a
  // rest of the same problem. (Friction's rest need not be unique: this takes the first found, the
  // one with the fewest contacts held.)
  Rest solve_step(Eigen::VectorXd& q, double load, double x0, double z0) {
    const Eigen::VectorXd start = q;
    const Rest first = solve(q, load, false, x0, z0);
    if (first != Rest::stalled) return first;
    std::vector<HoldContact> at_stall;
    Eigen::VectorXd r;
    evaluate(q, load, false, r, nullptr, &at_stall);
    std::vector<std::pair<double, size_t>> sliding;  // (normal force, index in sticks_), most pressed first
    for (const HoldContact& c : at_stall)
      if (const Stick* st = c.sliding ? find(c.finger, c.link) : nullptr) sliding.push_back({c.normal_n, st - sticks_.data()});
    std::sort(sliding.begin(), sliding.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    const int ns = int(sliding.size());
    if (ns == 0 || ns > kMaxHeldTried) return Rest::stalled;
    std::vector<int> masks;  // bit b: the b-th most pressed sliding contact held
    for (int mask = 1; mask < (1 << ns); ++mask) masks.push_back(mask);
    std::stable_sort(masks.begin(), masks.end(), [](int a, int b) {
      return std::popcount(unsigned(a)) < std::popcount(unsigned(b));
    });
    for (int mask : masks) {
      for (int b = 0; b < ns; ++b) sticks_[sliding[b].second].held = (mask >> b) & 1;
      Eigen::VectorXd trial = start;
      bool inside = solve(trial, load, false, x0, z0) == Rest::at_rest;
      if (inside) {
        std::vector<HoldContact> cs;
        evaluate(trial, load, false, r, nullptr, &cs);
        for (const HoldContact& c : cs)
          if (const Stick* st = find(c.finger, c.link); st && st->held)
            inside &= std::fabs(c.friction_n) <= g_.friction * c.normal_n * (1 + 1e-9);
      }
      for (Stick& st : sticks_) st.held = false;
      if (inside) {
        q = trial;
        return Rest::at_rest;
      }
    }
    return Rest::stalled;
  }

  // The squeeze on the table with friction: both fingers close on the object from the neutral pose
  // as their tensions rise from zero to `t` in steps of at most kSqueezeStepN. A contact's surface
  // spring is made at the end of the step in which it first touches (within that step it slides
  // freely) and remade after every step, sticking, or sliding where its cone binds, as the plant's
  // links stick where they meet the object. As in the frictionless squeeze the table holds the
  // object's height and roll, its place along the table free; q ends at the rest under `t`.
  Rest squeeze_with_friction(Eigen::VectorXd& q, const std::array<double, 2>& t) {
    for (int k = 0; k < 2; ++k) q.segment(k * n_, n_) = f_.neutral_rad;
    sticks_.clear();
    table_friction_ = true;
    const int steps = std::max(1, int(std::ceil(std::max(t[0], t[1]) / kSqueezeStepN - 1e-9)));
    Rest rest = Rest::at_rest;
    for (int i = 1; i <= steps && rest == Rest::at_rest; ++i) {
      t_ = {t[0] * i / steps, t[1] * i / steps};
      rest = solve(q, 0, true, q[cx()], q[cz()]);
      if (rest == Rest::at_rest) restick(q, 0);
    }
    table_friction_ = false;
    t_ = t;
    return rest;
  }

  // The residual's Jacobian by central differences: the analytic one leaves out the contacts'
  // curvature (the gap's and the surface's second derivatives), which near a rest can stall Newton.
  // In the squeeze's walk its steps are 100 times smaller, so as not to cross a contact just
  // formed and barely pressed in, where the differences would see half a spring; in the lift the
  // contacts are pressed in further and the larger steps are kept.
  void difference_jacobian(const Eigen::VectorXd& q, double load, bool pinned, Eigen::MatrixXd& jac) const {
    Eigen::VectorXd rp, rm;
    for (int a = 0; a < m_; ++a) {
      if (pinned && a >= cz()) continue;
      const double h = (a < 2 * n_ || (a == m_ - 1 && round_) ? 1e-7 : 1e-6) * (table_friction_ ? 1e-2 : 1.0);
      Eigen::VectorXd qp = q, qm = q;
      qp[a] += h, qm[a] -= h;
      evaluate(qp, load, pinned, rp, nullptr);
      evaluate(qm, load, pinned, rm, nullptr);
      jac.col(a) = (rp - rm) / (2 * h);
    }
    for (int a = 2 * n_; a < m_; ++a) jac(a, a) += 1e-6;
  }

  const Stick* find(int k, int i) const {
    for (const Stick& s : sticks_)
      if (s.finger == k && s.link == i) return &s;
    return nullptr;
  }

  // The touching contacts' springs remade at where they touch now, each keeping its force.
  void restick(const Eigen::VectorXd& q, double load) {
    Eigen::VectorXd r;
    std::vector<Stick> now;
    evaluate(q, load, false, r, nullptr, nullptr, &now);
    sticks_ = now;
  }

  std::vector<Stick> sticks_;

 private:
  bool table_friction_ = false;  // on the table, the contacts' springs act too (the squeeze with friction)
  FingerParams f_;
  const FingerGeometry geo_;
  const GripperParams g_;
  const std::array<Joints, 2> k_;
  std::array<double, 2> t_;
  const double weight_, max_slip_;
  const int n_;
  const bool round_;
  const int m_;
  std::array<Side, 2> side_;
  double rest_tol_ = kRestTol;
};

// The hold model from one squeeze on the table: with friction (the squeeze walked up the tension)
// or the contact model's frictionless rest (`frictionless_q`). `stalled_early`: the lift carried
// nothing above zero and its last failure was a stall, a failure of the solve rather than a verdict.
HoldPrediction lift(HoldSolver& hs, const FingerParams& f, const std::array<double, 2>& t_n,
                    const Eigen::VectorXd& frictionless_q, bool with_friction, double max_slip_mm, double max_load,
                    bool* stalled_early) {
  const int n = f.knuckles();
  HoldPrediction out;
  Eigen::VectorXd q = frictionless_q;
  for (int fi = 0; fi < 2; ++fi) out.theta_rad[fi] = q.segment(fi * n, n);
  // On the table: the squeeze with the links' weight, the object free to be pushed along the table
  // but not into it; with friction walked up the tension, else from the frictionless rest (and so
  // too where the walk finds no rest).
  Rest on_table = with_friction ? hs.squeeze_with_friction(q, t_n) : Rest::stalled;
  out.squeeze_with_friction = on_table != Rest::stalled;
  if (on_table == Rest::stalled) {
    q = frictionless_q;
    hs.sticks_.clear();
    on_table = hs.solve(q, 0, true, q[hs.cx()], q[hs.cz()]);
  }
  const double x0 = q[hs.cx()], z0 = q[hs.cz()];
  for (int fi = 0; fi < 2; ++fi) out.squeeze_theta_rad[fi] = q.segment(fi * n, n);
  hs.restick(q, 0);
  std::array<bool, 2> touches{false, false};
  for (const Stick& s : hs.sticks_) touches[s.finger] = true;
  auto record = [&](const Eigen::VectorXd& at, double load) {
    Eigen::VectorXd r;
    out.contacts.clear();
    hs.evaluate(at, load, false, r, nullptr, &out.contacts);
    for (int fi = 0; fi < 2; ++fi) out.theta_rad[fi] = at.segment(fi * n, n);
    out.slip_mm = std::max(0.0, z0 - at[hs.cz()]);
  };
  record(q, 0);
  if (on_table == Rest::dropped) {
    out.reason = "the squeeze pushes the object out from between the fingers";
    return out;
  }
  if (!touches[0] || !touches[1]) {
    out.reason = !touches[0] && !touches[1] ? "neither finger touches the object"
                 : touches[0]                ? "only the left finger touches the object"
                                             : "only the right finger touches the object";
    return out;
  }
  // The load up in steps; where a step is not carried, bisect between it and the last carried.
  double carried = 0, failed = -1;
  Eigen::VectorXd last = q;
  std::vector<Stick> last_sticks = hs.sticks_;
  Rest why = Rest::at_rest;
  double load = 0;
  while (true) {
    // The steps as whole multiples of kLoadStep, so that ten of them are the weight itself and not
    // 0.999…, which held() would not count.
    const double next = failed < 0 ? std::min(max_load, std::round(carried / kLoadStep + 1) * kLoadStep)
                                   : 0.5 * (carried + failed);
    // The weight itself is always one of the steps, so the slip reported is its own.
    load = (failed < 0 && carried < 1 && next > 1) ? 1.0 : next;
    Eigen::VectorXd trial = last;
    hs.sticks_ = last_sticks;
    const Rest rest = hs.solve_step(trial, load, x0, z0);
    if (rest == Rest::at_rest) {
      carried = load;
      last = trial;
      hs.restick(trial, load);
      last_sticks = hs.sticks_;
      // (Loads above 1 come only after 1 itself was carried: the weight's own rest is the one kept.)
      if (load <= 1) record(trial, load);
      if (failed < 0 && carried >= max_load - 1e-12) break;
    } else {
      failed = load;
      why = rest;
    }
    if (failed >= 0 && failed - carried <= kCapacityResolution) break;
  }
  out.capacity = carried;
  *stalled_early = why == Rest::stalled && carried == 0;
  if (carried < max_load - 1e-12) {
    char b[200];
    if (why == Rest::dropped)
      std::snprintf(b, sizeof b, "at %.2f x its weight the object slides out of the grasp (more than %.0f mm)",
                    failed, max_slip_mm);
    else
      std::snprintf(b, sizeof b, "at %.2f x its weight the grasp finds no rest", failed);
    out.reason = b;
  }
  return out;
}

}  // namespace

HoldPrediction predict_hold(const FingerParams& f, const GripperParams& g, const std::array<Joints, 2>& k,
                            const std::array<double, 2>& t_n, double weight_n, const Joints& link_weight_n,
                            double max_slip_mm, double max_load, const std::array<ContactEquilibrium, 2>* squeeze) {
  const int n = f.knuckles();
  HoldSolver hs(f, g, k, t_n, weight_n, link_weight_n, max_slip_mm);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(hs.size());
  for (int fi = 0; fi < 2; ++fi)
    q.segment(fi * n, n) =
        squeeze ? (*squeeze)[fi].theta_rad
                : contact_equilibrium(f, k[fi], t_n[fi], FingerGeometry(f), object_for_finger(g, fi)).theta_rad;
  q[hs.cx()] = g.object_offset_mm;
  q[hs.cz()] = -g.object_depth_mm;
  // With friction the squeeze is the one walked up the tension, as the plant's links stick where
  // they touch. Where its lift carries nothing and stalls, the frictionless squeeze is lifted
  // instead: that is the solve failing, not a verdict. (If the walk itself stalled, that lift was
  // already the frictionless one.)
  bool stalled_early = false;
  if (g.friction > 0) {
    HoldPrediction with = lift(hs, f, t_n, q, true, max_slip_mm, max_load, &stalled_early);
    if (!stalled_early || !with.squeeze_with_friction) return with;
  }
  return lift(hs, f, t_n, q, false, max_slip_mm, max_load, &stalled_early);
}

}  // namespace knuckle
