// The synthetic two-plane light field that the view bench (bench_views.cpp) and the views test
// (tests/cpp/views_test.cpp) both build: its geometry, and the depth of a plane ahead of it.
#pragma once

#include <vector>

#include "capture/lightfield.h"

namespace plenillum {

// 3×3 views of width × height on a 0.6 × 0.4 camera plane centred at (0, 1, 0), 50° field of
// view, focused 3 units ahead.
TwoPlaneGeometry synthetic_two_plane(int width, int height);

// The depth map ([y][x], distances along the rays) of the view at `eye` seeing a plane
// perpendicular to the views, (distance + slope·x) ahead of the camera plane at pixel column x.
std::vector<float> plane_depth(const TwoPlaneGeometry& g, Vec3 eye, double distance,
                               double slope = 0);

}  // namespace plenillum
