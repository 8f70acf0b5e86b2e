// Shape metrics (src/shape_metrics.cpp): folded area and new border edges, exact answers on
// tiny hand-built meshes.
#include <gltflod.h>

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

using gltflod::BorderEdges;
using gltflod::FoldedArea;
using gltflod::MeshView;

namespace {

struct Mesh {
    std::vector<float> p;
    std::vector<uint32_t> i;
    MeshView view() const { return {p.data(), p.size() / 3, 12, i.data(), i.size()}; }
    uint32_t add(float x, float y, float z) {
        p.push_back(x), p.push_back(y), p.push_back(z);
        return uint32_t(p.size() / 3 - 1);
    }
    void tri(uint32_t a, uint32_t b, uint32_t c) { i.push_back(a), i.push_back(b), i.push_back(c); }
};

// The corner tetrahedron 0 = origin, 1 = x, 2 = y, 3 = z, outward winding: three faces of area
// 1/2 on the coordinate planes, the slanted face (1, 2, 3) of area sqrt(3)/2.
Mesh tetrahedron() {
    Mesh m;
    m.add(0, 0, 0), m.add(1, 0, 0), m.add(0, 1, 0), m.add(0, 0, 1);
    m.tri(0, 2, 1), m.tri(0, 1, 3), m.tri(0, 3, 2), m.tri(1, 2, 3);
    return m;
}

// The unit cube, 8 shared corners, 12 outward triangles; `skip` leaves out one side (2 triangles,
// 0..5 = -z, +z, -y, +y, -x, +x) or none (-1). With `unwelded`, every side has its own 4 corners.
Mesh box(int skip = -1, bool unwelded = false) {
    Mesh m;
    // corner k at (k & 1, k >> 1 & 1, k >> 2 & 1)
    const uint32_t sides[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    if (!unwelded)
        for (uint32_t k = 0; k < 8; ++k) m.add(float(k & 1), float(k >> 1 & 1), float(k >> 2 & 1));
    for (int s = 0; s < 6; ++s) {
        if (s == skip) continue;
        uint32_t q[4];
        for (int c = 0; c < 4; ++c) {
            uint32_t k = sides[s][c];
            q[c] = unwelded ? m.add(float(k & 1), float(k >> 1 & 1), float(k >> 2 & 1)) : k;
        }
        m.tri(q[0], q[1], q[2]), m.tri(q[0], q[2], q[3]);
    }
    return m;
}

// 3 --- 4 --- 5
// |  \  |  \  |     a 2 x 1 strip of quads in z = 0, facing +z
// 0 --- 1 --- 2
Mesh strip() {
    Mesh m;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) m.add(float(x), float(y), 0);
    m.tri(0, 1, 4), m.tri(0, 4, 3), m.tri(1, 2, 5), m.tri(1, 5, 4);
    return m;
}

}  // namespace

TEST_CASE("shape metrics: a tetrahedron against itself has no folds and no new borders") {
    Mesh t = tetrahedron();
    FoldedArea f = gltflod::foldedArea(t.view(), t.view());
    CHECK(f.faces == 4);
    CHECK(f.folded_faces == 0);
    CHECK(f.folded_area == 0);
    CHECK(f.fraction == 0);
    CHECK(f.level_area == doctest::Approx(1.5 + std::sqrt(3.0) / 2).epsilon(1e-12));
    CHECK(f.original_area == f.level_area);
    BorderEdges e = gltflod::newBorderEdges(t.view(), t.view());
    CHECK(e.original_border_edges == 0);
    CHECK(e.level_border_edges == 0);
    CHECK(e.new_border_edges == 0);
    CHECK(e.new_nonmanifold_edges == 0);
}

TEST_CASE("shape metrics: one flipped face of the tetrahedron is exactly its area folded") {
    Mesh t = tetrahedron(), flipped = tetrahedron();
    std::swap(flipped.i[10], flipped.i[11]);  // (1, 2, 3) -> (1, 3, 2): the slanted face
    const double big = std::sqrt(3.0) / 2, total = 1.5 + big;
    for (uint32_t s : {1u, 4u, 7u}) {
        CAPTURE(s);
        FoldedArea f = gltflod::foldedArea(t.view(), flipped.view(), {s});
        CHECK(f.folded_faces == 1);
        CHECK(f.folded_area == doctest::Approx(big).epsilon(1e-12));
        CHECK(f.fraction == doctest::Approx(big / total).epsilon(1e-12));
        CHECK(f.fraction_of_original == doctest::Approx(big / total).epsilon(1e-12));
    }
    // A small face flipped instead: 0.5 of the area.
    Mesh small = tetrahedron();
    std::swap(small.i[1], small.i[2]);  // (0, 2, 1) -> (0, 1, 2)
    FoldedArea f = gltflod::foldedArea(t.view(), small.view());
    CHECK(f.folded_area == doctest::Approx(0.5).epsilon(1e-12));
    // Winding is not topology: no new border or non-manifold edges.
    BorderEdges e = gltflod::newBorderEdges(t.view(), flipped.view());
    CHECK(e.new_border_edges == 0);
    CHECK(e.new_nonmanifold_edges == 0);
}

TEST_CASE("shape metrics: a face split between a facing and an opposed original counts by its samples") {
    // Original: the square [0,2] x [0,1] in z = 0, its left half facing +z, its right half -z.
    Mesh o;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x) o.add(float(x), float(y), 0);
    o.tri(0, 1, 4), o.tri(0, 4, 3);  // left, +z
    o.tri(1, 5, 2), o.tri(1, 4, 5);  // right, -z
    // Level: the whole square as two +z triangles; the diagonal (0,0)-(2,1) crosses both halves.
    Mesh l;
    l.add(0, 0, 0), l.add(2, 0, 0), l.add(2, 1, 0), l.add(0, 1, 0);
    l.tri(0, 1, 2), l.tri(0, 2, 3);
    FoldedArea coarse = gltflod::foldedArea(o.view(), l.view(), {1});  // centroids (4/3, 1/3), (2/3, 2/3)
    CHECK(coarse.folded_faces == 1);
    CHECK(coarse.fraction == doctest::Approx(0.5).epsilon(1e-12));
    // With finer samples both faces are split; the folded area tends to the right half's area, 1.
    FoldedArea fine = gltflod::foldedArea(o.view(), l.view(), {64});
    CHECK(fine.folded_faces == 2);
    CHECK(fine.level_area == doctest::Approx(2.0).epsilon(1e-12));
    CHECK(fine.folded_area == doctest::Approx(1.0).epsilon(0.02));
    // Coincident back-to-back faces in the original are no fold: the facing one is taken.
    Mesh two = l;
    two.tri(0, 2, 1), two.tri(0, 3, 2);
    CHECK(gltflod::foldedArea(two.view(), l.view()).folded_area == 0);
}

TEST_CASE("shape metrics: back-to-back sheets a few float steps apart are coincident, farther apart they are not") {
    // Original: the unit square facing +z at z = 0 and, above it at z = d, the same square facing
    // -z (a two-sided card whose sheets rounding set apart). Level: the square facing +z at
    // z = 0.25, nearer to the upper sheet by d. A level face there is folded only when d is more
    // than the float data can tell from 0: 16 x FLT_EPSILON x the largest coordinate (1 here).
    auto card = [](float d) {
        Mesh m;
        m.add(0, 0, 0), m.add(1, 0, 0), m.add(1, 1, 0), m.add(0, 1, 0);
        m.add(0, 0, d), m.add(1, 0, d), m.add(1, 1, d), m.add(0, 1, d);
        m.tri(0, 1, 2), m.tri(0, 2, 3);  // +z
        m.tri(4, 6, 5), m.tri(4, 7, 6);  // -z
        return m;
    };
    Mesh l;
    l.add(0, 0, 0.25f), l.add(1, 0, 0.25f), l.add(1, 1, 0.25f), l.add(0, 1, 0.25f);
    l.tri(0, 1, 2), l.tri(0, 2, 3);
    const float ulp = std::ldexp(1.0f, -23);  // FLT_EPSILON: one float step at 1
    CHECK(gltflod::foldedArea(card(4 * ulp).view(), l.view()).folded_area == 0);
    CHECK(gltflod::foldedArea(card(15 * ulp).view(), l.view()).folded_area == 0);
    FoldedArea apart = gltflod::foldedArea(card(64 * ulp).view(), l.view());
    CHECK(apart.folded_area == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(gltflod::foldedArea(card(1e-3f).view(), l.view()).folded_area == doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("shape metrics: zero-area faces are skipped") {
    Mesh t = tetrahedron(), l = tetrahedron();
    l.tri(0, 0, 1);                       // repeated index
    uint32_t m = l.add(0.5f, 0, 0);       // on the edge 0-1
    l.tri(0, m, 1);                       // collinear
    FoldedArea f = gltflod::foldedArea(t.view(), l.view());
    CHECK(f.faces == 4);
    CHECK(f.folded_area == 0);
    // Against an original of zero-area faces only, nothing is folded.
    Mesh flat;
    flat.add(0, 0, 0), flat.add(1, 0, 0), flat.add(2, 0, 0);
    flat.tri(0, 1, 2);
    FoldedArea g = gltflod::foldedArea(flat.view(), t.view());
    CHECK(g.folded_area == 0);
    CHECK(g.original_area == 0);
    CHECK(g.fraction_of_original == 0);
}

TEST_CASE("shape metrics: a quad with a face removed opens one border edge") {
    // 3 --- 2
    // |   / |     (0, 1, 2) and (0, 2, 3); the level keeps (0, 1, 2): the diagonal 0-2 is a new
    // 0 --- 1     border edge, 0-1 and 1-2 were borders already.
    Mesh q;
    q.add(0, 0, 0), q.add(1, 0, 0), q.add(1, 1, 0), q.add(0, 1, 0);
    q.tri(0, 1, 2), q.tri(0, 2, 3);
    Mesh l = q;
    l.i.resize(3);
    BorderEdges e = gltflod::newBorderEdges(q.view(), l.view());
    CHECK(e.original_border_edges == 4);
    CHECK(e.level_border_edges == 3);
    CHECK(e.new_border_edges == 1);
    // Both ends of 0-2 are on the original's one border loop: a chord, not an opening. Its
    // midpoint is 0.5 from the square's sides: the corner cut off leaves that gap.
    CHECK(e.opened_border_edges == 0);
    CHECK(e.max_border_gap == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(gltflod::foldedArea(q.view(), l.view()).folded_area == 0);
}

TEST_CASE("shape metrics: a hole in a grid opens border edges") {
    // 6 --- 7 --- 8
    // |   / |   / |     a 2 x 2 grid in z = 0; quad with lower-left corner a gets (a, a+1, a+4)
    // 3 --- 4 --- 5     and (a, a+4, a+3)
    // |   / |   / |
    // 0 --- 1 --- 2
    Mesh g;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x) g.add(float(x), float(y), 0);
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 2; ++x) {
            uint32_t a = 3 * y + x;
            g.tri(a, a + 1, a + 4), g.tri(a, a + 4, a + 3);
        }
    // Remove (0, 4, 3), the upper triangle of the lower-left quad: its edges are 0-4 (inner),
    // 4-3 (inner) and 3-0 (a border). 0-4 and 4-3 become border edges; 4 is an inner vertex.
    Mesh l = g;
    l.i.erase(l.i.begin() + 3, l.i.begin() + 6);
    BorderEdges e = gltflod::newBorderEdges(g.view(), l.view());
    CHECK(e.original_border_edges == 8);
    CHECK(e.level_border_edges == 9);  // 8 - (3-0) + (0-4) + (4-3)
    CHECK(e.new_border_edges == 2);
    CHECK(e.opened_border_edges == 2);
}

TEST_CASE("shape metrics: a closed box against the box with one side missing") {
    Mesh closed = box();
    for (int side = 0; side < 6; ++side) {
        CAPTURE(side);
        Mesh open = box(side);
        BorderEdges e = gltflod::newBorderEdges(closed.view(), open.view());
        CHECK(e.original_border_edges == 0);
        CHECK(e.level_border_edges == 4);  // the rim; the missing side's diagonal is gone entirely
        CHECK(e.new_border_edges == 4);
        CHECK(e.opened_border_edges == 4);
        CHECK(std::isinf(e.max_border_gap));  // no original border to measure the gap from
        CHECK(e.new_nonmanifold_edges == 0);
        // The other way round, nothing is new: the open box's rim is not a border of the closed one.
        CHECK(gltflod::newBorderEdges(open.view(), closed.view()).new_border_edges == 0);
        CHECK(gltflod::foldedArea(closed.view(), open.view()).folded_area == 0);
    }
    // Unwelded corners (every side its own vertices) weld by position: the same answers.
    BorderEdges u = gltflod::newBorderEdges(box(-1, true).view(), box(2, true).view());
    CHECK(u.original_border_edges == 0);
    CHECK(u.new_border_edges == 4);
    // -0 and +0 are one position.
    Mesh negative = box(2);
    for (float& c : negative.p)
        if (c == 0) c = -0.0f;
    CHECK(gltflod::newBorderEdges(closed.view(), negative.view()).new_border_edges == 4);
    CHECK(gltflod::newBorderEdges(closed.view(), box(-1, true).view()).new_border_edges == 0);
    Mesh negative_closed = box();
    for (float& c : negative_closed.p)
        if (c == 0) c = -0.0f;
    CHECK(gltflod::newBorderEdges(closed.view(), negative_closed.view()).new_border_edges == 0);
    CHECK(gltflod::newBorderEdges(closed.view(), negative_closed.view()).level_border_edges == 0);
}

TEST_CASE("shape metrics: a border collapse shortens the border without opening it") {
    // strip() with vertex 1 collapsed onto 0: (0, 1, 4) vanishes, (1, 2, 5) -> (0, 2, 5),
    // (1, 5, 4) -> (0, 5, 4). The border edge 0-2 is new, but it joins two vertices of the
    // original's one border loop.
    Mesh s = strip();
    Mesh l;
    l.p = s.p;
    l.tri(0, 4, 3), l.tri(0, 2, 5), l.tri(0, 5, 4);
    BorderEdges e = gltflod::newBorderEdges(s.view(), l.view());
    CHECK(e.original_border_edges == 6);
    CHECK(e.level_border_edges == 5);
    CHECK(e.new_border_edges == 1);
    CHECK(e.opened_border_edges == 0);
    CHECK(e.max_border_gap == 0);  // 0-1-2 is straight: the chord lies on it
    // With 1 pulled out to (1, -0.25), the same collapse cuts a corner off the border: the
    // chord's point (1, 0) is 0.25 / |(1, -0.25)| from the edge 0-1 (and from 1-2).
    Mesh bent = s;
    bent.p[4] = -0.25f;
    Mesh lb = l;
    lb.p = bent.p;
    BorderEdges g = gltflod::newBorderEdges(bent.view(), lb.view());
    CHECK(g.new_border_edges == 1);
    CHECK(g.opened_border_edges == 0);
    CHECK(g.max_border_gap == doctest::Approx(0.25 / std::sqrt(1.0625)).epsilon(1e-9));
    CHECK(gltflod::foldedArea(s.view(), l.view()).folded_area == 0);
}

TEST_CASE("shape metrics: a third face on an edge is a new non-manifold edge") {
    Mesh t = tetrahedron(), l = tetrahedron();
    uint32_t f = l.add(1, 1, -1);
    l.tri(0, 1, f);  // a fin on edge 0-1
    BorderEdges e = gltflod::newBorderEdges(t.view(), l.view());
    CHECK(e.level_nonmanifold_edges == 1);
    CHECK(e.new_nonmanifold_edges == 1);
    CHECK(e.new_border_edges == 2);     // 1-f and f-0
    CHECK(e.opened_border_edges == 2);  // the tetrahedron has no border
    CHECK(gltflod::newBorderEdges(l.view(), l.view()).new_nonmanifold_edges == 0);
}

TEST_CASE("shape metrics: a face turned by 100 degrees is folded, one turned by 80 is not") {
    // Original: the unit square in z = 0 facing +z (every nearest face has normal +z). Level: two
    // triangles hinged on the x axis, each (0,0,0), (1,0,0), (0.5, 0.5 cos a, 0.5 sin a), whose
    // normal (0, -sin a, cos a) is turned by a from +z; area 1/4 each. A face is folded when its
    // normal and its nearest original face's are more than 90 degrees apart (dot < 0): the one
    // turned by 100 degrees (dot = cos 100 = -0.17) is, whole; the one turned by 80 is not.
    Mesh o;
    o.add(0, 0, 0), o.add(1, 0, 0), o.add(1, 1, 0), o.add(0, 1, 0);
    o.tri(0, 1, 2), o.tri(0, 2, 3);
    const double deg = 3.14159265358979323846 / 180;
    Mesh l;
    for (double a : {100 * deg, 80 * deg}) {
        uint32_t p = l.add(0, 0, 0), q = l.add(1, 0, 0);
        uint32_t r = l.add(0.5f, float(0.5 * std::cos(a)), float(0.5 * std::sin(a)));
        l.tri(p, q, r);
    }
    for (uint32_t s : {1u, 4u}) {
        CAPTURE(s);
        FoldedArea f = gltflod::foldedArea(o.view(), l.view(), {s});
        CHECK(f.faces == 2);
        CHECK(f.level_area == doctest::Approx(0.5).epsilon(1e-6));
        CHECK(f.folded_faces == 1);
        CHECK(f.folded_area == doctest::Approx(0.25).epsilon(1e-6));
        CHECK(f.fraction == doctest::Approx(0.5).epsilon(1e-6));
    }
}
