#include "aam/delaunay.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace mp::aam {

float signedArea(const Shape& p, const Triangle& t) {
    const double x0 = p[2 * t[0]], y0 = p[2 * t[0] + 1];
    const double x1 = p[2 * t[1]], y1 = p[2 * t[1] + 1];
    const double x2 = p[2 * t[2]], y2 = p[2 * t[2] + 1];
    return float(0.5 * ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)));
}

namespace {

struct Pt {
    double x, y;
};

struct Tri {
    std::array<int, 3> v;
    double cx, cy, r2;  // circumcircle
};

Tri makeTri(const std::vector<Pt>& p, int a, int b, int c) {
    // Orient consistently (positive signed area) so the output needs no fix-up.
    const double cross = (p[b].x - p[a].x) * (p[c].y - p[a].y) - (p[c].x - p[a].x) * (p[b].y - p[a].y);
    if (cross < 0) std::swap(b, c);
    const double ax = p[a].x, ay = p[a].y, bx = p[b].x, by = p[b].y, cx = p[c].x, cy = p[c].y;
    const double d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
    const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    Tri t{{a, b, c}, 0, 0, 0};
    t.cx = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d;
    t.cy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d;
    t.r2 = (ax - t.cx) * (ax - t.cx) + (ay - t.cy) * (ay - t.cy);
    return t;
}

}  // namespace

std::vector<Triangle> delaunay(const Shape& points, float minAreaFraction) {
    const int n = int(points.size() / 2);
    if (n < 3 || points.size() % 2) throw std::invalid_argument("delaunay: needs at least 3 points");
    std::vector<Pt> p(n);
    double minX = 1e300, minY = 1e300, maxX = -1e300, maxY = -1e300;
    for (int i = 0; i < n; ++i) {
        p[i] = {points[2 * i], points[2 * i + 1]};
        minX = std::min(minX, p[i].x), maxX = std::max(maxX, p[i].x);
        minY = std::min(minY, p[i].y), maxY = std::max(maxY, p[i].y);
    }
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            if (p[i].x == p[j].x && p[i].y == p[j].y)
                throw std::invalid_argument("delaunay: points " + std::to_string(i) + " and " + std::to_string(j) +
                                            " coincide");
    // A super-triangle far outside the points; its corners are indices n..n+2.
    const double span = std::max(maxX - minX, maxY - minY) + 1, mx = (minX + maxX) / 2, my = (minY + maxY) / 2;
    p.push_back({mx - 1000 * span, my - span});
    p.push_back({mx + 1000 * span, my - span});
    p.push_back({mx, my + 1000 * span});
    std::vector<Tri> tris{makeTri(p, n, n + 1, n + 2)};

    for (int i = 0; i < n; ++i) {
        // Remove the triangles whose circumcircle holds the new point; the boundary of
        // the hole they leave is the edges used by exactly one of them.
        std::map<std::pair<int, int>, int> edges;
        std::vector<Tri> kept;
        kept.reserve(tris.size() + 2);
        for (const auto& t : tris) {
            const double dx = p[i].x - t.cx, dy = p[i].y - t.cy;
            if (dx * dx + dy * dy < t.r2) {
                for (int k = 0; k < 3; ++k) {
                    int a = t.v[k], b = t.v[(k + 1) % 3];
                    ++edges[{std::min(a, b), std::max(a, b)}];
                }
            } else {
                kept.push_back(t);
            }
        }
        for (const auto& [e, count] : edges)
            if (count == 1) kept.push_back(makeTri(p, e.first, e.second, i));
        tris.swap(kept);
    }

    std::vector<Triangle> out;
    double totalArea = 0;
    for (const auto& t : tris) {
        if (t.v[0] >= n || t.v[1] >= n || t.v[2] >= n) continue;
        out.push_back({t.v[0], t.v[1], t.v[2]});
        totalArea += std::abs(signedArea(points, out.back()));
    }
    // Only triangles with an edge on the hull may go: dropping an inner one would leave a hole.
    std::map<std::pair<int, int>, int> edgeUse;
    for (const auto& t : out)
        for (int k = 0; k < 3; ++k) ++edgeUse[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    const auto onHull = [&](const Triangle& t) {
        for (int k = 0; k < 3; ++k)
            if (edgeUse[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}] == 1) return true;
        return false;
    };
    const double minArea = minAreaFraction * totalArea / std::max<size_t>(out.size(), 1);
    out.erase(std::remove_if(out.begin(), out.end(),
                             [&](const Triangle& t) { return onHull(t) && std::abs(signedArea(points, t)) < minArea; }),
              out.end());
    return out;
}

}  // namespace mp::aam
