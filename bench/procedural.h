// Procedural test meshes for the benchmark, so it runs without the shared model corpus.
#pragma once

#include "gltflod.h"
#include "mesh_load.h"

#include <cstdint>
#include <string>

// A geodesic sphere (icosahedron, each face split into frequency^2 triangles) pushed in and out
// radially by smooth lobes and sine waves at several scales, so the simplifier meets curvature
// everywhere instead of flat regions it could empty for free. 20 * frequency^2 triangles,
// 10 * frequency^2 + 2 vertices; every position is stored once, so the mesh is closed and
// manifold (a topological sphere) with consistent outward winding. Deterministic.
gltflod::TriangleMesh makeBumpySphere(uint32_t frequency);

// The frequency whose triangle count is nearest to the wanted one.
uint32_t bumpySphereFrequency(uint64_t triangles);

struct ManifoldCheck {
    bool closed_manifold = false;  // connected, every edge in exactly two faces of opposite winding, chi = 2
    bool outward = false;          // positive enclosed volume
    std::string problem;           // first problem found, empty when both hold
    size_t vertices = 0, edges = 0, faces = 0;
    long long euler = 0;  // V - E + F
};

// Checks that a mesh is a watertight oriented topological sphere with no duplicated positions
// (a sphere torn along a seam with two copies of the seam vertices would fail).
ManifoldCheck checkClosedManifold(const gltflod::TriangleMesh& mesh);
