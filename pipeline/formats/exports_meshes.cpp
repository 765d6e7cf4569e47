#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <unordered_map>

#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

#include <Eigen/Geometry>

#include "errors.hpp"
#include "formats/exports.hpp"
#include "formats/staged_output.hpp"
#include "palette.hpp"

namespace bullseye::pipeline {

namespace fs = std::filesystem;

namespace {

// An aiScene owning one triangle mesh (and the one material glTF needs).
std::unique_ptr<aiScene> makeScene(const TriangleMesh& mesh, const std::vector<Rgb>& colours) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode();
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh() };
  aiMesh* m = scene->mMeshes[0];
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  m->mVertices = new aiVector3D[m->mNumVertices];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()),
                                 static_cast<ai_real>(v.z()));
  }
  // Area-weighted vertex normals (viewers shade with them).
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (mesh.vertices[static_cast<std::size_t>(t[1])] -
                               mesh.vertices[static_cast<std::size_t>(t[0])])
                                  .cross(mesh.vertices[static_cast<std::size_t>(t[2])] -
                                         mesh.vertices[static_cast<std::size_t>(t[0])]);
    for (int k = 0; k < 3; ++k)
      normals[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] += n;
  }
  m->mNormals = new aiVector3D[m->mNumVertices];
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const double len = normals[i].norm();
    const Eigen::Vector3d n =
        len > 0.0 ? Eigen::Vector3d(normals[i] / len) : Eigen::Vector3d::UnitZ();
    m->mNormals[i] = aiVector3D(static_cast<ai_real>(n.x()), static_cast<ai_real>(n.y()),
                                static_cast<ai_real>(n.z()));
  }
  if (!colours.empty()) {
    m->mColors[0] = new aiColor4D[m->mNumVertices];
    for (std::size_t i = 0; i < colours.size(); ++i)
      m->mColors[0][i] =
          aiColor4D(colours[i][0] / 255.0f, colours[i][1] / 255.0f, colours[i][2] / 255.0f, 1.0f);
  }
  m->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  m->mFaces = new aiFace[m->mNumFaces];
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    aiFace& face = m->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k)
      face.mIndices[k] = static_cast<unsigned>(mesh.triangles[f][static_cast<std::size_t>(k)]);
  }
  return scene;
}

// 3D Slicer takes the frame of a mesh file from "SPACE=RAS" in its header.
void markSpaceRas(std::string& bytes, const std::string& ext) {
  if (ext == ".stl" && bytes.size() >= 84) {
    std::string header = "SPACE=RAS bullseye mesh, millimetres";
    header.resize(80, ' ');
    bytes.replace(0, 80, header);
  } else if (ext == ".ply") {
    const std::size_t format = bytes.find("\nformat ");
    const std::size_t eol = format == std::string::npos ? format : bytes.find('\n', format + 1);
    if (eol == std::string::npos)
      return;
    bytes.insert(eol + 1, "comment SPACE=RAS\ncomment bullseye mesh, RAS millimetres\n");
  }
}

}  // namespace

ColouredMesh validSurfaceMesh(const TriangleMesh& airway, const EvaluationRecord& evaluation,
                              const std::string& where) {
  ColouredMesh out;
  std::unordered_map<int, int> remap;
  std::vector<double> distance_sum;  // per vertex: its triangles' boundary distances
  std::vector<int> triangle_count;
  double max_distance = 0.0;
  for (std::size_t k = 0; k < evaluation.valid_triangles.size(); ++k) {
    const int id = evaluation.valid_triangles[k];
    if (static_cast<std::size_t>(id) >= airway.triangles.size())
      throw InputError(where + ".evaluation.valid_triangles: triangle " + std::to_string(id) +
                       " is not in the airway mesh (" + std::to_string(airway.triangles.size()) +
                       " triangles)");
    const double distance = evaluation.boundary_distance_mm[k];
    max_distance = std::max(max_distance, distance);
    std::array<int, 3> t{};
    for (int c = 0; c < 3; ++c) {
      const int old = airway.triangles[static_cast<std::size_t>(id)][static_cast<std::size_t>(c)];
      const auto [it, inserted] = remap.emplace(old, static_cast<int>(out.mesh.vertices.size()));
      if (inserted) {
        out.mesh.vertices.push_back(airway.vertices[static_cast<std::size_t>(old)]);
        distance_sum.push_back(0.0);
        triangle_count.push_back(0);
      }
      distance_sum[static_cast<std::size_t>(it->second)] += distance;
      ++triangle_count[static_cast<std::size_t>(it->second)];
      t[static_cast<std::size_t>(c)] = it->second;
    }
    out.mesh.triangles.push_back(t);
  }
  out.colours.reserve(out.mesh.vertices.size());
  for (std::size_t v = 0; v < out.mesh.vertices.size(); ++v) {
    const palette::Colour c =
        palette::robustness(distance_sum[v] / triangle_count[v], max_distance);
    out.colours.push_back({static_cast<std::uint8_t>(std::lround(255.0 * c[0])),
                           static_cast<std::uint8_t>(std::lround(255.0 * c[1])),
                           static_cast<std::uint8_t>(std::lround(255.0 * c[2]))});
  }
  return out;
}

ColouredMesh startRegionMesh(const TriangleMesh& airway, const StartRegionRecord& region,
                             const std::string& where) {
  ColouredMesh out;
  const auto add = [&](const std::array<Eigen::Vector3d, 3>& corners, int plan) {
    const palette::Colour c = palette::regionPlan(plan);
    const Rgb rgb = {static_cast<std::uint8_t>(std::lround(255.0 * c[0])),
                     static_cast<std::uint8_t>(std::lround(255.0 * c[1])),
                     static_cast<std::uint8_t>(std::lround(255.0 * c[2]))};
    const int first = static_cast<int>(out.mesh.vertices.size());
    for (const Eigen::Vector3d& corner : corners) {
      out.mesh.vertices.push_back(corner);
      out.colours.push_back(rgb);
    }
    out.mesh.triangles.push_back({first, first + 1, first + 2});
  };
  const RegionSurfaceRecord& u = region.surface;
  for (std::size_t k = 0; k < u.valid_triangles.size(); ++k) {
    const int id = u.valid_triangles[k];
    if (static_cast<std::size_t>(id) >= airway.triangles.size())
      throw InputError(where + ".start_region.valid_triangles: triangle " + std::to_string(id) +
                       " is not in the airway mesh (" + std::to_string(airway.triangles.size()) +
                       " triangles)");
    const auto t = static_cast<std::size_t>(id);
    add({airway.corner(t, 0), airway.corner(t, 1), airway.corner(t, 2)}, u.triangle_plans[k]);
  }
  for (const RegionPieceRecord& piece : u.valid_pieces)
    add(piece.corners, piece.plan);
  return out;
}

void writeMeshFile(const fs::path& file, const TriangleMesh& mesh,
                   const std::vector<Rgb>& colours) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  // Coloured PLY is ASCII: assimp 5.2 crashes reading back its own binary PLY with colours.
  const char* format = ext == ".stl"   ? "stlb"
                       : ext == ".ply" ? (colours.empty() ? "plyb" : "ply")
                       : ext == ".glb" ? "glb2"
                                       : nullptr;
  if (!format)
    throw InputError(file.string() + ": unknown mesh format (use .stl, .ply or .glb)");
  if (mesh.triangles.empty())
    throw InputError(file.string() + ": the mesh has no triangles");
  if (!colours.empty() && colours.size() != mesh.vertices.size())
    throw std::invalid_argument(file.string() + ": one colour per vertex expected");
  if (file.has_parent_path())
    fs::create_directories(file.parent_path());
  const std::unique_ptr<aiScene> scene = makeScene(mesh, colours);
  Assimp::Exporter exporter;
  // Exported to memory and written by bullseye, so that a failed write (a full disk)
  // is seen: assimp's file exporters do not report one.
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), format);
  if (blob == nullptr || blob->next != nullptr) {
    throw OutputError(
        file.string() + ": cannot write the mesh: " +
        (blob == nullptr ? exporter.GetErrorString() : "the exporter made more than one file"));
  }
  std::string bytes(static_cast<const char*>(blob->data), blob->size);
  markSpaceRas(bytes, ext);
  writeFileAtomically(file, bytes);
}

}  // namespace bullseye::pipeline
