#pragma once
// kd-trees over triangles: the 8-byte node, the flattened tree every builder
// produces, and the classic front-to-back traversal with a fixed stack of
// (node, t_min, t_max) (as pbrt-v3's KdTreeAccel::Intersect).
#include <bit>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "accels/core/aabb.h"
#include "accels/core/in_flight.h"
#include "accels/core/mesh.h"
#include "accels/core/stats.h"
#include "accels/leaves/huge_page_allocator.h"
#include "accels/leaves/leaf_triangles.h"
#include "accels/leaves/prefetch.h"
#include "accels/spec.h"

namespace raybench {

/// One node in 8 bytes. The low two bits of `bits_` hold the split axis of an
/// inner node (0, 1, 2) or 3 for a leaf; the upper 30 bits hold the index of
/// an inner node's above child (the below child is always the next node:
/// depth-first order) or a leaf's triangle count. `payload_` is the split
/// position (as float bits) or the leaf's offset: into `prims` as built, into
/// the triangle packs in a KdTree.
///
/// An empty child is not stored (SAH trees are mostly empty leaves, and a
/// visit to one costs a load and a mispredicted branch for nothing): an empty
/// above child has index `none`, and an empty below child shows as an above
/// child at the next index, where the below child would be.
class KdNode {
public:
    static constexpr std::uint32_t max_index = (1u << 30) - 1;
    /// "No node here": the child is an empty leaf. The root is never a child.
    static constexpr std::uint32_t none = 0;

    static KdNode inner(int axis, float split) { return {std::bit_cast<std::uint32_t>(split), std::uint32_t(axis)}; }
    static KdNode leaf(std::uint32_t offset, std::uint32_t count) { return {offset, (count << 2) | 3u}; }

    bool is_leaf() const { return (bits_ & 3u) == 3u; }
    int axis() const { return int(bits_ & 3u); }
    float split() const { return std::bit_cast<float>(payload_); }
    /// The below child of the inner node at index `self`, or `none`.
    /// (Written as a mask: GCC makes a branch of the conditional, and it
    /// mispredicts on every other one-sided node.)
    std::uint32_t below_child(std::uint32_t self) const {
        const std::uint32_t next = self + 1;
        return next & (std::uint32_t(above_child() == next) - 1u);
    }
    std::uint32_t above_child() const { return bits_ >> 2; }
    std::uint32_t offset() const { return payload_; }
    std::uint32_t count() const { return bits_ >> 2; }

    void set_above_child(std::uint32_t index) { bits_ = (bits_ & 3u) | (index << 2); }

    friend bool operator==(const KdNode&, const KdNode&) = default;

private:
    KdNode(std::uint32_t payload, std::uint32_t bits) : payload_(payload), bits_(bits) {}
    std::uint32_t payload_;
    std::uint32_t bits_;
};
static_assert(sizeof(KdNode) == 8);

enum class KdSplit { spatial, median, mom, sah, sah_binned };

/// The deepest tree any builder makes (the traversal stack is sized by it).
constexpr int kd_depth_limit = 63;

/// Everything the `kdtree:` spec sets, checked by the spec parser.
struct KdBuildParams {
    KdSplit split = KdSplit::sah;
    std::uint32_t leaf_size = 8;  ///< spatial/median/mom: split nodes with more triangles
    int max_depth = 0;            ///< 0: 8 + 1.3 log2(N), the bound of Wald & Havran
    double traversal_cost = 40;     ///< K_T (PERFORMANCE.md: why not Wald & Havran's 15)
    double intersection_cost = 20;  ///< K_I
    double empty_factor = 0.8;    ///< lambda: the cost of a split with one empty side is scaled by this
    std::uint32_t bins = 32;        ///< sah_binned: equal slices per axis (at most one per triangle), their boundaries the candidate planes
    std::uint32_t sweep_below = 0;  ///< sah_binned: cells of at most this many triangles try every plane
    /// Leaves are priced in blocks of this many triangles, rounded up (the
    /// leaf_block of the kernel: a pack of four tested at once costs one test).
    std::uint32_t block = 1;
    /// Not a `kdtree:` parameter: the subtrees of a cell of at least this
    /// many triangle references are built as two tasks (kdtree/top_down.h);
    /// it shapes no tree, only the parallelism (tests lower it).
    std::size_t task_size = 4096;
};

std::vector<ParamInfo> kdtree_params();
KdBuildParams kdtree_build_params(const Spec& spec);

/// A built tree: nodes in depth-first order (root first) and, for each leaf,
/// a contiguous run of mesh triangle indices in `prims` (a triangle straddling
/// a split appears in several leaves). Huge pages: a traversal touches both
/// arrays at random.
struct KdTreeData {
    HugeVector<KdNode> nodes;
    HugeVector<std::uint32_t> prims;
    AABB bounds;  ///< of the hittable triangles: the root cell
    BuildStats stats;
};

/// Builds with the split the parameters name and fills in the stats.
KdTreeData build_kdtree(const Mesh& mesh, const KdBuildParams& params);

template <class Kernel>
class KdTree {
public:
    KdTree(const Mesh& mesh, const Spec& spec) : KdTree(mesh, kdtree_build_params(spec), spec_in_flight(spec)) {}
    /// Copies each leaf's triangles into packs, as the BVH keeps them
    /// (leaves/leaf_triangles.h), and points the leaf at its first pack.
    KdTree(const Mesh& mesh, const KdBuildParams& params, int in_flight = default_in_flight)
        : data_(build_kdtree(mesh, params)), in_flight_(in_flight) {
        leaves_ = LeafTriangles(
            mesh, std::span<KdNode>(data_.nodes.data(), data_.nodes.size()), data_.prims,
            [](const KdNode& n) { return n.is_leaf() ? std::pair{n.offset(), n.count()} : std::pair{0u, 0u}; },
            [](KdNode& n, std::uint32_t first_pack) { n = KdNode::leaf(first_pack, n.count()); });
        data_.stats.geometry_bytes = leaves_.bytes();
    }

    template <class Count>
    Hit closest(const Ray& ray, Count& count) const {
        return closest_hit(walk_alone<Walk<false>>(*this, ray, count).best);
    }

    template <class Count>
    bool any(const Ray& ray, Count& count) const {
        return walk_alone<Walk<true>>(*this, ray, count).found;
    }

    /// A batch with in_flight() rays walked at once (core/in_flight.h).
    void closest(std::span<const Ray> rays, std::span<Hit> hits) const {
        closest_in_flight<Walk<false>>(*this, in_flight_, rays, hits);
    }
    void any(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
        any_in_flight<Walk<true>>(*this, in_flight_, rays, occluded);
    }
    int in_flight() const { return in_flight_; }

    BuildStats stats() const { return data_.stats; }
    const KdTreeData& data() const { return data_; }

    // The traversal, a step at a time (core/in_flight.h).

    /// One ray's front-to-back walk through the cells it crosses in [tmin,
    /// tmax], testing the leaves it meets: for the closest hit (a cell
    /// entered beyond the entry_limit of the closest hit so far is skipped)
    /// or any hit (ending at the first). Equal distances are still visited,
    /// so the lower-index tie rule sees every candidate. Skipped, not a stop:
    /// a ray lying in a split plane pushes a cell entered where the current
    /// one is, so the stack is not sorted by entry distance. Only a popped
    /// cell needs the test: going down, neither its entry nor the limit
    /// changes.
    ///
    /// Robust as the BVH's slabs are (Ize 2013): every far end of a cell is
    /// scaled by 1 + 2 gamma(3), so rounding in the split distances never
    /// skips a cell the ray truly crosses. Without it, a ray through a vertex
    /// where two split planes meet (SAH planes lie on vertices) computes the
    /// second plane's distance an ulp before the cell's entry and skips the
    /// one cell that holds the triangle it hits.
    template <bool AnyHit>
    struct Walk {
        // Inlined, so that a ray walked alone stays in registers.
        [[gnu::always_inline]] Walk(const KdTree& tree, const Ray& ray)
            : kernel_ray(Kernel::prepare(ray)), ray_tmin(ray.tmin) {
            const BoxRay box_ray(ray);
            for (int a = 0; a < 3; ++a) {
                org[a] = ray.org[a];
                inv_dir[a] = box_ray.inv_dir[a];
                // The cell the ray is in before t_split comes first: below
                // for a direction component >= +0, above for <= -0 (the sign
                // of 1/d keeps the sign of a zero). As a mask, so the choice
                // is two ALU operations and not a branch on the ray's
                // direction at every node.
                above_first[a] = box_ray.inv_dir[a] < 0 ? ~0u : 0u;
            }
            best.t = ray.tmax;
            // The root cell: a ray that misses it has nothing to walk.
            if (!slab_intersect<true>(box_ray, tree.data_.bounds, ray.tmin, ray.tmax, tmin, tmax) || tmin > limit())
                index = missed;
        }
        /// Cells entered up to this distance may hold a hit at best.t.
        float limit() const { return entry_limit(best.t); }

        float org[3], inv_dir[3];
        std::uint32_t above_first[3];
        typename Kernel::RayData kernel_ray;
        float ray_tmin;
        Hit best;  ///< closest hit so far, searched for in [tmin, best.t]; any hit: its t stays tmax
        bool found = false;
        /// The node tested next, in the cell [tmin, tmax]. In flight, a leaf
        /// is tested at the step after the one that reached it.
        std::uint32_t index = 0;
        float tmin, tmax;
        struct Todo {
            std::uint32_t node;
            float tmin, tmax;
        };
        int top = 0;
        Todo stack[kd_depth_limit + 1];
    };

    bool empty() const { return data_.nodes.empty(); }

    /// Goes down from `walk.index` to each leaf the ray crosses, tests it
    /// and takes the next cell from the stack, until the walk is finished
    /// (false): alone, one step is the whole walk. In flight, a step ends at
    /// each leaf reached, its lines fetched, and the next step tests it: the
    /// other rays' steps hide the fetch.
    template <bool Alone, bool AnyHit, class Count>
    [[gnu::always_inline]] bool step(Walk<AnyHit>& walk, Count& count) const {
        if (walk.index == missed) return false;
        const KdNode* const nodes = data_.nodes.data();
        if constexpr (!Alone)
            if (const KdNode node = nodes[walk.index]; node.is_leaf())  // reached at the last step, or the root
                if (test_leaf(walk, node, count) || !pop(walk)) return false;
        std::uint32_t& index = walk.index;
        float &tmin = walk.tmin, &tmax = walk.tmax;
        for (;;) {
            const KdNode node = nodes[index];
            count.node();
            if (!node.is_leaf()) {
                // With d = +-0 the ray never crosses, t_split = +-inf picks the
                // origin's side; an origin on the plane gives NaN: the ray lies
                // in the plane and both cells are visited over the whole
                // interval (the NaN-ignoring min/max below). t_split is where
                // the second cell starts and, scaled, where the first one ends.
                const int a = node.axis();
                const float t_split = (node.split() - walk.org[a]) * walk.inv_dir[a];
                const float t_split_far = t_split * robust_scale;
                const std::uint32_t below = node.below_child(index), above = node.above_child();
                // The next node (the below child, or the above one when below
                // is empty) is most often in the same cache line; the above
                // child, and the next node's, are far away. Fetching them
                // before the choice hides their latency when the ray goes
                // there and when the branch mispredicts (PERFORMANCE.md). An
                // inner node is never the last node; a leaf's count is masked
                // to `none` (a mask: a branch mispredicts).
                const KdNode next = nodes[index + 1];
                prefetch_line(nodes + above);
                prefetch_line(nodes + (next.above_child() & (std::uint32_t(next.is_leaf()) - 1u)));
                const std::uint32_t swap = (below ^ above) & walk.above_first[a];
                const std::uint32_t first = below ^ swap, second = above ^ swap;
                if (t_split > tmax) {
                    index = first;
                } else if (t_split_far < tmin) {
                    index = second;
                } else {
                    walk.stack[walk.top] = {second, max_ignoring_nan(tmin, t_split), tmax};
                    walk.top += second != KdNode::none;
                    tmax = min_ignoring_nan(tmax, t_split_far);
                    index = first;
                }
                if (index != KdNode::none) continue;
            } else {
                // All of a leaf's lines at once: they then arrive in
                // parallel, not one miss after another as the test walks them.
                prefetch_lines(leaves_.pack(node.offset()), packs_for(node.count()) * sizeof(TrianglePack));
                if constexpr (!Alone) return true;
                if (test_leaf(walk, node, count)) return false;
            }
            if (!pop(walk)) return false;
        }
    }

private:
    /// `Walk::index` of a ray that misses the root cell (no node has it:
    /// indices are below 2^30, and `none` is the root's).
    static constexpr std::uint32_t missed = ~0u;
    static_assert(KdNode::max_index < missed);

    /// Tests a leaf; true if the walk is over (an any-hit walk's hit).
    template <bool AnyHit, class Count>
    [[gnu::always_inline]] bool test_leaf(Walk<AnyHit>& walk, const KdNode& leaf, Count& count) const {
        if constexpr (AnyHit)
            return walk.found = leaves_.template any<Kernel>(walk.kernel_ray, leaf.offset(), leaf.count(),
                                                             walk.ray_tmin, walk.best.t, count);
        else
            leaves_.template closest<Kernel>(walk.kernel_ray, leaf.offset(), leaf.count(), walk.ray_tmin,
                                             walk.best, count);
        return false;
    }

    /// Takes the next cell from the stack that may still hold a hit; false
    /// if none is left.
    template <bool AnyHit>
    [[gnu::always_inline]] static bool pop(Walk<AnyHit>& walk) {
        do {
            if (walk.top == 0) return false;
            --walk.top;
            walk.index = walk.stack[walk.top].node;
            walk.tmin = walk.stack[walk.top].tmin;
            walk.tmax = walk.stack[walk.top].tmax;
        } while (walk.tmin > walk.limit());
        return true;
    }

    KdTreeData data_;  ///< leaves point into `leaves_`; `prims` keeps the build's order
    /// Each leaf's triangles, a copy per reference: a triangle in several
    /// leaves is stored in each, which costs memory but lets a leaf be read
    /// in one run (PERFORMANCE.md).
    LeafTriangles leaves_;
    int in_flight_;
};

}  // namespace raybench
