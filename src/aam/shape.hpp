#pragma once
// 2-D shapes of landmark points and the similarity transforms between them:
// least-squares alignment of one shape onto another and generalised
// Procrustes analysis (GPA) of a training set.
#include <Eigen/Core>
#include <vector>

namespace mp::aam {

// A shape is a column of interleaved coordinates x0, y0, x1, y1, ...
using Shape = Eigen::VectorXf;

// x' = [a -b; b a] x + t: rotation by atan2(b, a), scale hypot(a, b), translation t.
struct Similarity {
    float a = 1, b = 0, tx = 0, ty = 0;

    static Similarity fromScaleAngle(float scale, float angle, float tx, float ty);
    float scale() const;
    float angle() const;  // radians
    Similarity inverse() const;
    // (this * other)(x) = this(other(x))
    Similarity operator*(const Similarity& other) const;
    Shape apply(const Shape& s) const;
    void applyInPlace(float* xy, int points) const;
};

Eigen::Vector2f centroid(const Shape& s);

// The similarity T minimising |T(from) - to|^2. Throws std::invalid_argument when
// the shapes differ in size or `from` has all its points at one place.
Similarity alignSimilarity(const Shape& from, const Shape& to);

struct ProcrustesResult {
    Shape mean;                      // centred at the origin, unit norm
    std::vector<Similarity> poses;   // shape i ~= poses[i].apply(mean + residual_i)
    int iterations = 0;
};

// Generalised Procrustes analysis: the mean shape to which all shapes align best
// under similarity transforms, found by alternating alignment and averaging until
// the mean moves less than `tolerance` (it is normalised each round so that it
// cannot shrink or drift). Throws std::invalid_argument for an empty set.
ProcrustesResult generalisedProcrustes(const std::vector<Shape>& shapes, int maxIterations = 50,
                                       float tolerance = 1e-7f);

}  // namespace mp::aam
