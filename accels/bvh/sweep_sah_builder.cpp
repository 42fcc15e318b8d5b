// Full-sweep SAH (MacDonald & Booth 1990; Wald 2007 section 2): every cut
// between consecutive centroids on every axis is a candidate. Each axis is
// sorted once; a split then partitions the other two orders stably, so they
// stay sorted and a level costs O(N) instead of a sort per node.
#include <limits>
#include <numeric>

#include "accels/bvh/top_down.h"

namespace raybench {
namespace {

class SweepSahSplitter {
public:
    SweepSahSplitter(std::vector<PrimRef>& refs, std::uint32_t block)
        : refs_(refs), original_(refs), block_(block), is_left_(refs.size()), scratch_(refs.size()),
          right_area_(refs.size()) {
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<std::uint32_t>& order = sorted_[axis];
            order.resize(refs.size());
            std::iota(order.begin(), order.end(), 0u);
            // Ties by id, so the order (and the tree) does not depend on the sort.
            std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
                const float cx = original_[x].centroid(axis), cy = original_[y].centroid(axis);
                return cx < cy || (cx == cy && original_[x].id < original_[y].id);
            });
        }
    }

    std::optional<bvh_build::Cut> split(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b,
                                        bool may_stop) {
        float best_cost = std::numeric_limits<float>::infinity();
        int best_axis = 0;
        std::uint32_t best_cut = begin + 1;
        for (int axis = 0; axis < 3; ++axis) {
            const std::vector<std::uint32_t>& order = sorted_[axis];
            // right_area_[i] = half-area of the primitives [i, end) in this order.
            AABB right;
            for (std::uint32_t i = end - 1; i > begin; --i) {
                right.extend(original_[order[i]].bounds);
                right_area_[i] = right.half_area();
            }
            AABB left;
            for (std::uint32_t i = begin + 1; i < end; ++i) {
                left.extend(original_[order[i - 1]].bounds);
                const float cost = left.half_area() * bvh_build::leaf_blocks(i - begin, block_) +
                                   right_area_[i] * bvh_build::leaf_blocks(end - i, block_);
                if (cost < best_cost) best_cost = cost, best_axis = axis, best_cut = i;
            }
        }
        if (may_stop &&
            bvh_build::leaf_is_cheaper(b.bounds.half_area(), best_cost, bvh_build::leaf_blocks(end - begin, block_)))
            return std::nullopt;
        return bvh_build::Cut{best_cut, split_at(best_axis, begin, best_cut, end)};
    }

    std::uint32_t median(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b) {
        const std::uint32_t cut = begin + (end - begin) / 2;
        split_at(max_axis(b.centroids.extent()), begin, cut, end);
        return cut;
    }

private:
    /// Sends the first `cut - begin` primitives in `axis` order left: the two
    /// other orders are partitioned stably, and refs[begin, end) is rewritten
    /// in `axis` order so the builder sees the same sets. Returns the bounds
    /// of the two sides.
    std::array<bvh_build::NodeBounds, 2> split_at(int axis, std::uint32_t begin, std::uint32_t cut, std::uint32_t end) {
        const std::vector<std::uint32_t>& by_axis = sorted_[axis];
        for (std::uint32_t i = begin; i < end; ++i) is_left_[by_axis[i]] = i < cut;
        for (int other = 0; other < 3; ++other) {
            if (other == axis) continue;
            std::vector<std::uint32_t>& order = sorted_[other];
            std::uint32_t left = begin, right = cut;
            for (std::uint32_t i = begin; i < end; ++i)
                scratch_[is_left_[order[i]] ? left++ : right++] = order[i];
            std::copy(scratch_.begin() + begin, scratch_.begin() + end, order.begin() + begin);
        }
        bvh_build::BoundsInLanes sides[2];
        for (std::uint32_t i = begin; i < end; ++i) {
            const bvh_build::PrimRefLanes r(original_[by_axis[i]]);
            r.store(refs_[i]);
            sides[i >= cut].add(r);
        }
        return {sides[0].node_bounds(), sides[1].node_bounds()};
    }

    std::vector<PrimRef>& refs_;
    const std::vector<PrimRef> original_;
    const std::uint32_t block_;
    std::vector<std::uint32_t> sorted_[3];  ///< indices into original_, per axis
    std::vector<std::uint8_t> is_left_;
    std::vector<std::uint32_t> scratch_;
    std::vector<float> right_area_;
};

}  // namespace

BuiltTree build_sweep_sah_bvh(std::vector<PrimRef> refs, const BuildParams& params) {
    SweepSahSplitter splitter(refs, params.block);
    return bvh_build::build_top_down(refs, params, splitter);
}

}  // namespace raybench
