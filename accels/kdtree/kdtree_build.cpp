// The `kdtree:` parameters, the choice of builder, and the statistics every
// kd-tree reports whichever builder made it.
#include <algorithm>

#include "accels/kdtree/builder.h"

namespace raybench {

std::vector<ParamInfo> kdtree_params() {
    using N = ParamInfo::Number;
    return {
        {"split", "sah",
         "spatial = middle of the longest axis, median = object median (std::nth_element), mom = the same "
         "median by median-of-medians selection, sah = Wald & Havran 2006 (perfect splits, O(N log N)), "
         "sah-binned = the same SAH at binned candidate planes (Shevtsov et al. 2007)",
         {"spatial", "median", "mom", "sah", "sah-binned"}},
        kernel_param(),
        {"leaf", "8", "spatial/median/mom: largest leaf before a split is forced", {}, N::integer, 1, 1 << 20},
        {"depth", "0", "maximum depth, 0 = 8 + 1.3 log2(N)", {}, N::integer, 0, kd_depth_limit},
        {"ct", "40", "sah, sah-binned: cost of a traversal step K_T (against K_I for a pack of four triangles)", {},
         N::real, 0, 1e6},
        {"ci", "20", "sah, sah-binned: cost of a leaf's triangle test K_I, per pack of four", {}, N::real, 1e-6, 1e6},
        {"empty", "0.8", "sah, sah-binned: factor lambda on the cost of a split with an empty side", {}, N::real, 0, 1},
        {"bins", "32",
         "sah-binned: equal slices per axis (at most one per triangle of the cell), whose boundaries are the "
         "candidate planes",
         {}, N::integer, 2, 1024},
        {"sweep", "0", "sah-binned: cells of at most this many triangles try every plane the exact sweep tries", {},
         N::integer, 0, 4096},
        in_flight_param(),
    };
}

KdBuildParams kdtree_build_params(const Spec& spec) {
    KdBuildParams p;
    const std::string& split = spec.get("split");
    p.split = split == "spatial" ? KdSplit::spatial
              : split == "median" ? KdSplit::median
              : split == "mom"    ? KdSplit::mom
              : split == "sah"    ? KdSplit::sah
                                  : KdSplit::sah_binned;
    p.leaf_size = std::uint32_t(spec.get_int("leaf"));
    p.max_depth = int(spec.get_int("depth"));
    p.traversal_cost = spec.get_real("ct");
    p.intersection_cost = spec.get_real("ci");
    p.empty_factor = spec.get_real("empty");
    p.bins = std::uint32_t(spec.get_int("bins"));
    p.sweep_below = std::uint32_t(spec.get_int("sweep"));
    p.block = leaf_block(spec.kernel());
    return p;
}

namespace {

/// The tree's cells, empty leaves that are not stored included: `nodes` and
/// `leaves` count the full binary tree the builder made.
struct StatsWalk {
    const KdTreeData& tree;
    const KdBuildParams& params;
    BuildStats& stats;
    double cost = 0;  ///< sum of K_T A(inner) + K_I |leaf| A(leaf)

    void visit(std::uint32_t index, const AABB& cell, std::size_t depth) {
        ++stats.nodes;
        stats.max_depth = std::max(stats.max_depth, depth);
        if (depth > 0 && index == KdNode::none) {  // an empty child (the root, node 0, is no child)
            ++stats.leaves;
            return;
        }
        const KdNode node = tree.nodes[index];
        const double area = cell.half_area();
        if (node.is_leaf()) {
            ++stats.leaves;
            stats.triangle_references += node.count();
            cost += params.intersection_cost * node.count() * area;
            return;
        }
        cost += params.traversal_cost * area;
        AABB below = cell, above = cell;
        below.hi[node.axis()] = above.lo[node.axis()] = node.split();
        visit(node.below_child(index), below, depth + 1);
        visit(node.above_child(), above, depth + 1);
    }
};

}  // namespace

KdTreeData build_kdtree(const Mesh& mesh, const KdBuildParams& params) {
    KdTreeData tree = params.split == KdSplit::sah          ? build_sah(mesh, params)
                      : params.split == KdSplit::sah_binned ? build_binned_sah(mesh, params)
                                                            : build_spatial_median(mesh, params);
    BuildStats& s = tree.stats;
    s.structure_bytes = tree.nodes.size() * sizeof(KdNode) + tree.prims.size() * sizeof(std::uint32_t);
    s.degenerate_triangles = mesh.degenerate_count();
    StatsWalk walk{tree, params, s};
    walk.visit(0, tree.bounds, 0);
    // The expected cost of a random ray through the root cell (no empty-space
    // factor): the sum over nodes weighted by area relative to the root's.
    const double root_area = tree.bounds.half_area();
    s.sah_cost = root_area > 0 ? walk.cost / root_area : 0;
    return tree;
}

}  // namespace raybench
