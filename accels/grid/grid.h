#pragma once
// The uniform grid, traversed with the 3D-DDA of Amanatides & Woo 1987, "A Fast
// Voxel Traversal Algorithm for Ray Tracing": the ray is clipped to the grid,
// its entry cell found, and from there it steps one cell at a time along the
// axis whose next cell boundary it crosses first.
//
// A triangle may lie in several cells, and a hit found in one cell may lie
// beyond it (the triangle reaches into a later cell, where a closer triangle
// may wait). The closest hit is therefore only final once it lies within the
// current cell's t-range (its entry_limit before the cell's exit: a hit on the
// exit face may tie with one in the next cell); until then it stays the
// candidate and the walk goes on.
//
// No mailbox: a triangle met again in a later cell is simply tested again.
// Retesting is idempotent (the same ray and triangle give the same answer, and
// best.t only shrinks), and a per-ray cache of tested ids saved too few tests
// to pay for itself (PERFORMANCE.md), so every cell is one call of the leaf
// loop all structures share. A global mailbox (one stamp per triangle) is
// ruled out: it is not thread-safe.
#include <cmath>

#include "accels/core/aabb.h"
#include "accels/core/stats.h"
#include "accels/grid/grid_cells.h"
#include "accels/kernels/triangle_range.h"
#include "accels/spec.h"

namespace raybench {

template <class Kernel>
class Grid {
public:
    Grid(const Mesh& mesh, const Spec& spec) : Grid(mesh, grid_params(spec)) {}
    Grid(const Mesh& mesh, const GridParams& params) : cells_(build_grid_cells(mesh, params)) {}

    template <class Count>
    Hit closest(const Ray& ray, Count& count) const {
        const typename Kernel::RayData data = Kernel::prepare(ray);
        Hit best;
        best.t = ray.tmax;
        walk(ray, count, [&](TriangleRange range, float t_exit) {
            closest_in<Kernel>(data, range, ray.tmin, best, count);
            return entry_limit(best.t) < t_exit;
        });
        if (!best.found()) best.t = INFINITY;
        return best;
    }

    template <class Count>
    bool any(const Ray& ray, Count& count) const {
        const typename Kernel::RayData data = Kernel::prepare(ray);
        bool hit = false;
        walk(ray, count, [&](TriangleRange range, float) {
            return hit = any_in<Kernel>(data, range, ray.tmin, ray.tmax, count);
        });
        return hit;
    }

    BuildStats stats() const {
        BuildStats s;
        s.nodes = cells_.layout.cell_count();
        for (std::size_t c = 0; c + 1 < cells_.offsets.size(); ++c)
            s.leaves += cells_.offsets[c + 1] > cells_.offsets[c];
        s.triangle_references = cells_.prims.size();
        s.structure_bytes = (cells_.offsets.size() + cells_.prims.size()) * sizeof(std::uint32_t);
        s.geometry_bytes = cells_.tris.size() * sizeof(Triangle);
        s.degenerate_triangles = cells_.degenerate;
        return s;
    }

    const GridCells& cells() const { return cells_; }

private:
    /// Visits the non-empty cells the ray crosses within [tmin, tmax], in
    /// order, calling `visit(range, t_exit)` with the t at which the ray
    /// leaves the cell; stops when `visit` returns true.
    template <class Count, class Visit>
    void walk(const Ray& ray, Count& count, Visit&& visit) const {
        const GridLayout& g = cells_.layout;
        if (cells_.prims.empty()) return;
        float t_enter;
        if (!slab_intersect<true>(BoxRay(ray), g.bounds, ray.tmin, ray.tmax, t_enter)) return;

        // The walk runs on the ray re-based at its entry point, computed in
        // double: from an origin far away (1e6, where a float ulp is 0.0625)
        // the entry point and the boundary distances would otherwise carry
        // errors larger than a cell, and the walk would start in, and step
        // through, cells the ray never crosses. Re-based, boundary distances
        // are small and exact to a few ulps; the distances handed to `visit`
        // are t_enter + those.
        float org[3];
        std::uint32_t cell[3];
        int step[3];
        std::int64_t stride[3];
        float inv_dir[3], t_next[3];
        const std::int64_t strides[3] = {1, std::int64_t(g.cells[0]), std::int64_t(g.cells[0]) * g.cells[1]};
        for (int a = 0; a < 3; ++a) {
            org[a] = float(double(ray.org[a]) + double(t_enter) * double(ray.dir[a]));
            // Entry cell, clamped: rounding may put a point on the grid's
            // boundary just outside it.
            const float k = max_ignoring_nan(0.0f, (org[a] - g.bounds.lo[a]) * g.inv_cell_size[a]);
            cell[a] = std::uint32_t(std::min(k, float(g.cells[a] - 1)));
            inv_dir[a] = 1.0f / ray.dir[a];
            // A direction component of +-0 (or one so small that 1/d is
            // infinite) never crosses a boundary of its axis.
            step[a] = !std::isfinite(inv_dir[a]) ? 0 : ray.dir[a] > 0 ? 1 : -1;
            stride[a] = step[a] * strides[a];
            t_next[a] = step[a] == 0 ? INFINITY : boundary_t(org[a], inv_dir[a], a, cell[a] + (step[a] > 0));
        }

        std::int64_t index = g.index(cell[0], cell[1], cell[2]);
        for (;;) {
            const int axis = t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
            const float t_exit = t_enter + t_next[axis];
            count.node();
            const std::uint32_t begin = cells_.offsets[index], end = cells_.offsets[index + 1];
            if (end > begin && visit(TriangleRange{&cells_.tris[begin], &cells_.prims[begin], end - begin}, t_exit))
                return;
            if (t_exit > ray.tmax) return;
            cell[axis] += step[axis];
            if (cell[axis] >= g.cells[axis]) return;  // stepped out (below 0 wraps around)
            index += stride[axis];
            t_next[axis] = boundary_t(org[axis], inv_dir[axis], axis, cell[axis] + (step[axis] > 0));
        }
    }

    /// The distance from `org` along the ray at which it crosses the k-th cell
    /// boundary of `axis`. Each boundary is computed afresh from k rather than
    /// by adding tDelta step after step, so rounding does not accumulate along
    /// a long walk.
    float boundary_t(float org, float inv_dir, int axis, std::uint32_t k) const {
        const GridLayout& g = cells_.layout;
        return (g.bounds.lo[axis] + float(k) * g.cell_size[axis] - org) * inv_dir;
    }

    GridCells cells_;
};

}  // namespace raybench
