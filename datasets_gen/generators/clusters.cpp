// Gaussian clusters of small triangles: a few dense blobs of very different
// weight in mostly empty space. Strongly non-uniform density is what a
// uniform grid handles worst and what a SAH build is for.
#include <algorithm>
#include <vector>

#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

// Cluster centres stay this far inside [-1, 1]^3; each triangle lies in a
// cube of this edge relative to its cluster's spread.
constexpr double centre_margin = 0.8, triangle_edge_in_spreads = 0.1;

Shape make_clusters(const GeneratorRequest& request) {
    const auto count = std::size_t(request.params.at("clusters"));
    const double spread = request.params.at("spread");
    const double edge = triangle_edge_in_spreads * spread;
    Random random(request.seed);

    // Zipf weights 1, 1/2, 1/3...: the heaviest cluster holds `count` times
    // the triangles of the lightest, at the same spread.
    std::vector<Vec3d> centres(count);
    std::vector<double> cumulative(count);
    double total = 0;
    for (std::size_t c = 0; c < count; ++c) {
        for (int a = 0; a < 3; ++a) centres[c][a] = random.uniform(-centre_margin, centre_margin);
        cumulative[c] = total += 1.0 / double(c + 1);
    }

    Shape s;
    s.vertices.reserve(3 * request.tris);
    s.triangles.reserve(request.tris);
    for (std::size_t t = 0; t < request.tris; ++t) {
        const double pick = random.uniform() * total;
        const std::size_t c = std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
        const Vec3d& centre = centres[std::min(c, count - 1)];
        const Vec3d middle = centre + Vec3d{random.normal(), random.normal(), random.normal()} * spread;
        const auto first = std::uint32_t(s.vertices.size());
        for (int v = 0; v < 3; ++v)
            s.vertices.push_back(middle + Vec3d{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5),
                                                random.uniform(-0.5, 0.5)} * edge);
        s.triangles.push_back({first, first + 1, first + 2});
    }
    return s;
}

}  // namespace

ShapeGenerator clusters_generator() {
    return {"clusters",
            "small random triangles in Gaussian clusters (centres in [-0.8,0.8]^3) of Zipf-distributed weight",
            false,
            {{"clusters", 8, 1, 1e4, "number of clusters (rounded down)"},
             {"spread", 0.05, 1e-4, 1.0, "standard deviation of each cluster along each axis"}},
            make_clusters};
}

}  // namespace raybench
