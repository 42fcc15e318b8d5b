// Haines' "teapot in a stadium": a small, densely tessellated closed model
// (a bumpy sphere at the origin) inside a huge, coarse closed box, the room
// [-1, 1]^3 like every generator's bounds. Nearly all triangles sit in a speck of the bounds, which is what
// drowns a uniform grid sized from the bounds.
#include <algorithm>
#include <cmath>

#include "datasets_gen/generators/cell_surface.h"
#include "datasets_gen/generators/shape.h"

namespace raybench {
namespace {

// The room takes about this share of the triangles, in faces of at most
// `room_cells` x `room_cells` quads (a few hundred triangles in all).
constexpr double room_share = 0.1;
constexpr std::size_t room_cells = 5;
constexpr double model_bumps = 0.2;

Shape make_teapot_stadium(const GeneratorRequest& request) {
    const double room = request.params.at("room");
    const double model_radius = 1.0 / room;  // `room` model diameters across the room's edge of 2
    const auto per_face = std::clamp<std::size_t>(
        std::size_t(std::sqrt(room_share * double(request.tris) / 12)), 1, room_cells);
    const std::size_t room_triangles = 12 * per_face * per_face;

    GeneratorRequest model_request{request.tris > room_triangles ? request.tris - room_triangles : 1,
                                   request.seed,
                                   {{"radius", model_radius}, {"bumps", model_bumps}},
                                   request.most - std::min(request.most, room_triangles)};
    Shape s = sphere_generator().make(model_request);
    add_box(s, {-1, -1, -1}, {1, 1, 1}, per_face);
    return s;
}

}  // namespace

ShapeGenerator teapot_stadium_generator() {
    return {"teapot-stadium",
            "bumpy sphere of radius 1/room holding nearly all triangles inside a coarse closed box [-1,1]^3; both closed",
            true,
            {{"room", 1000, 2, 1e6, "edge of the room over the model's diameter"}},
            make_teapot_stadium};
}

}  // namespace raybench
