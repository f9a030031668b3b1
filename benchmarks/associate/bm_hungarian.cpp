// Hungarian (exact linear assignment) on dense uniform-random costs, 10x10 to 500x500:
// moth's shortest-augmenting-path solver against dlib::max_cost_assignment (the peer), on the
// same matrices in the same binary. dlib maximises integer benefits, so both get the same
// integer matrix (costs in [0, 1e6)), dlib as benefit = 1e6 - cost; results are cross-checked.
//
// For reference, SciPy's linear_sum_assignment takes about 0.39 ms at 100x100 and 15.7 ms at
// 500x500 on these machines (the tracking issue's figures).
#include <benchmark/benchmark.h>

#include <dlib/matrix.h>
#include <dlib/optimization/max_cost_assignment.h>
#include <moth/associate/linear_assignment.hpp>
#include <map>
#include <random>
#include <stdexcept>

namespace {

constexpr long kScale = 1'000'000;

struct Problem {
  Eigen::MatrixXd cost;
  dlib::matrix<long> benefit;
};

const Problem& problem(int n) {
  static std::map<int, Problem> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(static_cast<unsigned>(n));
  std::uniform_int_distribution<long> u(0, kScale - 1);
  Problem p;
  p.cost.resize(n, n);
  p.benefit.set_size(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const long c = u(rng);
      p.cost(i, j) = static_cast<double>(c);
      p.benefit(i, j) = kScale - c;
    }
  // Cross-check once: both solvers reach the same optimum.
  moth::LinearAssignmentSolver solver;
  const auto ours = solver.solve(p.cost);
  const std::vector<long> theirs = dlib::max_cost_assignment(p.benefit);
  double dlib_cost = 0;
  for (int i = 0; i < n; ++i) dlib_cost += p.cost(i, theirs[static_cast<std::size_t>(i)]);
  if (std::abs(dlib_cost - ours.total_cost) > 0.5) throw std::runtime_error("solvers disagree");
  return cache.emplace(n, std::move(p)).first->second;
}

void BM_MothHungarian(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  moth::LinearAssignmentSolver solver;  // reused, as a tracker would
  for (auto _ : state) {
    auto r = solver.solve(p.cost);
    benchmark::DoNotOptimize(r.total_cost);
  }
}

void BM_DlibMaxCostAssignment(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = dlib::max_cost_assignment(p.benefit);
    benchmark::DoNotOptimize(r.data());
  }
}

}  // namespace

BENCHMARK(BM_MothHungarian)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DlibMaxCostAssignment)->Arg(10)->Arg(50)->Arg(100)->Arg(200)->Arg(500)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
