// The generator registry, and what every generator shares: parameter
// checking, scale and offset, degenerate triangles, and the one rounding to
// float.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "accels/core/memory_budget.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

const std::vector<GeneratorParam>& common_params() {
    static const std::vector<GeneratorParam> params = {
        {"scale", 1.0, 1e-6, 1e6, "uniform scale about the origin, applied first"},
        {"offset", 0.0, -1e7, 1e7, "translation by (offset, offset, offset), applied after the scale"},
        {"degenerate", 0.0, 0.0, 1.0,
         "fraction of --tris made of extra zero-area triangles (repeated or collinear vertices)"},
    };
    return params;
}

/// Zero-area triangle `j` over the shape's (already transformed) vertices:
/// even ones repeat a vertex, odd ones put three points on a line parallel to
/// x. Sharing y and z exactly, the collinear ones stay collinear after each
/// coordinate is rounded to float on its own, at any scale and offset.
TriangleIndices degenerate_triangle(Shape& shape, std::size_t j, Random& random) {
    const auto pick = [&] { return std::uint32_t(random.next_u64() % shape.vertices.size()); };
    const std::uint32_t a = pick(), b = pick();
    if (j % 2 == 0) return {a, a, b};
    const std::uint32_t c = pick();
    const Vec3d base = shape.vertices[a];
    const auto first = std::uint32_t(shape.vertices.size());
    shape.vertices.push_back({shape.vertices[b].x, base.y, base.z});
    shape.vertices.push_back({shape.vertices[c].x, base.y, base.z});
    return {a, first, first + 1};
}

/// Mixes `count` degenerate triangles into the shape's, evenly spread: the
/// j-th lands at position floor((j + 1/2) * total / count) of the result.
void mix_in_degenerates(Shape& shape, std::size_t count, std::uint64_t seed) {
    if (count == 0) return;
    Random random(seed ^ 0xD1B54A32D192ED03ull);  // a stream apart from the shape's
    const std::size_t total = shape.triangles.size() + count;
    std::vector<TriangleIndices> mixed;
    mixed.reserve(total);
    std::size_t next = 0;
    for (std::size_t j = 0; j < count; ++j) {
        const std::size_t position = (2 * j + 1) * total / (2 * count);
        while (mixed.size() < position) mixed.push_back(shape.triangles[next++]);
        mixed.push_back(degenerate_triangle(shape, j, random));
    }
    mixed.insert(mixed.end(), shape.triangles.begin() + std::ptrdiff_t(next), shape.triangles.end());
    shape.triangles = std::move(mixed);
}

Mesh make_with_common(const ShapeGenerator& generator, const GeneratorRequest& request) {
    const auto degenerate = std::size_t(std::llround(request.params.at("degenerate") * double(request.tris)));
    GeneratorRequest shape_request = request;
    shape_request.tris = std::max<std::size_t>(request.tris - degenerate, 1);
    shape_request.most = request.most - std::min(degenerate, request.most);
    Shape shape = generator.make(shape_request);
    if (degenerate == request.tris) shape.triangles.clear();  // degenerate=1: only the shape's vertices remain

    const double scale = request.params.at("scale"), offset = request.params.at("offset");
    for (Vec3d& v : shape.vertices) v = v * scale + Vec3d{offset, offset, offset};
    mix_in_degenerates(shape, degenerate, request.seed);

    std::vector<Vec3f> vertices;
    vertices.reserve(shape.vertices.size());
    for (const Vec3d& v : shape.vertices) vertices.push_back(Vec3f(v));
    return Mesh(std::move(vertices), std::move(shape.triangles));
}

GeneratorInfo with_common(ShapeGenerator generator) {
    std::vector<ParamInfo> params;
    for (const std::vector<GeneratorParam>* list : {&std::as_const(generator.params), &common_params()})
        for (const GeneratorParam& p : *list) params.push_back(real_param(p.key, p.default_value, p.min, p.max, p.help));
    return {generator.name, generator.help, generator.closed, std::move(params),
            [generator](const GeneratorRequest& request) { return make_with_common(generator, request); }};
}

}  // namespace

const std::vector<GeneratorInfo>& generator_registry() {
    static const std::vector<GeneratorInfo> registry = {
        with_common(sphere_generator()),
        with_common(soup_generator()),
        with_common(terrain_generator()),
        with_common(torus_generator()),
        with_common(teapot_stadium_generator()),
        with_common(clusters_generator()),
        with_common(slivers_generator()),
        with_common(city_generator()),
        with_common(menger_generator()),
        with_common(fan_generator()),
        with_common(plane_generator()),
        with_common(coplanar_generator()),
    };
    return registry;
}

const GeneratorInfo& generator_info(const std::string& name) {
    return find_named<GeneratorError>(generator_registry(), "generator", name);
}

Mesh generate(const std::string& name, std::size_t tris, std::uint64_t seed,
              const std::map<std::string, std::string>& set) {
    const GeneratorInfo& info = generator_info(name);
    if (tris == 0) throw GeneratorError("generator '" + name + "': --tris must be at least 1");
    if (tris > max_tris)
        throw GeneratorError("generator '" + name + "': --tris " + std::to_string(tris) + " is more than " +
                             std::to_string(max_tris));
    // At most three vertices a triangle (soup), its indices and its flag.
    if (auto shortfall = memory_shortfall(tris * (3 * sizeof(Vec3f) + sizeof(TriangleIndices) + 1)))
        throw GeneratorError("generator '" + name + "': --tris " + std::to_string(tris) + " " + *shortfall);
    GeneratorRequest request{tris, seed, {}};
    for (const auto& [key, value] :
         resolve_params<GeneratorError>("generator '" + name + "'", info.params, ParamValues(set.begin(), set.end())))
        request.params[key] = std::stod(value);  // checked: a finite number in range
    Mesh mesh = info.make(request);
    // What DESIGN.md promises of every generator, whichever sizes it rounds to.
    if (mesh.size() > request.most)
        throw GeneratorError("generator '" + name + "': --tris " + std::to_string(tris) + " makes " +
                             std::to_string(mesh.size()) + " triangles, more than " + std::to_string(request.most));
    return mesh;
}

}  // namespace raybench
