#pragma once
// One function per ray kind, each defined in its own file; the registry lists them.
#include "datasets_gen/rays/ray_kinds.h"

namespace raybench {

RayKindInfo random_rays();
RayKindInfo camera_rays();
RayKindInfo inside_rays();
RayKindInfo diffuse_rays();
RayKindInfo shadow_rays();
RayKindInfo edges_rays();
RayKindInfo grazing_rays();
RayKindInfo axis_rays();

}  // namespace raybench
