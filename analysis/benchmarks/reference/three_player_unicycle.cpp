// The 3-player unicycle game of the social navigation task (DESIGN.md, "Social navigation"),
// built from the ILQGames C++ library's own classes, as the speed reference of our JAX solver.
//
// Built against the trust-region version of the library (HJReachability/ilqgames at commit
// 9610e05, January 2020; the line search was later replaced by an Armijo search on a merit
// function, with which this game does not converge). Everything below is the library's own code:
// dynamics (three SinglePlayerUnicycle4D concatenated, RK4 with 2 substeps of 0.05 s per 0.1 s
// step), costs, linearisation, quadraticisation, the coupled-Riccati LQ solve (SolveLQGame), the
// rollout and the line search (GameSolver::ModifyLQStrategies).
// Costs per player, every term 0.5 * w * deviation^2: own controls (w 10), speed toward 0 (30),
// speed below -0.05 or above 2 (50, SemiquadraticCost), distance to each other agent below 1.2 m
// (50, ProximityCost), x and y toward the goal at t >= 10 - 0.15 s (300, FinalTimeCost), with
// 5 * I added to the state and own-control Hessians (PlayerCost's regularisation).
// Solver parameters: first step 0.75, then halving (10 halvings at most), a trust region of 2 on
// max |x_new - x_ref|, converged when a step moved no state entry by 0.1, at most 100 iterations.
//
// Usage: three_player_unicycle STATES_FILE [NOMINAL_REPEATS]
//   STATES_FILE: a first line with the number of games B, then B lines of 12 numbers, the joint
//   initial state in our order (per agent px, py, v, psi). Solves the nominal game
//   NOMINAL_REPEATS times (default 0), then every game of the file once, and prints one JSON
//   object with the timings (seconds) and statistics.

#include <ilqgames/cost/final_time_cost.h>
#include <ilqgames/cost/player_cost.h>
#include <ilqgames/cost/proximity_cost.h>
#include <ilqgames/cost/quadratic_cost.h>
#include <ilqgames/cost/semiquadratic_cost.h>
#include <ilqgames/dynamics/concatenated_dynamical_system.h>
#include <ilqgames/dynamics/single_player_unicycle_4d.h>
#include <ilqgames/solver/ilq_solver.h>
#include <ilqgames/solver/solver_params.h>
#include <ilqgames/utils/operating_point.h>
#include <ilqgames/utils/strategy.h>
#include <ilqgames/utils/types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

namespace {

using namespace ilqgames;
using P = SinglePlayerUnicycle4D;

constexpr int kAgents = 3;
constexpr float kTimeStep = 0.1;
constexpr float kTimeHorizon = 10.0;
constexpr size_t kNumTimeSteps = 100;
constexpr float kControlWeight = 10.0;
constexpr float kSpeedWeight = 30.0;
constexpr float kSpeedBoundWeight = 50.0;
constexpr float kMinSpeed = -0.05;
constexpr float kMaxSpeed = 2.0;
constexpr float kProximityWeight = 50.0;
constexpr float kProximity = 1.2;
constexpr float kGoalWeight = 300.0;
constexpr float kGoalWindow = 0.15;
constexpr float kRegularization = 5.0;
constexpr int kMaxIterations = 100;

const float kGoals[kAgents][2] = {{3.0, 0.0}, {-0.1, -3.0}, {0.1, 3.0}};
// Our state order per agent: px, py, v, psi.
const float kNominal[kAgents * 4] = {-3.0, 0.0, 0.05, 0.0,  -0.1, 3.0, 0.1, -M_PI_2,
                                     0.1,  -3.0, 0.1, M_PI_2};

Dimension Idx(int agent, Dimension dim) { return agent * P::kNumXDims + dim; }

std::vector<PlayerCost> MakeCosts() {
  std::vector<PlayerCost> costs(kAgents, PlayerCost(kRegularization, kRegularization));
  for (int i = 0; i < kAgents; i++) {
    auto& cost = costs[i];
    cost.AddControlCost(i, std::make_shared<QuadraticCost>(kControlWeight, -1, 0.0));
    const Dimension v = Idx(i, P::kVIdx);
    cost.AddStateCost(std::make_shared<QuadraticCost>(kSpeedWeight, v, 0.0));
    cost.AddStateCost(
        std::make_shared<SemiquadraticCost>(kSpeedBoundWeight, v, kMinSpeed, false));
    cost.AddStateCost(
        std::make_shared<SemiquadraticCost>(kSpeedBoundWeight, v, kMaxSpeed, true));
    for (int j = 0; j < kAgents; j++) {
      if (j == i) continue;
      cost.AddStateCost(std::make_shared<ProximityCost>(
          kProximityWeight, std::make_pair(Idx(i, P::kPxIdx), Idx(i, P::kPyIdx)),
          std::make_pair(Idx(j, P::kPxIdx), Idx(j, P::kPyIdx)), kProximity));
    }
    for (int d = 0; d < 2; d++) {
      const Dimension dim = Idx(i, d == 0 ? P::kPxIdx : P::kPyIdx);
      cost.AddStateCost(std::make_shared<FinalTimeCost>(
          std::make_shared<QuadraticCost>(kGoalWeight, dim, kGoals[i][d]),
          kTimeHorizon - kGoalWindow));
    }
  }
  return costs;
}

// The library's ILQSolver, counting its iterations (one linearisation per iteration).
class CountingSolver : public ILQSolver {
 public:
  using ILQSolver::ILQSolver;
  int iterations = 0;

 protected:
  void ComputeLinearization(const OperatingPoint& op,
                            std::vector<LinearDynamicsApproximation>* linearization) override {
    iterations++;
    ILQSolver::ComputeLinearization(op, linearization);
  }
};

// Our state order (px, py, v, psi) to the library's (px, py, theta, v).
VectorXf ToLibrary(const float* ours) {
  VectorXf x(kAgents * P::kNumXDims);
  for (int i = 0; i < kAgents; i++) {
    x(Idx(i, P::kPxIdx)) = ours[4 * i + 0];
    x(Idx(i, P::kPyIdx)) = ours[4 * i + 1];
    x(Idx(i, P::kVIdx)) = ours[4 * i + 2];
    x(Idx(i, P::kThetaIdx)) = ours[4 * i + 3];
  }
  return x;
}

struct Solved {
  int iterations;
  bool converged;
  float goal_distance;  // mean over the agents at the last state
  std::vector<float> costs;
};

struct Game {
  std::shared_ptr<const ConcatenatedDynamicalSystem> dynamics;
  std::vector<PlayerCost> costs;
  SolverParams params;
  Game()
      : dynamics(new ConcatenatedDynamicalSystem(
            {std::make_shared<P>(), std::make_shared<P>(), std::make_shared<P>()},
            kTimeStep)),
        costs(MakeCosts()) {
    params.max_solver_iters = kMaxIterations;
    params.convergence_tolerance = 0.1;
    params.linesearch = true;
    params.initial_alpha_scaling = 0.75;
    params.geometric_alpha_scaling = 0.5;
    params.max_backtracking_steps = 10;
    params.trust_region_size = 2.0;
  }
};

// One solve from zero controls, as the library's examples start (a zero operating point, whose
// first iteration rolls out the zero strategies from x0).
Solved SolveOne(const Game& game, const VectorXf& x0) {
  // The solver takes the number of steps as size_t(horizon / step), and 10.0f / 0.1f is just
  // under 100 in float: half a step more gives exactly 100 states.
  CountingSolver solver(game.dynamics, game.costs, kTimeHorizon + 0.5 * kTimeStep, game.params);
  std::vector<Strategy> strategies;
  for (int i = 0; i < kAgents; i++)
    strategies.emplace_back(kNumTimeSteps, game.dynamics->XDim(), game.dynamics->UDim(i));
  const OperatingPoint zero(kNumTimeSteps, kAgents, 0.0, game.dynamics);
  OperatingPoint final_op(zero);
  std::vector<Strategy> final_strategies(strategies);
  const bool ok = solver.Solve(x0, zero, strategies, &final_op, &final_strategies);
  const VectorXf& last = final_op.xs.back();
  float distance = 0.0;
  for (int i = 0; i < kAgents; i++)
    distance += std::hypot(last(Idx(i, P::kPxIdx)) - kGoals[i][0],
                           last(Idx(i, P::kPyIdx)) - kGoals[i][1]) /
                kAgents;
  std::vector<float> totals;
  for (const auto& cost : game.costs) totals.push_back(cost.Evaluate(final_op, kTimeStep));
  // Solve returns false on a failed line search and true otherwise, also when it ran out of
  // iterations.
  return {solver.iterations, ok && solver.iterations < kMaxIterations, distance, totals};
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " STATES_FILE [NOMINAL_REPEATS]\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  int games = 0;
  if (!(in >> games) || games < 0) {
    std::cerr << "STATES_FILE: expected the number of games on the first line\n";
    return 2;
  }
  std::vector<VectorXf> starts;
  for (int g = 0; g < games; g++) {
    float ours[kAgents * 4];
    for (float& v : ours)
      if (!(in >> v)) {
        std::cerr << "STATES_FILE: game " << g << " has fewer than 12 numbers\n";
        return 2;
      }
    starts.push_back(ToLibrary(ours));
  }
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 0;
  const Game game;

  std::vector<double> nominal_times;
  Solved nominal{0, false, 0.0, {}};
  for (int r = 0; r < repeats; r++) {
    const auto start = std::chrono::steady_clock::now();
    nominal = SolveOne(game, ToLibrary(kNominal));
    nominal_times.push_back(Seconds(start));
  }

  const auto start = std::chrono::steady_clock::now();
  std::vector<Solved> solved;
  for (const auto& x0 : starts) solved.push_back(SolveOne(game, x0));
  const double batch_s = Seconds(start);

  double iterations = 0, converged = 0, distance = 0, costs[kAgents] = {0, 0, 0};
  for (const auto& s : solved) {
    iterations += s.iterations;
    converged += s.converged;
    distance += s.goal_distance;
    for (int i = 0; i < kAgents; i++) costs[i] += s.costs[i];
  }
  const double n = std::max<size_t>(solved.size(), 1);
  std::printf("{\"games\": %zu, \"batch_s\": %.6f, \"mean_iterations\": %.4f, ",
              solved.size(), batch_s, iterations / n);
  std::printf("\"converged\": %.4f, \"mean_goal_distance\": %.5f, ", converged / n,
              distance / n);
  std::printf("\"mean_player_costs\": [%.3f, %.3f, %.3f], ", costs[0] / n, costs[1] / n,
              costs[2] / n);
  std::printf("\"iterations\": [");
  for (size_t g = 0; g < solved.size(); g++)
    std::printf("%s%d", g ? ", " : "", solved[g].iterations);
  std::printf("], \"nominal_s\": [");
  for (size_t r = 0; r < nominal_times.size(); r++)
    std::printf("%s%.6f", r ? ", " : "", nominal_times[r]);
  std::printf("], \"nominal_iterations\": %d, \"nominal_player_costs\": [", nominal.iterations);
  for (size_t i = 0; i < nominal.costs.size(); i++)
    std::printf("%s%.3f", i ? ", " : "", nominal.costs[i]);
  std::printf("]}\n");
  return 0;
}
