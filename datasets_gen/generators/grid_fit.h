#pragma once
// Sizing a grid of quads (two triangles each) for a triangle budget: the sphere
// and the terrain both are such grids, so both reach a count the same way.
#include <cmath>
#include <cstddef>
#include <limits>

namespace raybench {

struct GridSize {
    std::size_t rows, cols;
    std::size_t triangles() const { return 2 * rows * cols; }
};

/// The grid whose 2 * rows * cols is closest to `tris`, with cols / rows within
/// a factor of two of `aspect` (ties go to the aspect closest to `aspect`).
/// Rounding cols alone can miss by rows triangles; letting rows vary over that
/// range lands within a few percent of any count above about 20.
inline GridSize fit_grid(std::size_t tris, double aspect, std::size_t min_rows, std::size_t min_cols) {
    const double ideal_rows = std::sqrt(double(tris) / (2 * aspect));
    std::size_t lo = std::size_t(std::floor(ideal_rows / std::sqrt(2.0)));
    if (lo < min_rows) lo = min_rows;
    std::size_t hi = std::size_t(std::ceil(ideal_rows * std::sqrt(2.0)));
    if (hi < lo) hi = lo;

    GridSize best{lo, min_cols};
    std::size_t best_error = std::numeric_limits<std::size_t>::max();
    for (std::size_t rows = lo; rows <= hi; ++rows) {
        std::size_t cols = std::size_t(std::llround(double(tris) / (2.0 * double(rows))));
        if (cols < min_cols) cols = min_cols;
        const GridSize g{rows, cols};
        const std::size_t n = g.triangles();
        const std::size_t error = n > tris ? n - tris : tris - n;
        if (error < best_error ||
            (error == best_error && std::abs(double(rows) - ideal_rows) < std::abs(double(best.rows) - ideal_rows))) {
            best = g;
            best_error = error;
        }
    }
    return best;
}

}  // namespace raybench
