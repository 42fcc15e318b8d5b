#pragma once
// The top-down recursion every BVH builder shares: it emits sibling pairs
// depth first (the layout of builder.h), decides leaves, and asks a Splitter
// only where to cut a node.
//
// A Splitter, over the PrimRef array the builder partitions, provides
//   std::optional<Cut> split(begin, end, const NodeBounds&, bool may_stop);
//     partitions refs[begin, end) and returns the cut (begin < cut.at < end),
//     or nullopt: a leaf is cheaper (only when may_stop) or no cut exists;
//   std::uint32_t median(begin, end, const NodeBounds&);
//     the object median cut on the longest centroid axis.
// Both may run at once on disjoint ranges (the subtrees are built in parallel).
//
// Parallel build: the two subtrees of a node of at least `task_size`
// primitives are built as two TBB tasks, each smaller subtree by one task into
// a node array of its own; when all are done the pieces are copied into one
// array in the depth-first layout. Which nodes are tasks depends on their size
// only, and a task sees only its own range, so the tree is the same node for
// node whatever the number of threads (the arena make_accelerator opens) and
// whatever order the tasks ran in.
#include <tbb/blocked_range.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "accels/bvh/builder.h"
#include "accels/leaves/lanes.h"

namespace raybench::bvh_build {

/// Beyond this depth a builder takes object medians only, which at most halve
/// a node: a tree over fewer than 2^32 triangles is then at most 64 deep, the
/// size of the traversal stack.
inline constexpr int max_cost_driven_depth = 32;
inline constexpr int max_tree_depth = max_cost_driven_depth + 32;

struct NodeBounds {
    AABB bounds;     ///< of the primitives
    AABB centroids;  ///< of their centroids
};

/// A box's corner or a centroid in SIMD lanes x, y, z; the fourth lane is 0.
using Lanes3 = Lanes<4>;

/// A PrimRef in two SIMD registers: its bytes [0, 16) (lo, then hi.x) and
/// [12, 28) (hi, then the id), two 4-float loads. A partition moves refs
/// this way and takes their corners from the same registers: a ref read
/// back from memory just after its two overlapping stores waits for both (a
/// load spanning two stores is not forwarded; PERFORMANCE.md).
struct PrimRefLanes {
    Lanes3 head, tail;

    explicit PrimRefLanes(const PrimRef& r) {
        static_assert(sizeof(PrimRef) == 7 * sizeof(float) && offsetof(PrimRef, bounds) == 0 &&
                      offsetof(PrimRef, id) == 6 * sizeof(float));
        std::memcpy(&head, &r.bounds.lo.x, sizeof head);
        std::memcpy(&tail, &r.bounds.hi.x, sizeof tail);
    }
    void store(PrimRef& r) const {
        std::memcpy(&r.bounds.lo.x, &head, sizeof head);
        std::memcpy(&r.bounds.hi.x, &tail, sizeof tail);
    }
    /// The corners, the fourth lane (hi.x, the id) masked to 0 so that no
    /// lane ever holds a denormal.
    void corners(Lanes3& lo, Lanes3& hi) const {
        const LanesOf<4>::bits xyz = {-1, -1, -1, 0};
        lo = Lanes3(LanesOf<4>::bits(head) & xyz);
        hi = Lanes3(LanesOf<4>::bits(tail) & xyz);
    }
};

inline void corners(const PrimRef& r, Lanes3& lo, Lanes3& hi) { PrimRefLanes(r).corners(lo, hi); }

/// NodeBounds gathered in lanes, with the min and max of AABB::extend
/// (std::min(current, new)), so the bounds are the scalar ones to the bit.
struct BoundsInLanes {
    static constexpr float inf = std::numeric_limits<float>::infinity();
    Lanes3 lo = {inf, inf, inf, 0}, hi = {-inf, -inf, -inf, 0}, centroid_lo = lo, centroid_hi = hi;

    void add(const PrimRef& r) { add(PrimRefLanes(r)); }
    void add(const PrimRefLanes& r) {
        Lanes3 plo, phi;
        r.corners(plo, phi);
        const Lanes3 c = (plo + phi) * 0.5f;  // PrimRef::centroid
        extend(plo, phi, c, c);
    }
    void merge(const BoundsInLanes& b) { extend(b.lo, b.hi, b.centroid_lo, b.centroid_hi); }
    NodeBounds node_bounds() const {
        NodeBounds b;
        b.bounds = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
        b.centroids = {{centroid_lo[0], centroid_lo[1], centroid_lo[2]}, {centroid_hi[0], centroid_hi[1], centroid_hi[2]}};
        return b;
    }

private:
    void extend(Lanes3 plo, Lanes3 phi, Lanes3 clo, Lanes3 chi) {
        lo = plo < lo ? plo : lo;
        hi = hi < phi ? phi : hi;
        centroid_lo = clo < centroid_lo ? clo : centroid_lo;
        centroid_hi = centroid_hi < chi ? chi : centroid_hi;
    }
};

/// Where a Splitter cut refs[begin, end), and the bounds of the two sides
/// where it gathered them while partitioning (else the builder does, in one
/// more pass over them).
struct Cut {
    std::uint32_t at;
    std::optional<std::array<NodeBounds, 2>> sides = std::nullopt;
};

/// Object median of refs[begin, end) on the longest axis of its centroid
/// bounds: the lower half by centroid goes left.
inline std::uint32_t median_partition(std::span<PrimRef> refs, std::uint32_t begin, std::uint32_t end,
                                      const NodeBounds& b) {
    const int axis = max_axis(b.centroids.extent());
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(refs.begin() + begin, refs.begin() + mid, refs.begin() + end,
                     [axis](const PrimRef& x, const PrimRef& y) { return x.centroid(axis) < y.centroid(axis); });
    return mid;
}

/// What a leaf of `count` primitives costs to test, in units of
/// sah_intersection_cost: its blocks (BuildParams::block).
/// `block` is a power of two (1 or a triangle pack, leaf_triangles.h): a
/// shift, where a division would cost the SAH sweeps 25 cycles a candidate.
inline float leaf_blocks(std::uint32_t count, std::uint32_t block) {
    return float((count + block - 1) >> std::countr_zero(block));
}

/// The SAH cost of cutting a node of half-area `node_area` into two sides
/// given as sum(half-area * blocks), against making it a leaf of `blocks`.
inline bool leaf_is_cheaper(float node_area, float split_area_blocks, float blocks) {
    const float split_cost = sah_traversal_cost + sah_intersection_cost * split_area_blocks / node_area;
    return !(node_area > 0) || blocks * sah_intersection_cost <= split_cost;
}

/// Subtrees of at least this many primitives are built by two tasks (and
/// their nodes' bounds and bins gathered in parallel); below, one task builds
/// a whole subtree: enough work to pay for a task many times over.
inline constexpr std::uint32_t task_size = 4096;

/// Folds refs[begin, end) into `acc` with `fold(from, to, acc)`: for a range
/// of at least task_size in parallel chunks, each folded into a copy of what
/// `acc` holds on entry (an empty value) and joined left to right in a fixed
/// tree, so the result does not depend on the threads, even where the join
/// is not commutative to the bit (the min of -0 and +0).
template <class T, class Fold, class Join>
void reduce_range(std::uint32_t begin, std::uint32_t end, T& acc, const Fold& fold, const Join& join) {
    if (end - begin < task_size) {
        fold(begin, end, acc);
        return;
    }
    acc = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::uint32_t>(begin, end, task_size / 2), acc,
        [&](const tbb::blocked_range<std::uint32_t>& r, T part) {
            fold(r.begin(), r.end(), part);
            return part;
        },
        join);
}

inline NodeBounds bounds_of(std::span<const PrimRef> refs, std::uint32_t begin, std::uint32_t end) {
    BoundsInLanes b;
    reduce_range(
        begin, end, b,
        [&](std::uint32_t from, std::uint32_t to, BoundsInLanes& acc) {
            for (std::uint32_t i = from; i < to; ++i) acc.add(refs[i]);
        },
        [](BoundsInLanes x, const BoundsInLanes& y) {
            x.merge(y);
            return x;
        });
    return b.node_bounds();
}

template <class Splitter>
class TopDownBuilder {
public:
    TopDownBuilder(std::vector<PrimRef>& refs, const BuildParams& params, Splitter& splitter)
        : refs_(refs), params_(params), splitter_(splitter) {}

    BuiltTree run() {
        BuiltTree tree;
        if (refs_.empty()) return tree;
        const std::uint32_t count = std::uint32_t(refs_.size());
        Subtree root = build(0, count, 0, bounds_of(refs_, 0, count));
        // The root, the unused slot 1 if it has children, then the pairs;
        // lay_out writes all but slot 1 (resize leaves them unwritten).
        tree.nodes.resize(root.slots == 0 ? 1 : 2 + root.slots);
        if (root.slots != 0) tree.nodes[1] = BvhNode{};
        lay_out(root, tree.nodes, 0, 2);
        tree.order.resize(refs_.size());
        for (std::size_t i = 0; i < refs_.size(); ++i) tree.order[i] = refs_[i].id;
        return tree;
    }

private:
    /// A subtree as its task left it. `nodes[0]` is its root; a subtree built
    /// by one task holds all its nodes, numbered from there in the depth-first
    /// layout; one split by tasks holds only the root and has two children.
    struct Subtree {
        std::vector<BvhNode> nodes;
        std::unique_ptr<std::array<Subtree, 2>> children;
        std::uint32_t slots = 0;  ///< nodes below the root
    };

    /// The subtree over refs[begin, end), whose bounds are `b`.
    Subtree build(std::uint32_t begin, std::uint32_t end, int depth, const NodeBounds& b) {
        Subtree s;
        if (end - begin < task_size) {
            s.nodes.reserve(2 * std::size_t(end - begin));
            s.nodes.emplace_back();
            build_serial(s.nodes, 0, begin, end, depth, b);
            s.slots = std::uint32_t(s.nodes.size() - 1);
            return s;
        }
        s.nodes.emplace_back();
        const std::optional<Cut> cut = split(s.nodes[0], begin, end, depth, b);
        if (!cut) return s;
        const std::array<NodeBounds, 2> sides = sides_of(*cut, begin, end);
        s.children = std::make_unique<std::array<Subtree, 2>>();
        Subtree &left = (*s.children)[0], &right = (*s.children)[1];  // not bindings: clang 14 cannot capture those
        tbb::parallel_invoke([&] { left = build(begin, cut->at, depth + 1, sides[0]); },
                             [&] { right = build(cut->at, end, depth + 1, sides[1]); });
        s.slots = 2 + left.slots + right.slots;
        return s;
    }

    /// Builds node `index` of `nodes` over refs[begin, end), appending its
    /// descendants.
    void build_serial(std::vector<BvhNode>& nodes, std::uint32_t index, std::uint32_t begin, std::uint32_t end,
                      int depth, const NodeBounds& b) {
        const std::optional<Cut> cut = split(nodes[index], begin, end, depth, b);
        if (!cut) return;
        const std::array<NodeBounds, 2> sides = sides_of(*cut, begin, end);
        const std::uint32_t first = std::uint32_t(nodes.size());
        nodes.resize(first + 2);
        nodes[index].index = first;
        build_serial(nodes, first, begin, cut->at, depth + 1, sides[0]);
        build_serial(nodes, first + 1, cut->at, end, depth + 1, sides[1]);
    }

    /// Gives `node` the bounds `b` of refs[begin, end) and cuts them, or
    /// makes it their leaf.
    std::optional<Cut> split(BvhNode& node, std::uint32_t begin, std::uint32_t end, int depth, const NodeBounds& b) {
        node.bounds = b.bounds;
        const std::uint32_t count = end - begin;
        std::optional<Cut> cut;
        if (count > 1) {
            const bool may_stop = count <= params_.max_leaf;
            // A leaf of one block costs one test, any split a traversal step
            // and more (leaf_is_cheaper): no SAH splitter would cut it.
            const bool leaf_certain =
                may_stop && leaf_blocks(count, params_.block) * sah_intersection_cost <= sah_traversal_cost;
            if (depth < max_cost_driven_depth && !leaf_certain) cut = splitter_.split(begin, end, b, may_stop);
            if (!cut && !may_stop) cut = Cut{splitter_.median(begin, end, b)};
        }
        if (!cut) {
            node.index = begin;
            node.count = count;
        }
        return cut;
    }

    std::array<NodeBounds, 2> sides_of(const Cut& cut, std::uint32_t begin, std::uint32_t end) const {
        if (cut.sides) return *cut.sides;
        return {bounds_of(refs_, begin, cut.at), bounds_of(refs_, cut.at, end)};
    }

    /// Writes subtree `s` into `out`: its root at `at`, the nodes below it
    /// from `below` on, in the depth-first layout.
    static void lay_out(Subtree& s, HugeVector<BvhNode>& out, std::uint32_t at, std::uint32_t below) {
        if (s.children) {
            out[at] = s.nodes[0];
            out[at].index = below;
            Subtree &left = (*s.children)[0], &right = (*s.children)[1];
            tbb::parallel_invoke([&] { lay_out(left, out, below, below + 2); },
                                 [&] { lay_out(right, out, below + 1, below + 2 + left.slots); });
            return;
        }
        // Node i > 0 of the task's array goes to below + i - 1.
        const auto place = [&](BvhNode n) {
            if (!n.is_leaf()) n.index += below - 1;
            return n;
        };
        out[at] = place(s.nodes[0]);
        for (std::uint32_t i = 1; i <= s.slots; ++i) out[below + i - 1] = place(s.nodes[i]);
        s.nodes = {};
    }

    std::vector<PrimRef>& refs_;
    const BuildParams& params_;
    Splitter& splitter_;
};

template <class Splitter>
BuiltTree build_top_down(std::vector<PrimRef>& refs, const BuildParams& params, Splitter& splitter) {
    return TopDownBuilder<Splitter>(refs, params, splitter).run();
}

}  // namespace raybench::bvh_build
