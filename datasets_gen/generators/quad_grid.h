#pragma once
// A grid of quads, two triangles each: the terrain, the plane, the torus and
// every face of a box or sponge are such grids, so all split them one way.
#include <cstddef>
#include <cstdint>

#include "datasets_gen/generators/shape.h"

namespace raybench {

/// The two triangles of the quad a, b, c, d (counter-clockwise), split along
/// a-c, or along b-d when `other_diagonal`; both keep the quad's winding.
inline void add_quad(Shape& s, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d,
                     bool other_diagonal = false) {
    if (other_diagonal) {
        s.triangles.push_back({a, b, d});
        s.triangles.push_back({b, c, d});
    } else {
        s.triangles.push_back({a, b, c});
        s.triangles.push_back({a, c, d});
    }
}

/// The 2 * cols * rows triangles over the vertices `at(i, j)`, i in [0, cols]
/// and j in [0, rows], each quad wound counter-clockwise in (i, j) and split
/// along the diagonal `other_diagonal(i, j)` picks.
template <class At, class Diagonal>
void add_quad_grid(Shape& s, std::size_t cols, std::size_t rows, At at, Diagonal other_diagonal) {
    for (std::size_t j = 0; j < rows; ++j)
        for (std::size_t i = 0; i < cols; ++i)
            add_quad(s, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1), other_diagonal(i, j));
}

template <class At>
void add_quad_grid(Shape& s, std::size_t cols, std::size_t rows, At at) {
    add_quad_grid(s, cols, rows, at, [](std::size_t, std::size_t) { return false; });
}

}  // namespace raybench
