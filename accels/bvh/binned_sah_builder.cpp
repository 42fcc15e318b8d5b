// Binned SAH, Wald 2007 ("On fast Construction of SAH-based Bounding Volume
// Hierarchies", section 3): the centroid bounds of a node are cut into `bins`
// equal slices per axis, the primitives are counted and bounded per slice in
// one pass, and the bins-1 planes between slices are the candidate splits.
#include <bit>
#include <cstring>
#include <limits>
#include <memory>

#include "accels/bvh/top_down.h"

namespace raybench {
namespace {

using bvh_build::corners;
using bvh_build::Lanes3;

class BinnedSahSplitter {
public:
    BinnedSahSplitter(std::vector<PrimRef>& refs, std::uint32_t bins, std::uint32_t block)
        : refs_(refs), bins_(bins), block_(block) {}

    std::optional<bvh_build::Cut> split(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b,
                                        bool may_stop) {
        const Binning binning(b.centroids, bins_);
        Bins bins(bins_);
        bvh_build::reduce_range(
            begin, end, bins, [&](std::uint32_t from, std::uint32_t to, Bins& into) { into.add(refs_, from, to, binning); },
            [](Bins x, const Bins& y) {
                x.merge(y);
                return x;
            });

        // The three axes' sweeps side by side, an axis a lane. Right to left
        // first: the side right of plane i holds bins [i, bins). An empty
        // side's area is never read.
        Lanes3 right_area[max_bins];
        Counts right_count[max_bins];
        Bin right[3] = {Bin::empty(), Bin::empty(), Bin::empty()};
        Counts count = {};
        for (std::uint32_t i = bins_ - 1; i > 0; --i) {
            for (int a = 0; a < 3; ++a) right[a].extend(bins.axis[a][i]);
            count += bins.count_at(i);
            right_area[i] = half_areas(right);
            right_count[i] = count;
        }
        // Left to right, each lane keeping its first cheapest plane.
        const float inf = std::numeric_limits<float>::infinity();
        const Counts splittable = {-binning.can_split(0), -binning.can_split(1), -binning.can_split(2), 0};
        Bin left[3] = {Bin::empty(), Bin::empty(), Bin::empty()};
        Lanes3 lane_cost = {inf, inf, inf, inf};
        Counts lane_bin = {};
        count = Counts{};
        for (std::uint32_t i = 1; i < bins_; ++i) {
            for (int a = 0; a < 3; ++a) left[a].extend(bins.axis[a][i - 1]);
            count += bins.count_at(i - 1);
            const Lanes3 cost = half_areas(left) * blocks(count) + right_area[i] * blocks(right_count[i]);
            const Counts better = splittable & (count != 0) & (right_count[i] != 0) & (cost < lane_cost);
            lane_cost = better ? cost : lane_cost;
            lane_bin = better ? Counts{} + std::int32_t(i) : lane_bin;
        }
        // The first axis of the cheapest: the order of a sweep axis by axis.
        float best_cost = inf;
        int best_axis = -1;
        std::uint32_t best_bin = 0;
        for (int a = 0; a < 3; ++a)
            if (lane_cost[a] < best_cost) best_cost = lane_cost[a], best_axis = a, best_bin = std::uint32_t(lane_bin[a]);
        if (best_axis < 0) return std::nullopt;  // all centroids coincide
        if (may_stop &&
            bvh_build::leaf_is_cheaper(b.bounds.half_area(), best_cost, bvh_build::leaf_blocks(end - begin, block_)))
            return std::nullopt;

        // std::partition's swaps, so the same order, gathering each side's
        // bounds on the way.
        const auto goes_left = [&](const PrimRef& r) { return binning.bin_of(r, best_axis) < best_bin; };
        bvh_build::BoundsInLanes sides[2];
        PrimRef *first = refs_.data() + begin, *last = refs_.data() + end;
        while (true) {
            while (first != last && goes_left(*first)) sides[0].add(*first++);
            while (first != last && !goes_left(*(last - 1))) sides[1].add(*--last);
            if (first == last) break;
            const bvh_build::PrimRefLanes left(*(last - 1)), right(*first);
            left.store(*first++);
            right.store(*--last);
            sides[0].add(left);
            sides[1].add(right);
        }
        return bvh_build::Cut{std::uint32_t(first - refs_.data()),
                              std::array{sides[0].node_bounds(), sides[1].node_bounds()}};
    }

    std::uint32_t median(std::uint32_t begin, std::uint32_t end, const bvh_build::NodeBounds& b) {
        return bvh_build::median_partition(refs_, begin, end, b);
    }

private:
    static constexpr std::uint32_t max_bins = 256;  ///< bvh_params' bound on `bins`

    /// Primitive counts, an axis a lane.
    using Counts = LanesOf<4>::bits;

    /// bvh_build::leaf_blocks, lane by lane.
    Lanes3 blocks(Counts n) const {
        return __builtin_convertvector((n + std::int32_t(block_ - 1)) >> std::countr_zero(block_), Lanes3);
    }

    /// The box of a bin's primitives, in lanes; min and max as AABB::extend
    /// takes them, so the boxes and areas are those of the scalar AABB.
    struct Bin {
        Lanes3 lo, hi;

        static Bin empty() {
            const float inf = std::numeric_limits<float>::infinity();
            return {Lanes3{inf, inf, inf, 0}, Lanes3{-inf, -inf, -inf, 0}};
        }
        void extend(Lanes3 plo, Lanes3 phi) {
            lo = plo < lo ? plo : lo;
            hi = hi < phi ? phi : hi;
        }
        void extend(const Bin& b) { extend(b.lo, b.hi); }
    };

    /// The half areas of three boxes, one a lane: AABB::half_area's
    /// operations, on the three transposed into x, y and z lanes.
    static Lanes3 half_areas(const Bin (&box)[3]) {
        const Lanes3 e0 = box[0].hi - box[0].lo, e1 = box[1].hi - box[1].lo, e2 = box[2].hi - box[2].lo;
        const Lanes3 xy01 = __builtin_shufflevector(e0, e1, 0, 4, 1, 5), zw01 = __builtin_shufflevector(e0, e1, 2, 6, 3, 7);
        const Lanes3 x = __builtin_shufflevector(xy01, e2, 0, 1, 4, 7), y = __builtin_shufflevector(xy01, e2, 2, 3, 5, 7),
                     z = __builtin_shufflevector(zw01, e2, 0, 1, 6, 7);
        return x * y + y * z + z * x;
    }

    /// The map from a centroid to its bin (Wald 2007, eq. 1): the same
    /// expression, lane by lane, serves counting and partitioning, so both
    /// agree exactly.
    struct Binning {
        Lanes3 lo, scale;
        std::uint32_t last;
        Binning(const AABB& centroids, std::uint32_t bins) : last(bins - 1) {
            const Vec3f extent = centroids.extent();
            for (int a = 0; a < 3; ++a) {
                lo[a] = centroids.lo[a];
                // (1 - eps) keeps the largest centroid in the last bin.
                scale[a] = extent[a] > 0 ? float(bins) * (1 - 1e-6f) / extent[a] : 0.0f;
            }
            lo[3] = scale[3] = 0;
        }
        bool can_split(int axis) const { return scale[axis] > 0; }
        std::uint32_t bin_of(const PrimRef& r, int axis) const {
            return std::min(last, std::uint32_t((r.centroid(axis) - lo[axis]) * scale[axis]));
        }
        /// bin_of on all three axes at once.
        LanesOf<4>::bits bins_of(Lanes3 plo, Lanes3 phi) const {
            const Lanes3 centroid = (plo + phi) * 0.5f;
            const LanesOf<4>::bits bin = __builtin_convertvector((centroid - lo) * scale, LanesOf<4>::bits);
            const LanesOf<4>::bits top = LanesOf<4>::bits{} + std::int32_t(last);
            return bin < top ? bin : top;
        }
    };

    /// One node's bins, on the stack of the task splitting it: only the first
    /// `used` of each axis are set (the union leaves the rest unconstructed).
    struct Bins {
        std::uint32_t used;
        union {
            Bin axis[3][max_bins];
        };
        std::int32_t count[max_bins][4];  ///< per bin, an axis a lane (the fourth 0)

        explicit Bins(std::uint32_t bins) : used(bins) {
            for (auto& a : axis) std::uninitialized_fill_n(a, used, Bin::empty());
            std::fill_n(&count[0][0], 4 * used, 0);
        }
        Counts count_at(std::uint32_t i) const {
            Counts c;
            std::memcpy(&c, count[i], sizeof c);
            return c;
        }
        // The parallel binning copies them per chunk: the used bins only.
        Bins(const Bins& other) : used(other.used) { copy(other); }
        Bins& operator=(const Bins& other) {
            used = other.used;
            copy(other);
            return *this;
        }
        void add(std::span<const PrimRef> refs, std::uint32_t begin, std::uint32_t end, const Binning& binning) {
            for (std::uint32_t i = begin; i < end; ++i) {
                Lanes3 lo, hi;
                corners(refs[i], lo, hi);
                const LanesOf<4>::bits bin = binning.bins_of(lo, hi);
                for (int a = 0; a < 3; ++a) {
                    axis[a][bin[a]].extend(lo, hi);
                    ++count[bin[a]][a];
                }
            }
        }
        void merge(const Bins& other) {
            for (int a = 0; a < 3; ++a)
                for (std::uint32_t i = 0; i < used; ++i) {
                    axis[a][i].extend(other.axis[a][i]);
                    count[i][a] += other.count[i][a];
                }
        }

    private:
        void copy(const Bins& other) {
            for (int a = 0; a < 3; ++a) std::uninitialized_copy_n(other.axis[a], used, axis[a]);
            std::copy_n(&other.count[0][0], 4 * used, &count[0][0]);
        }
    };

    std::vector<PrimRef>& refs_;
    const std::uint32_t bins_, block_;
};

}  // namespace

BuiltTree build_binned_sah_bvh(std::vector<PrimRef> refs, const BuildParams& params) {
    BinnedSahSplitter splitter(refs, params.bins, params.block);
    return bvh_build::build_top_down(refs, params, splitter);
}

}  // namespace raybench
