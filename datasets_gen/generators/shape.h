#pragma once
// What each generator file provides: a shape built in double precision. The
// registry adds what every generator shares (scale, offset, degenerate
// triangles) and rounds to the float Mesh once, at the end, so a tiny scale or
// a huge offset costs one rounding and no more.
#include <functional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/vec.h"
#include "generators/generator.h"

namespace raybench {

struct Shape {
    std::vector<Vec3d> vertices;
    std::vector<TriangleIndices> triangles;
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

}  // namespace raybench
