// The kd-tree SAH of sah_builder.cpp with binned candidate planes, after
// Shevtsov, Soupikov & Kapustin 2007 ("Highly parallel fast kd-tree
// construction for interactive ray tracing of dynamic scenes", min-max
// binning): per axis, the cell is cut into `bins` equal slices (no more than
// it has triangles: a small cell has few planes worth trying, and the slices
// cost time per cell), and one pass over the cell's triangles counts, per
// slice, the parts that start in it and those that end in it; a prefix sum
// then gives the triangles on each side of every boundary between slices,
// which are the candidate planes. No sorting, so a node costs O(N + bins) and
// the build O(N log N).
//
// Everything else is the exact builder's (sah.h): each triangle reference
// carries the bounds of its part inside the cell (perfect splits), planes are
// priced by the same cost and ties broken the same way, and the references
// are partitioned exactly against the chosen plane: to one side when the part
// ends at or before it or starts at or after it, else clipped to each child.
// The counts are exact too (slice k is [edge k, edge k+1) for starts and
// (edge k, edge k+1] for ends, found by a guess corrected against the edges'
// floats), so each candidate costs what the exact sweep would price it at.
//
// Small cells are cheap to sweep exactly: a cell of at most `sweep`
// triangles tries its triangles' bounds instead of the slices' boundaries,
// every plane the exact sweep tries, and picks the same one (the hybrid of
// Popov et al. 2006, "Experiences with streaming construction of SAH
// kd-trees", which bins only the large nodes).
//
// The recursion and its parallel build: top_down.h.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>

#include "accels/kdtree/builder.h"
#include "accels/kdtree/sah.h"
#include "accels/kdtree/top_down.h"

namespace raybench {
namespace {

/// A triangle in a cell: the bounds of its part inside the cell.
struct Ref {
    AABB bounds;
    std::uint32_t prim;
};

/// One axis' candidate planes and counts. `edges` runs from -inf to +inf with
/// the candidate positions, non-decreasing, in between: slice k lies between
/// edges k and k+1.
class AxisBins {
public:
    /// Equal slices of [lo, hi].
    void uniform(float lo, float hi, std::uint32_t bins) {
        if (!(hi > lo)) bins = 1;  // a flat cell: no plane inside it
        edges_.resize(bins + 1);
        edges_.front() = -INFINITY;
        edges_.back() = INFINITY;
        const double step = (double(hi) - lo) / bins;
        for (std::uint32_t i = 1; i < bins; ++i) edges_[i] = float(lo + step * i);
        lo_ = lo;
        scale_ = float(bins) / (hi - lo);
        if (!std::isfinite(scale_)) scale_ = 0;  // a flat or tiny cell: the walk below finds the slice
        reset_counts();
    }
    /// Counts a part spanning [lo, hi] on this axis (inside the cell).
    void add(float lo, float hi) {
        const std::size_t first = slice_of_start(lo);
        ++slices_[first].starts;
        ++slices_[slice_of_end(hi)].ends;
        if (lo == hi && lo == edges_[first]) ++slices_[first].planar;
    }

    /// Adds the counts of `b`, which has the same slices.
    void merge(const AxisBins& b) {
        for (std::size_t i = 0; i < slices_.size(); ++i) {
            slices_[i].starts += b.slices_[i].starts;
            slices_[i].ends += b.slices_[i].ends;
            slices_[i].planar += b.slices_[i].planar;
        }
    }

    /// Offers the distinct edges as planes: below one the parts that start
    /// before it, above it those that end after it, and those lying in it.
    /// Between two edges with only empty slices between them the counts are
    /// the same, so the cost is linear in the position and the cheaper end
    /// is an edge of a non-empty slice: only those are offered.
    void offer_planes(const SahCost::CellPrices& prices, int axis, std::size_t n, Plane& best) const {
        std::size_t n_left = 0, n_right = n;
        for (std::size_t i = 1; i < slices_.size(); ++i) {
            const Slice& below = slices_[i - 1];
            n_left += below.starts;
            n_right -= below.ends;
            if ((below.is_empty() && slices_[i].is_empty()) || !(edges_[i] < edges_[i + 1])) continue;
            prices.offer(axis, edges_[i], n_left, n_right, slices_[i].planar, best);
        }
    }

private:
    struct Slice {
        std::uint32_t starts, ends, planar;  ///< planar: parts lying in the slice's lower edge
        bool is_empty() const { return (starts | ends) == 0; }  // a planar part also starts here
    };

    void reset_counts() {
        slices_.assign(edges_.size() - 1, Slice{0, 0, 0});
        last_slice_ = float(slices_.size() - 1);
    }
    /// Any slice: the two functions below walk from it to the right one.
    std::size_t guess(float x) const {
        // x >= lo_: never negative, so the int conversion (one instruction,
        // where one to size_t takes a branch and two) is exact.
        return std::size_t(int(std::min((x - lo_) * scale_, last_slice_)));
    }
    /// The k with edge k <= x < edge k+1.
    std::size_t slice_of_start(float x) const {
        std::size_t k = guess(x);
        while (x < edges_[k]) --k;
        while (x >= edges_[k + 1]) ++k;
        return k;
    }
    /// The k with edge k < x <= edge k+1.
    std::size_t slice_of_end(float x) const {
        std::size_t k = guess(x);
        while (x <= edges_[k]) --k;
        while (x > edges_[k + 1]) ++k;
        return k;
    }

    std::vector<float> edges_;
    std::vector<Slice> slices_;
    float lo_ = 0, scale_ = 0;  ///< uniform slices: edge i is about lo + i / scale
    float last_slice_ = 0;
};

class BinnedSahSplitter {
public:
    using Cell = std::vector<Ref>;
    struct Scratch {
        std::array<AxisBins, 3> bins;    ///< of find_plane
        std::vector<float> lo, hi;       ///< of offer_every_bound: one axis' bounds
        std::vector<std::uint32_t> leaf;
    };

    BinnedSahSplitter(const Mesh& mesh, const KdBuildParams& params) : mesh_(mesh), params_(params), cost_(params) {}

    Scratch scratch() const { return {}; }
    std::size_t size(const Cell& refs) const { return refs.size(); }

    bool split(const Cell& refs, const AABB& cell, KdChildren<Cell>& c, Scratch& s) const {
        if (!(cell.half_area() > 0)) return false;
        const Plane plane = find_plane(refs, cell, s);
        if (!(plane.cost < cost_.leaf(refs.size()))) return false;
        c.axis = plane.axis;
        c.pos = plane.pos;
        partition(refs, plane, cell, c.below, c.above);
        return true;
    }

    void leaf(const Cell& refs, Scratch& s, KdTreeWriter& out) const {
        s.leaf.clear();
        for (const Ref& r : refs) s.leaf.push_back(r.prim);
        std::sort(s.leaf.begin(), s.leaf.end());
        out.leaf(s.leaf);
    }

private:
    Plane find_plane(std::span<const Ref> refs, const AABB& cell, Scratch& s) const {
        Plane best;
        const SahCost::CellPrices prices = cost_.prices(cell);
        if (refs.size() <= params_.sweep_below) {
            for (int a = 0; a < 3; ++a) offer_every_bound(refs, prices, a, s, best);
            return best;
        }
        // A task's cell is counted in parallel, into bins of its own: a
        // Scratch holds nothing across a call into TBB (top_down.h).
        const bool parallel = refs.size() >= params_.task_size;
        std::array<AxisBins, 3> own;
        std::array<AxisBins, 3>& bins = parallel ? own : s.bins;
        const std::uint32_t slices = std::uint32_t(std::clamp<std::size_t>(refs.size(), 4, params_.bins));
        for (int a = 0; a < 3; ++a) bins[a].uniform(cell.lo[a], cell.hi[a], slices);
        if (!parallel) {
            count(refs, bins);
        } else {
            // Chunks counted into copies of the empty bins, then summed.
            bins = tbb::parallel_deterministic_reduce(
                tbb::blocked_range<std::size_t>(0, refs.size(), chunk), bins,
                [&](const tbb::blocked_range<std::size_t>& r, std::array<AxisBins, 3> part) {
                    count(refs.subspan(r.begin(), r.size()), part);
                    return part;
                },
                [](std::array<AxisBins, 3> x, const std::array<AxisBins, 3>& y) {
                    for (int a = 0; a < 3; ++a) x[a].merge(y[a]);
                    return x;
                });
        }
        for (int a = 0; a < 3; ++a) bins[a].offer_planes(prices, a, refs.size(), best);
        return best;
    }

    static void count(std::span<const Ref> refs, std::array<AxisBins, 3>& bins) {
        for (const Ref& r : refs) {  // the axes by name: Vec3's operator[] is a chain of selects
            bins[0].add(r.bounds.lo.x, r.bounds.hi.x);
            bins[1].add(r.bounds.lo.y, r.bounds.hi.y);
            bins[2].add(r.bounds.lo.z, r.bounds.hi.z);
        }
    }

    /// The exact sweep's candidates on one axis, each part's bounds, counted
    /// by comparing with every part: O(n^2), but branch-free loops over two
    /// arrays that the compiler vectorises, cheaper for a small cell than
    /// sorting. The order of the offers does not matter: the lowest (cost,
    /// position) wins whatever the order.
    static void offer_every_bound(std::span<const Ref> refs, const SahCost::CellPrices& prices, int axis, Scratch& s,
                                  Plane& best) {
        s.lo.clear();
        s.hi.clear();
        for (const Ref& r : refs) {
            s.lo.push_back(r.bounds.lo[axis]);
            s.hi.push_back(r.bounds.hi[axis]);
        }
        const std::size_t n = refs.size();
        const float* lo = s.lo.data();
        const float* hi = s.hi.data();
        for (const std::vector<float>* bounds : {&s.lo, &s.hi})
            for (const float pos : *bounds) {
                std::size_t n_left = 0, n_right = 0, planar = 0;
                for (std::size_t i = 0; i < n; ++i) {
                    n_left += lo[i] < pos;
                    n_right += hi[i] > pos;
                    planar += (lo[i] == pos) & (hi[i] == pos);
                }
                prices.offer(axis, pos + 0.0f, n_left, n_right, planar, best);  // -0 + 0 = +0, as the sweep's events
            }
    }

    /// The exact builder's classification (its Algorithm 5), on the bounds.
    void partition(std::span<const Ref> refs, const Plane& plane, const AABB& cell, std::vector<Ref>& left,
                   std::vector<Ref>& right) const {
        left.clear();
        right.clear();
        if (refs.size() >= params_.task_size) {
            // A task's cell: chunks partitioned in parallel (clipping is the
            // cost), then joined in their order.
            const std::size_t chunks = (refs.size() + chunk - 1) / chunk;
            std::vector<std::array<std::vector<Ref>, 2>> parts(chunks);
            tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t i) {
                const std::span<const Ref> mine = refs.subspan(i * chunk, std::min(chunk, refs.size() - i * chunk));
                // A side takes each ref at most once.
                for (std::vector<Ref>& side : parts[i]) side.reserve(mine.size());
                partition_serial(mine, plane, cell, parts[i][0], parts[i][1]);
            });
            // Sized once: grown by doubling, a side of a large cell is copied
            // again and again, each time into pages the kernel must clear.
            std::size_t sizes[2] = {0, 0};
            for (const std::array<std::vector<Ref>, 2>& part : parts)
                for (int side = 0; side < 2; ++side) sizes[side] += part[side].size();
            left.reserve(sizes[0]);
            right.reserve(sizes[1]);
            for (const std::array<std::vector<Ref>, 2>& part : parts) {
                left.insert(left.end(), part[0].begin(), part[0].end());
                right.insert(right.end(), part[1].begin(), part[1].end());
            }
        } else {
            partition_serial(refs, plane, cell, left, right);
        }
    }

    void partition_serial(std::span<const Ref> refs, const Plane& plane, const AABB& cell, std::vector<Ref>& left,
                          std::vector<Ref>& right) const {
        const int a = plane.axis;
        const float s = plane.pos;
        for (const Ref& r : refs) {
            const float lo = r.bounds.lo[a], hi = r.bounds.hi[a];
            if (lo == hi ? lo < s || (lo == s && plane.planar_side == Side::left) : hi <= s) {
                left.push_back(r);
            } else if (lo >= s) {
                right.push_back(r);
            } else {
                const std::array<AABB, 2> parts = clipped_halves(mesh_.triangle(r.prim), cell, a, s);
                if (!parts[0].is_empty()) left.push_back({parts[0], r.prim});
                if (!parts[1].is_empty()) right.push_back({parts[1], r.prim});
            }
        }
    }

    /// The references a parallel chunk counts or partitions.
    static constexpr std::size_t chunk = 1024;

    const Mesh& mesh_;
    const KdBuildParams& params_;
    const SahCost cost_;
};

}  // namespace

KdTreeData build_binned_sah(const Mesh& mesh, const KdBuildParams& params) {
    const std::vector<std::uint32_t> prims = mesh.hittable_triangles();
    std::vector<Ref> root;
    root.reserve(prims.size());
    for (std::uint32_t p : prims) root.push_back({mesh.triangle(p).bounds(), p});
    const BinnedSahSplitter splitter(mesh, params);
    return build_kd_top_down(splitter, params, std::move(root), hittable_bounds(mesh, prims));
}

}  // namespace raybench
