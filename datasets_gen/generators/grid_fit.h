#pragma once
// Sizing a grid of quads (two triangles each) for a triangle budget: the sphere
// and the terrain both are such grids, so both reach a count the same way.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

namespace raybench {

struct GridSize {
    std::size_t rows, cols;
    std::size_t triangles() const { return 2 * rows * cols; }
};

/// A grid with 2 * rows * cols close to `tris` and cols / rows within a factor
/// of two of `aspect`. Rounding cols alone can miss by up to rows triangles;
/// letting rows vary over that range lands within a few percent of any count
/// above about 20. Any count within 2% is as good as exact, and among those
/// the grid closest to the aspect wins (square cells matter more than the
/// last percent); failing that, the closest count. No grid over `most`
/// triangles is chosen where one with `min_cols` fits: a request at the cap
/// must not round past it (and be refused only after it was generated).
inline GridSize fit_grid(std::size_t tris, double aspect, std::size_t min_rows, std::size_t min_cols,
                         std::size_t most) {
    const double ideal_rows = std::sqrt(double(tris) / (2 * aspect));
    std::size_t lo = std::size_t(std::floor(ideal_rows / std::sqrt(2.0)));
    if (lo < min_rows) lo = min_rows;
    std::size_t hi = std::size_t(std::ceil(ideal_rows * std::sqrt(2.0)));
    if (hi < lo) hi = lo;

    const double good_enough = 0.02 * double(tris);
    GridSize best{lo, min_cols};
    std::pair<double, double> best_rank{INFINITY, INFINITY};  // (count error beyond good_enough, aspect error)
    for (std::size_t rows = lo; rows <= hi; ++rows) {
        std::size_t cols = std::size_t(std::llround(double(tris) / (2.0 * double(rows))));
        cols = std::min(cols, most / (2 * rows));
        if (cols < min_cols) {
            if (rows > lo) break;  // more rows only need more triangles
            cols = min_cols;      // nothing fits: the smallest grid, refused by generate()
        }
        const GridSize g{rows, cols};
        const double error = std::abs(double(g.triangles()) - double(tris));
        const std::pair<double, double> rank{error <= good_enough ? 0.0 : error, std::abs(double(rows) - ideal_rows)};
        if (rank < best_rank) {
            best = g;
            best_rank = rank;
        }
    }
    return best;
}

}  // namespace raybench
