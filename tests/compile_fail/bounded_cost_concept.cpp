// A cost without its own gate (no max_cost(measurement_dim)) is not a BoundedCost, so a sum over
// it has no gate either: asking for one names the concept. (A Tracker built on such a cost with
// TrackerParams::max_cost unset throws InvalidArgument at construction: tested in test_tracker.)
// expect: BoundedCost<Costs>
#include <moth/associate/cost.hpp>

struct Unbounded {
  template <class V, class D>
  std::optional<double> operator()(const V&, const D&) const { return 0.0; }
};

int main() {
  const moth::SumCost<Unbounded> cost{Unbounded{}};
  return static_cast<int>(cost.max_cost(2));
}
