#pragma once
// The binary BVH node as the builders emit it: 32 bytes. The two children of
// a node are stored next to each other, the pair starting at an even index
// (see builder.h). The traversal keeps each pair as one 64-byte line with the
// two children side by side in SIMD lanes (WideNode<2>, wide_bvh.h).
#include <cstdint>

#include "accels/core/aabb.h"

namespace raybench {

struct alignas(32) BvhNode {
    AABB bounds;
    /// Inner node: index of its first child (the second is index + 1).
    /// Leaf: index of its first triangle in the structure's leaf order.
    std::uint32_t index = 0;
    /// Number of triangles of a leaf; 0 marks an inner node.
    std::uint32_t count = 0;

    bool is_leaf() const { return count != 0; }
};
static_assert(sizeof(BvhNode) == 32, "two nodes per cache line");

}  // namespace raybench
