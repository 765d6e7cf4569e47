#pragma once

#include <filesystem>

#include "geometry/triangle_mesh.hpp"

namespace bullseye::pipeline {

// A triangle mesh file in any format assimp reads (STL, OBJ, PLY, OFF, ...), in RAS
// millimetres: all meshes of the file merged, identical vertices joined, polygons
// triangulated, points and lines dropped. Throws bullseye::InputError naming the file.
TriangleMesh readTriangleMesh(const std::filesystem::path& file);

// Writes a mesh as Wavefront OBJ (.obj) or ASCII PLY (.ply), beside the destination
// first and then renamed.
void writeTriangleMesh(const TriangleMesh& mesh, const std::filesystem::path& file);

}  // namespace bullseye::pipeline
