// The 3-player unicycle game of the social navigation task (DESIGN.md, "Social navigation"),
// built from the ILQGames C++ library's own classes, as the speed reference of our JAX solver.
//
// Dynamics: three SinglePlayerUnicycle4D concatenated (RK4, 2 substeps of 0.05 s per 0.1 s step).
// Costs per player, every term 0.5 * w * deviation^2: own controls (w 10), speed toward 0 (30),
// speed below -0.05 or above 2 (50, SemiquadraticCost), distance to each other agent below 1.2 m
// (50, ProximityCost), x and y toward the goal at t >= 10 - 0.15 s (300, FinalTimeCost), with
// 5 * I added to the state and own-control Hessians (PlayerCost's regularisation).
// Solver: the library's ILQSolver (its linearisation, quadraticisation, LQ feedback solver and
// rollout), with the line search of the trust-region version of ILQGames that our solver
// implements: first step 0.75, then halving (10 halvings at most), accept a finite rollout whose
// max |x_new - x_ref| <= 2; converged when an accepted step moved no state entry by 0.1.
//
// Usage: three_player_unicycle STATES_FILE [NOMINAL_REPEATS]
//   STATES_FILE: a first line with the number of games B, then B lines of 12 numbers, the joint
//   initial state in our order (per agent px, py, v, psi). Solves the nominal game
//   NOMINAL_REPEATS times (default 0), then every game of the file once, and prints one JSON
//   object with the timings (seconds) and statistics.

#include <ilqgames/cost/final_time_cost.h>
#include <ilqgames/cost/proximity_cost.h>
#include <ilqgames/cost/quadratic_cost.h>
#include <ilqgames/cost/semiquadratic_cost.h>
#include <ilqgames/dynamics/concatenated_dynamical_system.h>
#include <ilqgames/dynamics/single_player_unicycle_4d.h>
#include <ilqgames/solver/ilq_solver.h>
#include <ilqgames/solver/problem.h>
#include <ilqgames/solver/solver_params.h>
#include <ilqgames/utils/solver_log.h>
#include <ilqgames/utils/types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

namespace {

using namespace ilqgames;
using P = SinglePlayerUnicycle4D;

constexpr int kAgents = 3;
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
constexpr float kInitialStep = 0.75;
constexpr float kStepDecay = 0.5;
constexpr int kMaxBacktracking = 10;
constexpr float kTrustRegion = 2.0;
constexpr float kTolerance = 0.1;
constexpr int kMaxIterations = 100;

const float kGoals[kAgents][2] = {{3.0, 0.0}, {-0.1, -3.0}, {0.1, 3.0}};
// Our state order per agent: px, py, v, psi.
const float kNominal[kAgents * 4] = {-3.0, 0.0, 0.05, 0.0,  -0.1, 3.0, 0.1, -M_PI_2,
                                     0.1,  -3.0, 0.1, M_PI_2};

Dimension Idx(int agent, Dimension dim) { return agent * P::kNumXDims + dim; }

class UnicycleGame : public Problem {
 public:
  explicit UnicycleGame(const VectorXf& x0) : start_(x0) { Initialize(); }

 protected:
  void ConstructDynamics() override {
    dynamics_.reset(new ConcatenatedDynamicalSystem(
        {std::make_shared<P>(), std::make_shared<P>(), std::make_shared<P>()}));
  }

  void ConstructInitialState() override { x0_ = start_; }

  void ConstructPlayerCosts() override {
    for (int i = 0; i < kAgents; i++)
      player_costs_.emplace_back("P" + std::to_string(i + 1), kRegularization,
                                 kRegularization);
    for (int i = 0; i < kAgents; i++) {
      auto& cost = player_costs_[i];
      cost.AddControlCost(i, std::make_shared<QuadraticCost>(kControlWeight, -1, 0.0));
      const Dimension v = Idx(i, P::kVIdx);
      cost.AddStateCost(std::make_shared<QuadraticCost>(kSpeedWeight, v, 0.0));
      cost.AddStateCost(std::make_shared<SemiquadraticCost>(kSpeedBoundWeight, v, kMinSpeed,
                                                            false));
      cost.AddStateCost(std::make_shared<SemiquadraticCost>(kSpeedBoundWeight, v, kMaxSpeed,
                                                            true));
      for (int j = 0; j < kAgents; j++) {
        if (j == i) continue;
        cost.AddStateCost(std::make_shared<ProximityCost>(
            kProximityWeight, std::make_pair(Idx(i, P::kPxIdx), Idx(i, P::kPyIdx)),
            std::make_pair(Idx(j, P::kPxIdx), Idx(j, P::kPyIdx)), kProximity));
      }
      const Time window = time::kTimeHorizon - kGoalWindow;
      for (int d = 0; d < 2; d++) {
        const Dimension dim = Idx(i, d == 0 ? P::kPxIdx : P::kPyIdx);
        cost.AddStateCost(std::make_shared<FinalTimeCost>(
            std::make_shared<QuadraticCost>(kGoalWeight, dim, kGoals[i][d]), window));
      }
    }
  }

 private:
  VectorXf start_;
};

// The library's ILQSolver with the trust-region line search (see the file's header).
class TrustRegionSolver : public ILQSolver {
 public:
  TrustRegionSolver(const std::shared_ptr<Problem>& problem, const SolverParams& params)
      : ILQSolver(problem, params) {}

  struct Result {
    int iterations = 0;
    bool converged = false;
    OperatingPoint op;
    explicit Result(const OperatingPoint& o) : op(o) {}
  };

  Result Run() {
    const VectorXf& x0 = problem_->InitialState();
    OperatingPoint last(problem_->CurrentOperatingPoint());
    OperatingPoint current(problem_->CurrentOperatingPoint());
    last.xs[0] = x0;
    current.xs[0] = x0;
    std::vector<Strategy> strategies(problem_->CurrentStrategies());
    CurrentOperatingPoint(last, strategies, &current);  // the initial controls rolled out
    Result result(current);
    while (result.iterations < kMaxIterations && !result.converged) {
      ComputeLinearization(current, &linearization_);
      ComputeCostQuadraticization(current, &cost_quadraticization_);
      strategies = lq_solver_->Solve(linearization_, cost_quadraticization_,
                                     x0 - current.xs.front());
      last = current;
      Scale(kInitialStep, &strategies);
      bool accepted = false;
      float change = 0.0;
      for (int trial = 0; trial <= kMaxBacktracking; trial++) {
        CurrentOperatingPoint(last, strategies, &current);
        change = MaxChange(last, current);
        if (std::isfinite(change) && change <= kTrustRegion) {
          accepted = true;
          break;
        }
        Scale(kStepDecay, &strategies);
      }
      if (!accepted) {
        current = last;
        break;
      }
      result.iterations++;
      result.converged = change < kTolerance;
    }
    result.op = current;
    return result;
  }

  std::vector<float> Costs(const OperatingPoint& op) const {
    std::vector<float> totals;
    TotalCosts(op, &totals);
    return totals;
  }

 private:
  static void Scale(float factor, std::vector<Strategy>* strategies) {
    for (auto& s : *strategies)
      for (auto& alpha : s.alphas) alpha *= factor;
  }

  static float MaxChange(const OperatingPoint& a, const OperatingPoint& b) {
    float change = 0.0;
    for (size_t k = 0; k < a.xs.size(); k++) {
      const float d = (a.xs[k] - b.xs[k]).cwiseAbs().maxCoeff();
      if (!std::isfinite(d)) return std::numeric_limits<float>::infinity();
      change = std::max(change, d);
    }
    return change;
  }
};

// Our state order (px, py, v, psi) to the library's (px, py, theta, v) and back.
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

Solved SolveOne(const VectorXf& x0) {
  auto problem = std::make_shared<UnicycleGame>(x0);
  SolverParams params;
  params.max_solver_iters = kMaxIterations;
  params.convergence_tolerance = kTolerance;
  params.state_regularization = kRegularization;
  params.control_regularization = kRegularization;
  TrustRegionSolver solver(problem, params);
  const auto result = solver.Run();
  const VectorXf& last = result.op.xs.back();
  float distance = 0.0;
  for (int i = 0; i < kAgents; i++)
    distance += std::hypot(last(Idx(i, P::kPxIdx)) - kGoals[i][0],
                           last(Idx(i, P::kPyIdx)) - kGoals[i][1]) /
                kAgents;
  return {result.iterations, result.converged, distance, solver.Costs(result.op)};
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

  std::vector<double> nominal_times;
  Solved nominal{0, false, 0.0, {}};
  for (int r = 0; r < repeats; r++) {
    const auto start = std::chrono::steady_clock::now();
    nominal = SolveOne(ToLibrary(kNominal));
    nominal_times.push_back(Seconds(start));
  }

  const auto start = std::chrono::steady_clock::now();
  std::vector<Solved> solved;
  for (const auto& x0 : starts) solved.push_back(SolveOne(x0));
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
