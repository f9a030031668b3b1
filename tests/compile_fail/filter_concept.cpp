// A type without moth's filter interface used where a moth::Filter is required: the error names the concept.
// expect: required for the satisfaction of .*Filter<F>
#include <moth/filter/filter.hpp>

struct NotAFilter {
  int predict(double dt) { return static_cast<int>(dt); }
};

template <moth::Filter F>
void coast(F& f, moth::Timestamp t) { (void)f.predict(t); }

int main() {
  NotAFilter f;
  coast(f, moth::Timestamp{});
}
