// A type without moth::traits::Traits is not a moth::PointCloud; the error names the concept.
// expect: PointCloud
#include <moth/core/point_cloud.hpp>

struct NotACloud {};

template <moth::PointCloud C>
std::size_t count(const C& c) { return moth::traits::size(c); }

int main() { return static_cast<int>(count(NotACloud{})); }
