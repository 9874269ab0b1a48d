#include "memtube/mesh.hpp"

#include <cmath>

namespace memtube {

std::array<Real, 3> minimum_image_difference(const Box& box, const std::array<Real, 3>& a,
                                             const std::array<Real, 3>& b) {
  std::array<Real, 3> d{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  for (int axis = 0; axis < 2; ++axis) {
    if (box.periodic[axis]) {
      d[axis] -= box.length[axis] * std::floor(d[axis] / box.length[axis] + 0.5);
    }
  }
  return d;
}

}  // namespace memtube
