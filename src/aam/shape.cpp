#include "aam/shape.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mp::aam {

Similarity Similarity::fromScaleAngle(float scale, float angle, float tx, float ty) {
    return {scale * std::cos(angle), scale * std::sin(angle), tx, ty};
}

float Similarity::scale() const { return std::hypot(a, b); }
float Similarity::angle() const { return std::atan2(b, a); }

Similarity Similarity::inverse() const {
    const float d = a * a + b * b;
    const float ia = a / d, ib = -b / d;
    return {ia, ib, -(ia * tx - ib * ty), -(ib * tx + ia * ty)};
}

Similarity Similarity::operator*(const Similarity& o) const {
    return {a * o.a - b * o.b, a * o.b + b * o.a, a * o.tx - b * o.ty + tx, b * o.tx + a * o.ty + ty};
}

void Similarity::applyInPlace(float* xy, int points) const {
    for (int i = 0; i < points; ++i) {
        const float x = xy[2 * i], y = xy[2 * i + 1];
        xy[2 * i] = a * x - b * y + tx;
        xy[2 * i + 1] = b * x + a * y + ty;
    }
}

Shape Similarity::apply(const Shape& s) const {
    Shape r = s;
    applyInPlace(r.data(), int(r.size() / 2));
    return r;
}

Eigen::Vector2f centroid(const Shape& s) {
    const auto pts = Eigen::Map<const Eigen::Matrix2Xf>(s.data(), 2, s.size() / 2);
    return pts.rowwise().mean();
}

Similarity alignSimilarity(const Shape& from, const Shape& to) {
    if (from.size() != to.size() || from.size() % 2 || from.size() == 0)
        throw std::invalid_argument("alignSimilarity: shapes of " + std::to_string(from.size()) + " and " +
                                    std::to_string(to.size()) + " coordinates cannot be aligned");
    const int n = int(from.size() / 2);
    const auto p = Eigen::Map<const Eigen::Matrix2Xf>(from.data(), 2, n);
    const auto q = Eigen::Map<const Eigen::Matrix2Xf>(to.data(), 2, n);
    const Eigen::Vector2f cp = p.rowwise().mean(), cq = q.rowwise().mean();
    // Closed form in centred coordinates (double: shapes in pixels square to ~1e5).
    double sxx = 0, sdot = 0, scross = 0;
    for (int i = 0; i < n; ++i) {
        const double px = p(0, i) - cp.x(), py = p(1, i) - cp.y();
        const double qx = q(0, i) - cq.x(), qy = q(1, i) - cq.y();
        sxx += px * px + py * py;
        sdot += px * qx + py * qy;
        scross += px * qy - py * qx;
    }
    if (sxx < 1e-12) throw std::invalid_argument("alignSimilarity: the source shape has all points at one place");
    Similarity t;
    t.a = float(sdot / sxx);
    t.b = float(scross / sxx);
    t.tx = cq.x() - (t.a * cp.x() - t.b * cp.y());
    t.ty = cq.y() - (t.b * cp.x() + t.a * cp.y());
    return t;
}

namespace {

// Centred at the origin with unit norm.
Shape normalised(const Shape& s) {
    Shape r = s;
    const Eigen::Vector2f c = centroid(s);
    for (int i = 0; i < r.size() / 2; ++i) {
        r[2 * i] -= c.x();
        r[2 * i + 1] -= c.y();
    }
    const float n = r.norm();
    if (n < 1e-12f) throw std::invalid_argument("generalisedProcrustes: a shape has all points at one place");
    return r / n;
}

}  // namespace

ProcrustesResult generalisedProcrustes(const std::vector<Shape>& shapes, int maxIterations, float tolerance) {
    if (shapes.empty()) throw std::invalid_argument("generalisedProcrustes: no shapes");
    for (const auto& s : shapes)
        if (s.size() != shapes[0].size())
            throw std::invalid_argument("generalisedProcrustes: shapes differ in their number of points");
    ProcrustesResult r;
    r.mean = normalised(shapes[0]);
    std::vector<Shape> aligned(shapes.size());
    for (r.iterations = 1; r.iterations <= maxIterations; ++r.iterations) {
        Shape sum = Shape::Zero(r.mean.size());
        for (size_t i = 0; i < shapes.size(); ++i) {
            aligned[i] = alignSimilarity(shapes[i], r.mean).apply(shapes[i]);
            sum += aligned[i];
        }
        // Re-normalise and rotate back onto the previous mean so the frame stays put.
        Shape next = normalised(sum);
        next = alignSimilarity(next, r.mean).apply(next);
        next = normalised(next);
        const float moved = (next - r.mean).norm();
        r.mean = next;
        if (moved < tolerance) break;
    }
    r.iterations = std::min(r.iterations, maxIterations);
    r.poses.reserve(shapes.size());
    for (const auto& s : shapes) r.poses.push_back(alignSimilarity(r.mean, s));
    return r;
}

}  // namespace mp::aam
