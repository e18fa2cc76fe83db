// The MCTS knows nothing about fingers: here it plans on a toy grid whose optimum Dijkstra gives.
#include <gtest/gtest.h>

#include <queue>

#include "knuckle/mcts/mcts.h"

using namespace knuckle;

namespace {

// An 8×8 grid from (0,0) to (7,7); entering a cell costs its weight. A wall of expensive cells
// lies across the straight line the default policy takes, so the default policy alone is poor
// and the search has to find the way round.
struct Grid {
  struct State {
    int x = 0, y = 0;
  };
  static constexpr int kNumActions = 4;  // +x, −x, +y, −y
  static constexpr int kMaxActions = kNumActions;
  int num_actions() const { return kNumActions; }
  static constexpr int N = 8;
  double w[N][N];

  Grid() {
    for (int x = 0; x < N; ++x)
      for (int y = 0; y < N; ++y) w[x][y] = 1.0 + ((x * 7 + y * 3) % 5) * 0.1;
    for (int y = 0; y < 6; ++y) w[4][y] = 30.0;  // the wall, open at y = 6, 7
  }
  static State moved(const State& s, int a) {
    State n = s;
    if (a == 0) ++n.x;
    if (a == 1) --n.x;
    if (a == 2) ++n.y;
    if (a == 3) --n.y;
    return n;
  }
  bool available(const State& s, int a) const {
    const State n = moved(s, a);
    return n.x >= 0 && n.y >= 0 && n.x < N && n.y < N;
  }
  State step(const State& s, int a, Rng&, double& cost) const { return step_mean(s, a, cost); }
  State step_mean(const State& s, int a, double& cost) const {
    const State n = moved(s, a);
    cost = w[n.x][n.y];
    return n;
  }
  bool is_goal(const State& s) const { return s.x == N - 1 && s.y == N - 1; }
  double goal_probability(const State& s) const { return is_goal(s) ? 1.0 : 0.0; }
  uint64_t key(const State& s) const { return static_cast<uint64_t>(s.x * N + s.y); }
  uint64_t successor_key(const State& s, int a) const { return key(moved(s, a)); }
  int greedy_action(const State& s) const { return s.x < N - 1 ? 0 : 2; }  // straight: x, then y
  double terminal_penalty(const State& s) const { return 10.0 * ((N - 1 - s.x) + (N - 1 - s.y)); }

  double dijkstra() const {
    std::vector<double> d(N * N, 1e18);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[0] = 0;
    q.push({0, 0});
    while (!q.empty()) {
      auto [c, k] = q.top();
      q.pop();
      if (c > d[k]) continue;
      const State s{k / N, k % N};
      for (int a = 0; a < 4; ++a) {
        if (!available(s, a)) continue;
        double sc;
        const State n = step_mean(s, a, sc);
        const int nk = static_cast<int>(key(n));
        if (c + sc < d[nk]) d[nk] = c + sc, q.push({c + sc, nk});
      }
    }
    return d[N * N - 1];
  }
};

// Receding horizon on the toy: plan, take the best action, repeat.
double run(const Grid& g, MctsSettings m, uint64_t seed, int* steps) {
  Mcts<Grid> mcts(g, m, seed);
  Rng world(seed + 100);
  Grid::State s;
  double total = 0;
  for (*steps = 0; !g.is_goal(s) && *steps < 200; ++*steps) {
    const SearchStats st = mcts.search(s);
    if (st.action < 0) break;
    double c;
    s = g.step(s, st.action, world, c);
    total += c;
  }
  return g.is_goal(s) ? total : 1e18;
}

}  // namespace

TEST(MctsToy, FindsTheDijkstraOptimumAroundTheWall) {
  const Grid g;
  const double opt = g.dijkstra();
  double straight = 0, c;
  Grid::State s;
  Rng r(0);
  while (!g.is_goal(s)) s = g.step(s, g.greedy_action(s), r, c), straight += c;
  ASSERT_GT(straight, opt + 20) << "the toy must punish the default policy";

  for (const RolloutPolicy rp : {RolloutPolicy::greedy, RolloutPolicy::random, RolloutPolicy::epsilon_greedy}) {
    MctsSettings m;
    // Random rollouts give a poor first estimate of the detour (~70 against 16); the exploration
    // constant must match that spread or UCT starves the detour's subtree.
    m.iterations = rp == RolloutPolicy::greedy ? 300 : 2000;
    m.exploration = rp == RolloutPolicy::greedy ? 2.0 : 20.0;
    m.rollout = rp;
    m.epsilon = 0.3;
    m.rollout_depth = 40;
    int steps = 0;
    const double cost = run(g, m, 5, &steps);
    EXPECT_NEAR(cost, opt, 1e-9) << "rollout " << static_cast<int>(rp);
  }
}

TEST(MctsToy, AClosedKeyIsNeverTheChosenSuccessor) {
  // The caller closes keys its real run must not return to (the finger: zero-tension points it
  // stood on); the choice moves to the best open action, and with every successor closed there
  // is none.
  const Grid g;
  MctsSettings m;
  m.iterations = 300;
  const Grid::State from{3, 3};
  const int best = Mcts<Grid>(g, m, 2).search(from).action;
  ASSERT_GE(best, 0);
  Mcts<Grid> closed_one(g, m, 2);
  closed_one.set_closed({g.successor_key(from, best)});
  const int other = closed_one.search(from).action;
  EXPECT_GE(other, 0);
  EXPECT_NE(other, best);
  std::vector<uint64_t> all;
  for (int a = 0; a < Grid::kNumActions; ++a) all.push_back(g.successor_key(from, a));
  Mcts<Grid> closed_all(g, m, 2);
  closed_all.set_closed(all);
  EXPECT_EQ(closed_all.search(from).action, -1);
}

TEST(MctsToy, MinBackupRootValueIsTheOptimumOnceTheTreeCoversTheGrid) {
  // Even from random rollouts, the Bellman backup's estimate of the root's cost to go is the
  // exact optimum once the tree covers the grid.
  const Grid g;
  MctsSettings m;
  m.iterations = 3000;
  m.rollout = RolloutPolicy::random;
  m.rollout_depth = 40;
  Mcts<Grid> mcts(g, m, 1);
  const SearchStats st = mcts.search(Grid::State{});
  EXPECT_NEAR(st.root_value, g.dijkstra(), 1e-9);
  EXPECT_GT(st.max_depth, 5);
  EXPECT_LE(st.nodes, static_cast<size_t>(Grid::N * Grid::N));  // transpositions: one node per cell
}

TEST(MctsToy, SameSeedSameTreeDifferentSeedsDifferentExploration) {
  const Grid g;
  MctsSettings m;
  m.iterations = 20;  // few enough that values still come from the (random) rollouts
  m.rollout = RolloutPolicy::random;
  m.rollout_depth = 40;
  Mcts<Grid> a(g, m, 9), b(g, m, 9), c(g, m, 10);
  const SearchStats sa = a.search(Grid::State{}), sb = b.search(Grid::State{}), sc = c.search(Grid::State{});
  EXPECT_EQ(sa.action, sb.action);
  EXPECT_EQ(sa.root_value, sb.root_value);
  EXPECT_EQ(sa.nodes, sb.nodes);
  EXPECT_NE(sa.root_value, sc.root_value);  // random rollouts differ with the seed
}

namespace {
// A chain 0 → 1 → 2 → 3 where only 3 can pass the goal test, with probability p on each arrival;
// the default policy walks right, and at 3 (its test failed) steps back to 2 to try again.
struct Chain {
  struct State {
    int i = 0;
  };
  static constexpr int kNumActions = 2;  // right, left
  static constexpr int kMaxActions = kNumActions;
  int num_actions() const { return kNumActions; }
  double p = 0.05, c_right = 2.0, c_left = 0.5;
  bool available(const State& s, int a) const { return a == 0 ? s.i < 3 : s.i > 0; }
  State step(const State& s, int a, Rng&, double& cost) const { return step_mean(s, a, cost); }
  State step_mean(const State& s, int a, double& cost) const {
    cost = a == 0 ? c_right : c_left;
    return State{s.i + (a == 0 ? 1 : -1)};
  }
  bool is_goal(const State&) const { return false; }
  double goal_probability(const State& s) const { return s.i == 3 ? p : 0.0; }
  uint64_t key(const State& s) const { return static_cast<uint64_t>(s.i); }
  uint64_t successor_key(const State& s, int a) const { return static_cast<uint64_t>(s.i + (a == 0 ? 1 : -1)); }
  int greedy_action(const State& s) const { return s.i < 3 ? 0 : 1; }
  double terminal_penalty(const State&) const { return 0.0; }
};
}  // namespace

TEST(MctsToy, ADeterministicRolloutThatCyclesIsChargedTheWholeSeries) {
  // From 1 the default policy pays c_right to 2, then goes round 2 → 3 → 2 until the test at 3
  // passes: V(2) = (c_right + (1 − p) c_left) / p, so V(1) = c_right + V(2). A rollout cut at its
  // depth (with no terminal penalty) would charge 20 steps of it; the cycle's geometric series is
  // the exact value at any depth that reaches the cycle.
  const Chain chain;
  const double v2 = (chain.c_right + (1 - chain.p) * chain.c_left) / chain.p;
  for (const int depth : {6, 20, 250}) {
    MctsSettings m;
    m.iterations = 1;
    m.rollout_depth = depth;
    Mcts<Chain> mcts(chain, m, 1);
    mcts.search(Chain::State{0});  // one iteration: expands 0 → 1 and values 1 by a rollout
    const auto* n1 = mcts.find(1);
    ASSERT_NE(n1, nullptr);
    EXPECT_NEAR(n1->value, chain.c_right + v2, 1e-9) << depth;
  }
  // A random rollout is no deterministic cycle (its returns are chance): the depth still decides,
  // so no value above 20 steps' worst cost (the series would be charged on a return through 3).
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    MctsSettings random;
    random.iterations = 1;
    random.rollout_depth = 20;
    random.rollout = RolloutPolicy::random;
    Mcts<Chain> mcts(chain, random, seed);
    mcts.search(Chain::State{0});
    EXPECT_LE(mcts.find(1)->value, 20 * chain.c_right) << seed;
  }
}
