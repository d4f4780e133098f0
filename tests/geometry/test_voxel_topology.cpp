// Geometry: pieces, tunnels and cavities of a union of voxels.
#include <algorithm>
#include <catch2/catch.hpp>

#include "geometry/voxel_topology.hpp"

using hmps::geometry::voxel_topology;
using hmps::geometry::VoxelTopology;
using V = Eigen::Vector3i;

namespace {

// the voxels of the box [0, n) along each axis less the box [a, b)
std::vector<V> box_less(V n, V a = V::Zero(), V b = V::Zero()) {
  std::vector<V> out;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const V v(i, j, k);
        if ((v.array() >= a.array()).all() && (v.array() < b.array()).all()) continue;
        out.push_back(v);
      }
  return out;
}

void check(const VoxelTopology& t, long pieces, long tunnels, long cavities) {
  CHECK(t.pieces == pieces);
  CHECK(t.tunnels == tunnels);
  CHECK(t.cavities == cavities);
  CHECK(t.euler == pieces - tunnels + cavities);
}

}  // namespace

TEST_CASE("the Betti numbers of voxel bodies: pieces, tunnels, cavities", "[geometry]") {
  check(voxel_topology({}), 0, 0, 0);
  check(voxel_topology({V(0, 0, 0)}), 1, 0, 0);
  check(voxel_topology({V(0, 0, 0), V(0, 0, 0)}), 1, 0, 0);  // duplicates ignored
  check(voxel_topology(box_less(V(5, 4, 3))), 1, 0, 0);
  // a ring: a 3 × 3 × 1 square less its centre; a block with a 2 × 2 hole through it
  check(voxel_topology(box_less(V(3, 3, 1), V(1, 1, 0), V(2, 2, 1))), 1, 1, 0);
  check(voxel_topology(box_less(V(4, 4, 6), V(1, 1, 0), V(3, 3, 6))), 1, 1, 0);
  // two holes side by side: two tunnels
  std::vector<V> eight = box_less(V(5, 3, 2), V(1, 1, 0), V(2, 2, 2));
  eight.erase(std::remove(eight.begin(), eight.end(), V(3, 1, 0)), eight.end());
  eight.erase(std::remove(eight.begin(), eight.end(), V(3, 1, 1)), eight.end());
  check(voxel_topology(eight), 1, 2, 0);
  // an enclosed void: a 3 × 3 × 3 block less its centre; a hollow box with a 2 × 2 × 2 void
  check(voxel_topology(box_less(V(3, 3, 3), V(1, 1, 1), V(2, 2, 2))), 1, 0, 1);
  check(voxel_topology(box_less(V(4, 4, 4), V(1, 1, 1), V(3, 3, 3))), 1, 0, 1);
  // closed cubes: a corner contact joins two voxels; four voxels meeting along edges around a
  // void voxel close a ring
  check(voxel_topology({V(0, 0, 0), V(1, 1, 1)}), 1, 0, 0);
  check(voxel_topology({V(0, 0, 0), V(3, 0, 0)}), 2, 0, 0);
  check(voxel_topology({V(1, 0, 0), V(0, 1, 0), V(2, 1, 0), V(1, 2, 0)}), 1, 1, 0);
  // a frame of twelve bars (the edges of a cube): five faces' holes are independent, β1 = 5
  std::vector<V> frame;
  for (const V& v : box_less(V(3, 3, 3))) {
    const int ends = (v.x() != 1) + (v.y() != 1) + (v.z() != 1);
    if (ends >= 2) frame.push_back(v);
  }
  check(voxel_topology(frame), 1, 5, 0);
}
