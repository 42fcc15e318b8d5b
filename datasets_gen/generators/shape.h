#pragma once
// What each generator file provides: a shape built in double precision. The
// registry adds what every generator shares (scale, offset, degenerate
// triangles) and rounds to the float Mesh once, at the end, so a tiny scale or
// a huge offset costs one rounding and no more.
#include <functional>
#include <string>
#include <vector>

#include "accels/core/mesh.h"
#include "accels/core/vec.h"
#include "datasets_gen/generators/generator.h"

namespace raybench {

struct Shape {
    std::vector<Vec3d> vertices;
    std::vector<TriangleIndices> triangles;
};

/// A shape's own `--set key=value`: a real number with a default and a range
/// (the registry turns it into the ParamInfo every schema uses).
struct GeneratorParam {
    std::string key;
    double default_value;
    double min, max;
    std::string help;
};

struct ShapeGenerator {
    std::string name;
    std::string help;
    bool closed;
    std::vector<GeneratorParam> params;  ///< the shape's own; the registry appends the common ones
    std::function<Shape(const GeneratorRequest&)> make;
};

ShapeGenerator sphere_generator();
ShapeGenerator soup_generator();
ShapeGenerator terrain_generator();
ShapeGenerator torus_generator();
ShapeGenerator teapot_stadium_generator();
ShapeGenerator clusters_generator();
ShapeGenerator slivers_generator();
ShapeGenerator city_generator();
ShapeGenerator menger_generator();
ShapeGenerator fan_generator();
ShapeGenerator plane_generator();
ShapeGenerator coplanar_generator();

}  // namespace raybench
