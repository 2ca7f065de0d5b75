#pragma once
// Delaunay triangulation of a point set (Bowyer-Watson), used to cut the mean
// face shape into the triangles of the piecewise-affine warp.
#include <array>
#include <vector>

#include "aam/shape.hpp"

namespace mp::aam {

using Triangle = std::array<int, 3>;  // point indices, counter-clockwise in y-down image coordinates

// Triangles of the Delaunay triangulation of `points` (interleaved x, y).
// Slivers on the convex hull (area below `minAreaFraction` of the mean triangle
// area), which would warp a whole strip of pixels from almost nothing, are dropped.
// Throws std::invalid_argument for fewer than 3 points or repeated points.
std::vector<Triangle> delaunay(const Shape& points, float minAreaFraction = 0.02f);

// Signed area (positive when counter-clockwise in y-up axes, i.e. clockwise on screen).
float signedArea(const Shape& points, const Triangle& t);

}  // namespace mp::aam
