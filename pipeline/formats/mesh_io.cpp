#include "formats/mesh_io.hpp"

#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "errors.hpp"
#include "formats/staged_output.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

TriangleMesh readTriangleMesh(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec))
    throw InputError(file.string() + ": mesh file not found");
  Assimp::Importer importer;
  // Keep coordinates as stored: no unit scaling, no axis conversion.
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_JoinIdenticalVertices | aiProcess_Triangulate |
                                           aiProcess_SortByPType | aiProcess_FindDegenerates |
                                           aiProcess_PreTransformVertices);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw InputError(file.string() + ": cannot read the mesh: " + importer.GetErrorString());
  }
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < part->mNumVertices; ++v) {
      const aiVector3D& p = part->mVertices[v];
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3)
        continue;  // points and lines
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                                base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.triangles.empty())
    throw InputError(file.string() + ": the mesh has no triangles");
  try {
    mesh.validate();
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": invalid mesh: " + e.what());
  }
  return mesh;
}

void writeTriangleMesh(const TriangleMesh& mesh, const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext != ".obj" && ext != ".ply") {
    throw InputError(file.string() + ": unknown mesh format (use .obj or .ply)");
  }
  if (file.has_parent_path())
    fs::create_directories(file.parent_path());
  const fs::path partial = file.parent_path() / ("." + file.stem().string() + ".partial-" +
                                                 std::to_string(::getpid()) + ext);
  try {
    std::ofstream out(partial);
    if (!out)
      throw OutputError("cannot write " + file.string() + ": " + std::strerror(errno));
    out << std::setprecision(9);
    if (ext == ".ply") {
      out << "ply\nformat ascii 1.0\ncomment bullseye mesh, RAS mm\nelement vertex "
          << mesh.vertices.size() << "\nproperty double x\nproperty double y\nproperty double z\n"
          << "element face " << mesh.triangles.size()
          << "\nproperty list uchar int vertex_indices\n"
          << "end_header\n";
      for (const auto& v : mesh.vertices)
        out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
      for (const auto& t : mesh.triangles)
        out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    } else {
      out << "# bullseye mesh, RAS mm\n";
      for (const auto& v : mesh.vertices)
        out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
      for (const auto& t : mesh.triangles) {
        out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
      }
    }
    finishWriting(out, file);
  } catch (...) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw;
  }
  fs::rename(partial, file);
}

}  // namespace bullseye::pipeline
