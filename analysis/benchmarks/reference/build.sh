#!/usr/bin/env bash
# Build the C++ reference of the social navigation benchmark against a checkout of the ILQGames
# C++ code (https://github.com/HJReachability/ilqgames), without its GUI or examples, at the
# trust-region version of its solver, commit 9610e05 (January 2020):
#
#   git clone https://github.com/HJReachability/ilqgames && git -C ilqgames checkout 9610e05
#   analysis/benchmarks/reference/build.sh ilqgames [OUTPUT]
#
# (Later versions replaced the trust-region line search by an Armijo search on a merit function
# and changed the solver's interface; the harness does not build against them.)
#
# Needs g++ (C++17), Eigen3, glog and gflags (Debian/Ubuntu:
# apt-get install -y libeigen3-dev libgoogle-glog-dev libgflags-dev). Writes the executable to
# OUTPUT (default: build/ilqgames_reference/three_player_unicycle under the current folder) and
# prints its path; run it through `python -m analysis.benchmarks.ilqgames --reference PATH`.
set -euo pipefail

if [[ $# -lt 1 || ! -d "$1/src" || ! -d "$1/include/ilqgames" ]]; then
  echo "usage: $0 PATH_TO_ILQGAMES_CHECKOUT [OUTPUT]" >&2
  echo "  (a checkout of the ILQGames C++ code: a folder with src/ and include/ilqgames/)" >&2
  exit 2
fi
if [[ ! -f "$1/src/game_solver.cpp" || ! -f "$1/src/solve_lq_game.cpp" ]]; then
  echo "$0: $1 is not the trust-region version of ILQGames (no src/game_solver.cpp or" >&2
  echo "  src/solve_lq_game.cpp); check out commit 9610e05: git -C $1 checkout 9610e05" >&2
  exit 2
fi
checkout="$(cd "$1" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
output="${2:-build/ilqgames_reference/three_player_unicycle}"
mkdir -p "$(dirname "$output")"
objects="$(dirname "$output")/obj"
mkdir -p "$objects"

# The library sources the harness needs (dynamics, costs, solvers and their utilities).
sources=(
  concatenated_dynamical_system single_player_unicycle_4d multi_player_dynamical_system
  multi_player_integrable_system player_cost quadratic_cost semiquadratic_cost proximity_cost
  cost ilq_solver game_solver solve_lq_game operating_point loop_timer solver_log
)
eigen="$(pkg-config --cflags eigen3 2>/dev/null || echo -I/usr/include/eigen3)"
# ILQGAMES_LOG_DIR: where the library's solver logs would go (the harness writes none).
flags=(-O3 -DNDEBUG -std=c++17 -w -DILQGAMES_LOG_DIR='"ilqgames_logs"' -I"$checkout/include" $eigen)
for name in "${sources[@]}"; do
  src="$checkout/src/$name.cpp"
  if [[ -f "$src" && ! "$objects/$name.o" -nt "$src" ]]; then
    g++ "${flags[@]}" -c "$src" -o "$objects/$name.o" &
  fi
done
g++ "${flags[@]}" -c "$here/three_player_unicycle.cpp" -o "$objects/harness.o" &
wait
g++ -O3 -o "$output" "$objects"/*.o -lglog -lgflags -lpthread
echo "$output"
