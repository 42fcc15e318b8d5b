#pragma once
// Points where primary rays first hit the mesh, and rays spawned from them:
// what the secondary kinds (diffuse, shadow) share.
#include <cstdint>
#include <string>
#include <vector>

#include "accels/core/mesh.h"
#include "datasets_gen/rays/ray_kinds.h"

namespace raybench {

/// A first hit, reconstructed from its barycentric weights as a renderer
/// would: the float point, a bound on its error per axis, and the unit
/// geometric normal of its triangle turned to face the primary ray.
struct SurfacePoint {
    Vec3f p;
    Vec3f error;
    Vec3d normal;
};

/// `count` first hits of the primary kind `primary` (`camera` or `random`),
/// traced with a double-precision watertight BVH. More primary rays are traced
/// until `count` of them hit; the hits used are spread evenly over them (a
/// camera's come from the whole image, not its top rows). When few rays hit
/// at all, hits are reused in turn. Throws RayKindError when none does.
std::vector<SurfacePoint> first_hits(const Mesh& mesh, std::size_t count, std::uint64_t seed,
                                     const std::string& primary);

/// How a spawned ray's origin leaves the surface.
enum class SpawnOffset {
    none,    ///< exactly the reconstructed hit point: shows self-intersection
    robust,  ///< pbrt-v4's OffsetRayOrigin
};
SpawnOffset spawn_offset(const RayKindParams& params);

/// The origin of a ray leaving `s` towards `dir`. With `robust`, pbrt-v4's
/// OffsetRayOrigin (Pharr, Jakob & Humphreys, 4th ed., Section 6.8.6): move
/// along the normal by the projection of the error box onto it,
/// d = |n| . error, to the side `dir` leaves on, then round every moved
/// coordinate one float further away, so the origin is outside the error box
/// of the true point whatever the rounding of the sum.
Vec3f spawn_origin(const SurfacePoint& s, const Vec3d& dir, SpawnOffset offset);

/// The parameters the secondary kinds share.
ParamInfo primary_param();
ParamInfo offset_param();

}  // namespace raybench
