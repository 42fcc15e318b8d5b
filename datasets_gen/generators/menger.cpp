// The surface of a Menger sponge in [-1, 1]^3: only the faces between solid
// and empty cells, every vertex shared, so it is a closed 2-manifold of high
// genus (many tunnels, many coplanar faces in few planes). The level comes
// from the triangle count; each cell face is then cut into a grid of quads to
// land on the count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <tuple>

#include "datasets_gen/generators/cell_surface.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

/// Cell (x, y, z) of the level-`level` sponge, 3^level cells a side, is solid
/// unless at some scale two or more of its base-3 digits are the middle one.
bool is_solid(std::size_t x, std::size_t y, std::size_t z) {
    for (; x || y || z; x /= 3, y /= 3, z /= 3)
        if ((x % 3 == 1) + (y % 3 == 1) + (z % 3 == 1) >= 2) return false;
    return true;
}

/// Exposed cell faces of the level-L sponge: the area 2 (20/9)^L + 4 (8/9)^L
/// of the unit sponge (top and bottom are carpets, and each of the four sides
/// loses a carpet's area per level), in cells of side 3^-L.
double exposed_faces(int level) { return 2 * std::pow(20.0, level) + 4 * std::pow(8.0, level); }

struct Plan {
    int level;
    std::array<std::size_t, 3> subdivisions;
    double triangles;
};

/// Faces normal to axis a hold sub[b] x sub[c] quads, and by symmetry a third
/// of the faces are normal to each axis.
double triangles_of(int level, const std::array<std::size_t, 3>& n) {
    return 2 * exposed_faces(level) / 3 * double(n[0] * n[1] + n[1] * n[2] + n[0] * n[2]);
}

/// The subdivisions (n0 <= n1 <= n2) whose count is closest to `tris` at this
/// level, and at most `most`; among counts within 2%, the one with the
/// squarest quads.
Plan best_subdivisions(int level, double tris, double most) {
    Plan best{level, {1, 1, 1}, triangles_of(level, {1, 1, 1})};
    std::tuple<double, double> best_rank{INFINITY, INFINITY};
    const auto target = tris / (2 * exposed_faces(level) / 3);  // n0 n1 + n1 n2 + n0 n2
    for (std::size_t n0 = 1; double(n0 * n0) <= target; ++n0)
        for (std::size_t n1 = n0; n1 <= 4 * n0 && double(n0 * n1) <= target; ++n1) {
            // n2 solves n0 n1 + (n0 + n1) n2 = target; try both neighbours.
            const double exact = (target - double(n0 * n1)) / double(n0 + n1);
            for (const double guess : {std::floor(exact), std::ceil(exact)}) {
                const auto n2 = std::size_t(std::max(guess, double(n1)));
                if (n2 > 4 * n0) continue;
                const std::array<std::size_t, 3> n{n0, n1, n2};
                const double count = triangles_of(level, n), error = std::abs(count - tris);
                if (count > most) continue;
                const std::tuple<double, double> rank{error <= 0.02 * tris ? 0.0 : error, double(n2) / double(n0)};
                if (rank < best_rank) {
                    best = {level, n, count};
                    best_rank = rank;
                }
            }
        }
    return best;
}

/// The deepest level that can land within 5% of the count, else the closest,
/// never more than `most` triangles where any plan has so few.
Plan plan_for(std::size_t tris, std::size_t most) {
    Plan chosen = best_subdivisions(0, double(tris), double(most));
    for (int level = 1; 2 * exposed_faces(level) <= 1.05 * double(tris); ++level) {
        const Plan p = best_subdivisions(level, double(tris), double(most));
        if (p.triangles > double(most)) continue;  // no subdivision at this level is small enough
        if (std::abs(p.triangles - double(tris)) <= 0.05 * double(tris) ||
            std::abs(p.triangles - double(tris)) < std::abs(chosen.triangles - double(tris)))
            chosen = p;
    }
    return chosen;
}

Shape make_menger(const GeneratorRequest& request) {
    const Plan plan = plan_for(request.tris, request.most);
    std::size_t cells = 1;
    for (int l = 0; l < plan.level; ++l) cells *= 3;
    // The geometry is fixed; the seed picks each quad's diagonal, so seeds
    // differ in which edges the rays must land on.
    const std::uint64_t seed = request.seed;
    const auto other_diagonal = [seed](std::size_t face, std::size_t i, std::size_t j) {
        return (Random(seed ^ (face * 0x9E3779B97F4A7C15ull) ^ (i << 40) ^ (j << 20)).next_u64() & 1) != 0;
    };
    Shape s;
    s.triangles.reserve(std::size_t(plan.triangles));
    add_cell_surface(s, {cells, plan.subdivisions, {-1, -1, -1}, {2, 2, 2}}, is_solid, other_diagonal);
    return s;
}

}  // namespace

ShapeGenerator menger_generator() {
    return {"menger",
            "Menger sponge surface in [-1,1]^3 (exposed faces only), level from --tris, closed; the seed picks diagonals",
            true,
            {},
            make_menger};
}

}  // namespace raybench
