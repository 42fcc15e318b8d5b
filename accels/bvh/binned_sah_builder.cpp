// Binned SAH, Wald 2007 ("On fast Construction of SAH-based Bounding Volume
// Hierarchies", section 3): the centroid bounds of a node are cut into `bins`
// equal slices per axis, the primitives are counted and bounded per slice in
// one pass, and the bins-1 planes between slices are the candidate splits.
#include <limits>

#include "accels/bvh/top_down.h"

namespace raybench {
namespace {

class BinnedSahSplitter {
public:
    BinnedSahSplitter(std::vector<PrimRef>& refs, std::uint32_t bins, std::uint32_t block)
        : refs_(refs), bins_(bins), block_(block), right_area_(bins), right_count_(bins) {
        for (auto& axis_bins : bin_) axis_bins.resize(bins);
    }

    std::optional<std::uint32_t> split(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b,
                                       bool may_stop) {
        const Binning binning(b.centroids, bins_);
        for (auto& axis_bins : bin_) std::fill(axis_bins.begin(), axis_bins.end(), Bin{});
        for (std::uint32_t i = begin; i < end; ++i)
            for (int axis = 0; axis < 3; ++axis) {
                Bin& bin = bin_[axis][binning.bin_of(refs_[i], axis)];
                bin.bounds.extend(refs_[i].bounds);
                ++bin.count;
            }

        float best_cost = std::numeric_limits<float>::infinity();
        int best_axis = -1;
        std::uint32_t best_bin = 0;
        for (int axis = 0; axis < 3; ++axis) {
            if (!binning.can_split(axis)) continue;
            // Right to left: the side right of plane i holds bins [i, bins).
            AABB right;
            std::uint32_t count = 0;
            for (std::uint32_t i = bins_ - 1; i > 0; --i) {
                right.extend(bin_[axis][i].bounds);
                count += bin_[axis][i].count;
                right_area_[i] = right.half_area();
                right_count_[i] = count;
            }
            AABB left;
            count = 0;
            for (std::uint32_t i = 1; i < bins_; ++i) {
                left.extend(bin_[axis][i - 1].bounds);
                count += bin_[axis][i - 1].count;
                if (count == 0 || right_count_[i] == 0) continue;
                const float cost = left.half_area() * bvh_build::leaf_blocks(count, block_) +
                                   right_area_[i] * bvh_build::leaf_blocks(right_count_[i], block_);
                if (cost < best_cost) best_cost = cost, best_axis = axis, best_bin = i;
            }
        }
        if (best_axis < 0) return std::nullopt;  // all centroids coincide
        if (may_stop &&
            bvh_build::leaf_is_cheaper(b.bounds.half_area(), best_cost, bvh_build::leaf_blocks(end - begin, block_)))
            return std::nullopt;

        const auto cut = std::partition(refs_.begin() + begin, refs_.begin() + end, [&](const PrimRef& r) {
            return binning.bin_of(r, best_axis) < best_bin;
        });
        return std::uint32_t(cut - refs_.begin());
    }

    std::uint32_t median(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b) {
        return bvh_build::median_partition(refs_, begin, end, b);
    }

private:
    struct Bin {
        AABB bounds;
        std::uint32_t count = 0;
    };

    /// The map from a centroid to its bin (Wald 2007, eq. 1): the same
    /// expression serves counting and partitioning, so both agree exactly.
    struct Binning {
        Vec3f lo, scale;
        std::uint32_t last;
        Binning(const AABB& centroids, std::uint32_t bins) : lo(centroids.lo), last(bins - 1) {
            const Vec3f extent = centroids.extent();
            // (1 - eps) keeps the largest centroid in the last bin.
            for (int a = 0; a < 3; ++a) scale[a] = extent[a] > 0 ? float(bins) * (1 - 1e-6f) / extent[a] : 0.0f;
        }
        bool can_split(int axis) const { return scale[axis] > 0; }
        std::uint32_t bin_of(const PrimRef& r, int axis) const {
            return std::min(last, std::uint32_t((r.centroid(axis) - lo[axis]) * scale[axis]));
        }
    };

    std::vector<PrimRef>& refs_;
    std::uint32_t bins_, block_;
    std::vector<Bin> bin_[3];
    std::vector<float> right_area_;
    std::vector<std::uint32_t> right_count_;
};

}  // namespace

BuiltTree build_binned_sah_bvh(std::vector<PrimRef> refs, const BuildParams& params) {
    BinnedSahSplitter splitter(refs, params.bins, params.block);
    return bvh_build::build_top_down(refs, params, splitter);
}

}  // namespace raybench
