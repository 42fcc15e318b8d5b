#pragma once
// The BVH builders: each turns the bounds of the triangles into a node array
// and the order in which the leaves list the triangles. They know nothing of
// triangles or kernels, only of boxes.
//
// Layout: node 0 is the root; the two children of an inner node are adjacent
// (a pair), the parent storing the index of the first. Pairs are emitted in
// depth-first order (a node's pair, then its first child's subtree, then its
// second's), as in madmann91's bvh v2 and tinybvh, and start at even indices:
// slot 1 is left unused (an empty box, never referenced) so that every pair
// fills one 64-byte line of a 64-byte aligned array. A leaf covers the
// contiguous run `order[index, index + count)`.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "accels/bvh/node.h"
#include "accels/core/aabb.h"
#include "accels/leaves/huge_page_allocator.h"

namespace raybench {

class Mesh;

/// One primitive as a builder sees it: its box and its id. The builders use the
/// box centre as the primitive's centroid (as Wald 2007 does).
struct PrimRef {
    AABB bounds;
    std::uint32_t id;

    float centroid(int axis) const { return (bounds.lo[axis] + bounds.hi[axis]) * 0.5f; }
};

/// The builders' input: a box per hittable triangle (degenerate ones are left out).
std::vector<PrimRef> prim_refs(const Mesh& mesh);

struct BuildParams {
    std::uint32_t max_leaf = 4;  ///< a node with more triangles is always split
    std::uint32_t bins = 16;     ///< for the binned SAH
    /// The SAH builders price a leaf's intersections in blocks of this many
    /// primitives, rounded up (Embree's blocked SAH): a leaf loop that tests
    /// four triangles at once pays for one block whether it holds 1 or 4.
    /// A power of two.
    std::uint32_t block = 1;
};

/// Traversal and intersection costs of the SAH, for building and for the
/// reported cost alike (Aila, Karras & Laine 2013 use the same normalisation).
inline constexpr float sah_traversal_cost = 1.0f;
inline constexpr float sah_intersection_cost = 1.0f;

struct BuiltTree {
    HugeVector<BvhNode> nodes;  ///< filled in parallel (top_down.h)
    std::vector<std::uint32_t> order;  ///< primitive ids in leaf order
};

enum class BvhSplit { median, sah_binned, sah_sweep };

/// `median`: object median on the longest axis of the centroid bounds
/// (std::nth_element); splits until a node holds at most `max_leaf`.
BuiltTree build_median_bvh(std::vector<PrimRef> refs, const BuildParams& params);
/// Binned SAH (Wald 2007, "On fast Construction of SAH-based Bounding Volume
/// Hierarchies"): `bins` equal bins over the centroid bounds on all three axes.
BuiltTree build_binned_sah_bvh(std::vector<PrimRef> refs, const BuildParams& params);
/// Full-sweep SAH over the centroids, each axis presorted once and kept sorted
/// by stable partitioning, so each level costs O(N).
BuiltTree build_sweep_sah_bvh(std::vector<PrimRef> refs, const BuildParams& params);

BuiltTree build_bvh(BvhSplit split, std::vector<PrimRef> refs, const BuildParams& params);

/// The measures of a tree, gathered by one walk from the root (so the unused
/// slot is never counted).
struct TreeMeasures {
    std::size_t nodes = 0, leaves = 0, max_depth = 0;  ///< the root has depth 0
    /// Normalised by the root's area (Aila, Karras & Laine 2013): sum over
    /// inner nodes of A(n)/A(root) * C_trav plus sum over leaves of
    /// A(n)/A(root) * count * C_isect. 0 for an empty tree.
    double sah_cost = 0;
};
TreeMeasures measure(std::span<const BvhNode> nodes);

}  // namespace raybench
