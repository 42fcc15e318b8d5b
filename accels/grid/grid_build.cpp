// Construction of the uniform grid: the cell layout (a fixed resolution or
// Cleary et al.'s density rule) and the cell contents, in two passes over the
// triangles as in Lagae & Dutré 2008 (the first in parallel).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include <tbb/parallel_for.h>

#include "accels/core/memory_budget.h"
#include "accels/grid/grid_cells.h"
#include "accels/grid/triangle_box_overlap.h"

namespace raybench {

std::vector<ParamInfo> grid_param_info() {
    return {
        {"res", "auto",
         "cells along the longest axis of the bounds (the other axes in proportion, rounded up), or auto: "
         "lambda * triangles cells in the bounds' volume (Cleary et al.)",
         {"auto"}, ParamInfo::Number::integer, 1, 4096},
        {"lambda", "4", "cells per triangle for res=auto (halved until the triangles make at most 16 references each on average)", {}, ParamInfo::Number::real, 0.001, 1000},
        {"insert", "sat",
         "sat = a triangle goes into the cells it overlaps (exact separating-axis test), bbox = into every cell "
         "its bounding box overlaps",
         {"sat", "bbox"}},
        kernel_param(),
    };
}

GridParams grid_params(const Spec& spec) {
    GridParams p;
    p.res = spec.get("res") == "auto" ? 0 : spec.get_int("res");
    p.lambda = spec.get_real("lambda");
    p.insert = spec.get("insert") == "bbox" ? GridInsert::bbox : GridInsert::sat;
    return p;
}

namespace {

/// The cell side of Cleary et al.'s rule: `cells` cubes of side s fill the
/// bounds, s = cbrt(volume / cells). An axis thinner than s (a flat or almost
/// flat mesh) gets one cell, and the cells are spread over the other axes
/// instead: s = sqrt(area / cells), or the length itself when only one axis
/// is left. Marks those axes in `thin`; returns 0 when every axis is thin.
double density_side(const Vec3d& extent, double cells, std::array<bool, 3>& thin) {
    for (int a = 0; a < 3; ++a) thin[a] = extent[a] == 0;
    for (;;) {
        double measure = 1;
        int dims = 0;
        for (int a = 0; a < 3; ++a)
            if (!thin[a]) measure *= extent[a], ++dims;
        if (dims == 0) return 0;
        const double side = std::pow(measure / cells, 1.0 / dims);
        // Dropping an axis thinner than s makes s grow, so repeat until no
        // remaining axis is thinner (at most three rounds).
        bool changed = false;
        for (int a = 0; a < 3; ++a)
            if (!thin[a] && extent[a] < side) thin[a] = true, changed = true;
        if (!changed) return side;
    }
}

}  // namespace

GridLayout grid_layout(const AABB& bounds, std::size_t triangles, const GridParams& params) {
    GridLayout g;
    if (bounds.is_empty()) {
        g.bounds = {{0, 0, 0}, {0, 0, 0}};
        return g;
    }
    g.bounds = bounds;
    const Vec3d extent(bounds.extent());
    double n[3];
    if (params.res > 0) {
        const double longest = max_component(extent);
        for (int a = 0; a < 3; ++a)
            n[a] = longest == 0 ? 1 : std::max(1.0, std::ceil(double(params.res) * extent[a] / longest));
    } else {
        std::array<bool, 3> thin;
        const double side = density_side(extent, params.lambda * double(std::max<std::size_t>(triangles, 1)), thin);
        for (int a = 0; a < 3; ++a) n[a] = thin[a] ? 1 : std::max(1.0, std::ceil(extent[a] / side));
    }
    if (n[0] * n[1] * n[2] > double(max_grid_cells)) {
        std::ostringstream msg;
        msg << "grid: res=" << (params.res > 0 ? std::to_string(params.res) : "auto");
        if (params.res == 0) msg << " with lambda=" << params.lambda << " over " << triangles << " triangles";
        msg << " gives " << n[0] << " x " << n[1] << " x " << n[2] << " cells, more than the limit of "
            << max_grid_cells << "; use a smaller " << (params.res > 0 ? "'res'" : "'lambda' or a fixed 'res'");
        throw SpecError(msg.str());
    }
    for (int a = 0; a < 3; ++a) {
        g.cells[a] = std::uint32_t(n[a]);
        g.cell_size[a] = float(extent[a] / n[a]);
        g.inv_cell_size[a] = g.cell_size[a] > 0 ? 1.0f / g.cell_size[a] : 0.0f;
    }
    return g;
}

namespace {

/// Decides which cells a triangle goes into.
///
/// Every cell is enlarged by `margin` on all sides before the test. The
/// traversal decides in float which cell a point of the ray is in (the
/// boundary crossings lo + k * size and the ray's t there are rounded), and a
/// hit only ends the walk once the cell it was found in is known to contain
/// it. A triangle that touches a cell only within rounding distance of its
/// boundary must therefore be in both neighbours: left out of the one the
/// traversal rounds the hit into, it is a leak. The margin is 2^-18 of the
/// largest coordinate (32 float ulps: far more than the few ulps the
/// traversal's arithmetic can be off by) plus 2^-16 of a cell, and costs a
/// reference only for triangles that come that close to a boundary.
class CellAssigner {
public:
    CellAssigner(const GridLayout& g, GridInsert insert) : g_(g), insert_(insert) {
        const Vec3d lo(g.bounds.lo), hi(g.bounds.hi);
        const double magnitude = max_component(max(abs(lo), abs(hi)));
        margin_ = std::ldexp(magnitude, -18) + std::ldexp(double(max_component(g.cell_size)), -16);
    }

    /// Cells first[a]..last[a] along each axis.
    struct CellRange {
        std::uint32_t first[3], last[3];

        std::uint64_t cells() const {
            return std::uint64_t(last[0] - first[0] + 1) * (last[1] - first[1] + 1) * (last[2] - first[2] + 1);
        }
        /// Axes along which the range is more than one cell thick.
        int spanned() const { return (last[0] > first[0]) + (last[1] > first[1]) + (last[2] > first[2]); }
    };

    /// The cells `tri`'s bounding box (enlarged by the margin) overlaps:
    /// every one of them with insert=bbox, the candidates with insert=sat.
    CellRange range(const Triangle& tri) const {
        const AABB tb = tri.bounds();
        CellRange range;
        for (int a = 0; a < 3; ++a) {
            range.first[a] = cell_of(tb.lo[a] - margin_, a);
            range.last[a] = cell_of(tb.hi[a] + margin_, a);
        }
        return range;
    }

    /// Calls `f(cell)` once for every cell `tri` goes into.
    template <class F>
    void for_each_cell(const Triangle& tri, F&& f) const {
        const CellRange range = this->range(tri);
        // When the range is one cell thick along two axes, the (connected)
        // triangle meets every cell of the remaining column: the exact test
        // would accept them all.
        if (insert_ == GridInsert::sat && range.spanned() >= 2) {
            visit_overlapped(Vec3d(tri.p0), Vec3d(tri.p1), Vec3d(tri.p2), range, f);
            return;
        }
        for (std::uint32_t z = range.first[2]; z <= range.last[2]; ++z)
            for (std::uint32_t y = range.first[1]; y <= range.last[1]; ++y)
                for (std::uint32_t x = range.first[0]; x <= range.last[0]; ++x) f(g_.index(x, y, z));
    }

private:
    /// The cells of `range` the triangle overlaps, by halving the range
    /// along its longest axis and dropping a half the triangle misses. A long thin triangle's bounding box holds far more
    /// cells than it meets; testing each of them made the build quadratic.
    /// A half is tested enlarged by a second margin, so that rounding in the
    /// test on a bigger box can never drop a cell the per-cell test accepts.
    template <class F>
    void visit_overlapped(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const CellRange& range, F& f) const {
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (range.last[a] - range.first[a] > range.last[axis] - range.first[axis]) axis = a;
        if (range.first[axis] == range.last[axis]) {
            const std::uint32_t x = range.first[0], y = range.first[1], z = range.first[2];
            if (triangle_box_overlap(p0, p1, p2, cell_box(x, y, z))) f(g_.index(x, y, z));
            return;
        }
        AABBT<double> box = range_box(range);
        for (int a = 0; a < 3; ++a) box.lo[a] -= margin_, box.hi[a] += margin_;
        if (!triangle_box_overlap(p0, p1, p2, box)) return;
        const std::uint32_t middle = range.first[axis] + (range.last[axis] - range.first[axis]) / 2;
        CellRange low = range, high = range;
        low.last[axis] = middle;
        high.first[axis] = middle + 1;
        visit_overlapped(p0, p1, p2, low, f);
        visit_overlapped(p0, p1, p2, high, f);
    }

    /// The cell holding coordinate `c` along `axis`, clamped to the grid.
    std::uint32_t cell_of(double c, int axis) const {
        const double size = g_.cell_size[axis];
        if (size == 0) return 0;
        const double k = std::floor((c - double(g_.bounds.lo[axis])) / size);
        return std::uint32_t(std::clamp(k, 0.0, double(g_.cells[axis] - 1)));
    }

    /// The cells of `range` as one box, each side enlarged by the margin.
    AABBT<double> range_box(const CellRange& range) const {
        AABBT<double> box;
        for (int a = 0; a < 3; ++a) {
            const double lo = double(g_.bounds.lo[a]), size = double(g_.cell_size[a]);
            box.lo[a] = lo + range.first[a] * size - margin_;
            box.hi[a] = lo + (range.last[a] + 1) * size + margin_;
        }
        return box;
    }
    AABBT<double> cell_box(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
        return range_box({{x, y, z}, {x, y, z}});
    }

    const GridLayout& g_;
    GridInsert insert_;
    double margin_;
};

}  // namespace

double least_grid_references(const Mesh& mesh, const std::vector<std::uint32_t>& ids, const GridLayout& g,
                              GridInsert insert) {
    const CellAssigner assign(g, insert);
    double total = 0;
    for (std::uint32_t id : ids) {
        const Triangle tri = mesh.triangle(id);
        if (insert == GridInsert::bbox) {
            total += double(assign.range(tri).cells());
            continue;
        }
        // The cells a triangle meets, projected onto an axis plane, cover
        // its projection there, so it meets at least (projected area) /
        // (cell face area) of them.
        const Vec3d normal = cross(Vec3d(tri.p1) - Vec3d(tri.p0), Vec3d(tri.p2) - Vec3d(tri.p0));
        double least = 1;
        for (int a = 0; a < 3; ++a) {  // the plane normal to axis a
            const double u = g.cell_size[(a + 1) % 3], v = g.cell_size[(a + 2) % 3];
            if (u > 0 && v > 0) least = std::max(least, 0.5 * std::abs(normal[a]) / (u * v));
        }
        total += std::floor(least);
    }
    return total;
}

GridCells build_grid_cells(const Mesh& mesh, const GridParams& params) {
    GridCells g;
    const std::vector<std::uint32_t> ids = mesh.hittable_triangles();
    g.hittable = ids.size();
    g.degenerate = mesh.degenerate_count();
    AABB bounds;
    for (std::uint32_t id : ids) bounds.extend(mesh.triangle(id).bounds());
    g.layout = grid_layout(bounds, ids.size(), params);
    double least = least_grid_references(mesh, ids, g.layout, params.insert);
    // Cleary's rule assumes triangles spread over the bounds; coincident or
    // large ones would each meet a share of all lambda * triangles cells, a
    // quadratic build. Halving lambda until they do not costs a pass over
    // the triangles each time, and leaves other meshes' grids as they were.
    const double auto_budget = max_auto_references_per_triangle * double(std::max<std::size_t>(ids.size(), 1));
    for (GridParams coarser = params; params.res == 0 && least > auto_budget && g.layout.cell_count() > 1;) {
        coarser.lambda /= 2;
        g.layout = grid_layout(bounds, ids.size(), coarser);
        least = least_grid_references(mesh, ids, g.layout, params.insert);
    }
    const CellAssigner assign(g.layout, params.insert);

    const std::size_t cells = std::size_t(g.layout.cell_count());
    const auto too_many = [&] {
        return SpecError("grid: more than " + std::to_string(max_grid_references) + " triangle references (" +
                         std::to_string(ids.size()) + " triangles in " + std::to_string(cells) +
                         " cells); use a smaller 'res' or 'lambda', or another structure");
    };
    if (least > double(max_grid_references)) throw too_many();

    // Pass 1: each triangle's cells, found once (the overlap tests are what
    // the build spends its time on), in parallel over blocks of triangles on
    // the build's threads. A block's lists depend on its triangles alone, so
    // the grid is the same on any thread count. A triangle equal to the one
    // before it (a face repeated in the file) takes its cells without
    // testing: coincident triangles cost a copy each.
    struct Block {
        std::vector<std::uint32_t> first;  ///< per triangle of the block, then the end
        std::vector<std::uint32_t> cells;
    };
    constexpr std::size_t block_size = 1024;
    std::vector<Block> blocks((ids.size() + block_size - 1) / block_size);
    std::atomic<std::uint64_t> total{0};  // stops a quadratic count early, on every thread
    tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
        Block& block = blocks[b];
        const std::size_t begin = b * block_size, end = std::min(ids.size(), begin + block_size);
        Triangle previous{};
        for (std::size_t i = begin; i < end; ++i) {
            const Triangle tri = mesh.triangle(ids[i]);
            const auto start = std::uint32_t(block.cells.size());
            block.first.push_back(start);
            const auto add = [&](std::uint32_t c) {  // c by value: it may be an element of block.cells
                block.cells.push_back(c);
                if (block.cells.size() % 4096 == 0 && total.fetch_add(4096) + 4096 > max_grid_references)
                    throw too_many();
            };
            if (i > begin && tri.p0 == previous.p0 && tri.p1 == previous.p1 && tri.p2 == previous.p2)
                for (std::uint32_t k = *(block.first.end() - 2); k < start; ++k) add(block.cells[k]);
            else
                assign.for_each_cell(tri, add);
            previous = tri;
        }
        block.first.push_back(std::uint32_t(block.cells.size()));
        total += block.cells.size() % 4096;
    });
    if (total > max_grid_references) throw too_many();

    // The references of each cell, counted.
    g.offsets.assign(cells + 1, 0);
    for (const Block& block : blocks)
        for (std::uint32_t c : block.cells) ++g.offsets[c];

    // Prefix sum: offsets[c] becomes the end of cell c.
    std::uint32_t end = 0;
    for (std::uint32_t& o : g.offsets) o = end += o;

    // Pass 2: fill each cell from its end, triangles in reverse order, so that
    // offsets[c] ends at the start of cell c and every cell lists its
    // triangles in mesh order (no cursor array needed).
    const std::uint64_t references = total;
    if (auto shortfall = memory_shortfall(references * (sizeof(std::uint32_t) + sizeof(Triangle))))
        throw SpecError("grid: " + std::to_string(references) + " triangle references (" +
                        std::to_string(ids.size()) + " triangles in " + std::to_string(cells) + " cells) " +
                        *shortfall + "; use a smaller 'res' or 'lambda', or another structure");
    g.prims.resize(references);
    g.tris.resize(references);
    for (std::size_t i = ids.size(); i-- > 0;) {
        const Triangle tri = mesh.triangle(ids[i]);
        const Block& block = blocks[i / block_size];
        const std::size_t j = i % block_size;
        for (std::uint32_t k = block.first[j]; k < block.first[j + 1]; ++k) {
            const std::uint32_t slot = --g.offsets[block.cells[k]];
            g.prims[slot] = ids[i];
            g.tris[slot] = tri;
        }
    }
    return g;
}

}  // namespace raybench
