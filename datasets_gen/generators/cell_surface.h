#pragma once
// The surface of a set of cubic cells: every face between an occupied cell
// and an empty one (or the outside), split into a grid of quads. The edges of
// a cell along axis a are cut into n[a] pieces everywhere, so two faces that
// meet along an edge cut it alike, and the vertices are welded by their
// lattice point: the surface of any face-connected set of cells without
// edge-only contacts is a closed, consistently oriented 2-manifold. The menger
// sponge, the stadium's room and the city's boxes are such surfaces.
#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include "accels/core/vec.h"
#include "datasets_gen/generators/quad_grid.h"
#include "datasets_gen/generators/shape.h"

namespace raybench {

/// Cells of a `cells`^3 lattice that map onto the box [lo, lo + size].
struct CellLattice {
    std::size_t cells;
    std::array<std::size_t, 3> subdivisions;  ///< quads across a cell face, per axis
    Vec3d lo, size;
};

/// Appends the surface of the cells `occupied(x, y, z)` says are there, wound
/// counter-clockwise seen from outside. `other_diagonal(face, i, j)` picks the
/// diagonal of quad (i, j) of the `face`-th face emitted.
template <class Occupied, class Diagonal>
void add_cell_surface(Shape& s, const CellLattice& lattice, Occupied occupied, Diagonal other_diagonal) {
    const std::size_t n = lattice.cells;
    const auto& sub = lattice.subdivisions;
    // Lattice points run 0 ..= n * sub[a] along axis a.
    const std::array<std::uint64_t, 3> points{n * sub[0] + 1, n * sub[1] + 1, n * sub[2] + 1};
    std::unordered_map<std::uint64_t, std::uint32_t> welded;
    const auto vertex = [&](const std::array<std::uint64_t, 3>& p) {
        const std::uint64_t key = (p[0] * points[1] + p[1]) * points[2] + p[2];
        const auto [it, inserted] = welded.try_emplace(key, std::uint32_t(s.vertices.size()));
        if (inserted) {
            Vec3d position;
            for (int a = 0; a < 3; ++a)
                position[a] = lattice.lo[a] + lattice.size[a] * double(p[a]) / double(points[a] - 1);
            s.vertices.push_back(position);
        }
        return it->second;
    };
    const auto inside = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
        const auto in = [n](std::int64_t c) { return c >= 0 && c < std::int64_t(n); };
        return in(x) && in(y) && in(z) && occupied(std::size_t(x), std::size_t(y), std::size_t(z));
    };

    std::size_t face = 0;
    for (std::size_t x = 0; x < n; ++x)
        for (std::size_t y = 0; y < n; ++y)
            for (std::size_t z = 0; z < n; ++z) {
                if (!occupied(x, y, z)) continue;
                const std::array<std::int64_t, 3> cell{std::int64_t(x), std::int64_t(y), std::int64_t(z)};
                for (int a = 0; a < 3; ++a)
                    for (int side = 0; side < 2; ++side) {
                        std::array<std::int64_t, 3> next = cell;
                        next[a] += side ? 1 : -1;
                        if (inside(next[0], next[1], next[2])) continue;
                        // (u, v, a) is right-handed, so counter-clockwise in
                        // (u, v) faces +a; the lower face swaps u and v.
                        const int u = side ? (a + 1) % 3 : (a + 2) % 3, v = side ? (a + 2) % 3 : (a + 1) % 3;
                        const auto at = [&](std::size_t i, std::size_t j) {
                            std::array<std::uint64_t, 3> p;
                            p[a] = std::uint64_t(cell[a] + side) * sub[a];
                            p[u] = std::uint64_t(cell[u]) * sub[u] + i;
                            p[v] = std::uint64_t(cell[v]) * sub[v] + j;
                            return vertex(p);
                        };
                        add_quad_grid(s, sub[u], sub[v], at,
                                      [&](std::size_t i, std::size_t j) { return other_diagonal(face, i, j); });
                        ++face;
                    }
            }
}

/// A closed box [lo, hi], each face a grid of `per_face` x `per_face` quads.
inline void add_box(Shape& s, const Vec3d& lo, const Vec3d& hi, std::size_t per_face = 1) {
    add_cell_surface(
        s, {1, {per_face, per_face, per_face}, lo, hi - lo}, [](std::size_t, std::size_t, std::size_t) { return true; },
        [](std::size_t, std::size_t, std::size_t) { return false; });
}

}  // namespace raybench
