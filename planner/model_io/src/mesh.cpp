// Mesh files through Assimp, convex pieces through Qhull, and the process-wide mesh cache.

#include "uamp/model_io/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <tuple>
#include <utility>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace uamp::planner {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Convex hulls.

// Qhull writes its diagnostics to a FILE*; keep them off the console.
class NullFile {
 public:
  NullFile() : file_(std::fopen("/dev/null", "w")) {}
  ~NullFile() {
    if (file_) std::fclose(file_);
  }
  NullFile(const NullFile&) = delete;
  NullFile& operator=(const NullFile&) = delete;
  FILE* get() const { return file_; }

 private:
  FILE* file_;
};

// Runs Qhull on `points` and converts the hull; null when Qhull finds the input degenerate.
std::shared_ptr<const TriangleMesh> RunQhull(const std::vector<Eigen::Vector3d>& points) {
  std::vector<coordT> coordinates;
  coordinates.reserve(3 * points.size());
  for (const Eigen::Vector3d& p : points)
    coordinates.insert(coordinates.end(), {p.x(), p.y(), p.z()});
  NullFile null_file;
  if (null_file.get() == nullptr) return nullptr;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, null_file.get());
  // "Qt": triangulated output. No input scaling options: the hull keeps the input coordinates.
  char command[] = "qhull Qt";
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coordinates.data(),
                                     False, command, nullptr, null_file.get());
  std::shared_ptr<TriangleMesh> hull;
  if (exit_code == 0) {
    hull = std::make_shared<TriangleMesh>();
    std::vector<int> hull_index(points.size(), -1);
    for (facetT* facet = qh->facet_list; facet != nullptr && facet->next != nullptr;
         facet = facet->next) {
      if (facet->vertices == nullptr || qh_setsize(qh, facet->vertices) != 3) continue;
      std::array<int, 3> corner{};
      for (int c = 0; c < 3; ++c) {
        auto* vertex = static_cast<vertexT*>(facet->vertices->e[c].p);
        const int id = qh_pointid(qh, vertex->point);
        if (id < 0 || id >= static_cast<int>(points.size())) {
          hull.reset();
          break;
        }
        if (hull_index[id] < 0) {
          hull_index[id] = static_cast<int>(hull->vertices.size());
          hull->vertices.push_back(points[id]);
        }
        corner[c] = hull_index[id];
      }
      if (!hull) break;
      const Eigen::Vector3d& a = hull->vertices[corner[0]];
      const Eigen::Vector3d& b = hull->vertices[corner[1]];
      const Eigen::Vector3d& c = hull->vertices[corner[2]];
      const Eigen::Vector3d outward(facet->normal[0], facet->normal[1], facet->normal[2]);
      if ((b - a).cross(c - a).dot(outward) < 0.0) std::swap(corner[1], corner[2]);
      hull->triangles.emplace_back(corner[0], corner[1], corner[2]);
    }
    if (hull && (hull->triangles.size() < 4 || hull->vertices.size() < 4)) hull.reset();
  }
  qh_freeqhull(qh, !qh_ALL);
  int current_long = 0;
  int total_long = 0;
  qh_memfreeshort(qh, &current_long, &total_long);
  return hull;
}

// ---------------------------------------------------------------------------------------------
// Reading files.

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d T;
  T << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return T;
}

std::shared_ptr<MeshAsset> ReadMeshFile(const std::string& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  // ROS convention: the file's z axis is up; do not rotate Y-up COLLADA files.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Positions only: without normals and texture coordinates, identical positions are joined.
  importer.SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_ValidateDataStructure | aiProcess_RemoveComponent | aiProcess_Triangulate |
                aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr) {
    throw MeshError(path, "cannot read mesh file '" + path + "': " + importer.GetErrorString());
  }
  if (scene->mRootNode == nullptr) {
    throw MeshError(path, "mesh file '" + path + "' has no scene nodes");
  }

  auto asset = std::make_shared<MeshAsset>();
  asset->path = path;
  asset->scale = scale;
  auto merged = std::make_shared<TriangleMesh>();

  // Depth-first over the node tree with accumulated transforms (an explicit stack: a file's
  // nesting depth must not decide whether we overflow the call stack).
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack;
  stack.emplace_back(scene->mRootNode, Eigen::Matrix4d::Identity());
  while (!stack.empty()) {
    const auto [node, X_parent] = stack.back();
    stack.pop_back();
    const Eigen::Matrix4d X = X_parent * ToEigen(node->mTransformation);
    for (unsigned int m = 0; m < node->mNumMeshes; ++m) {
      const unsigned int mesh_index = node->mMeshes[m];
      if (mesh_index >= scene->mNumMeshes) continue;
      const aiMesh* source = scene->mMeshes[mesh_index];
      if (source == nullptr || source->mVertices == nullptr) continue;
      auto piece = std::make_shared<TriangleMesh>();
      piece->vertices.reserve(source->mNumVertices);
      for (unsigned int v = 0; v < source->mNumVertices; ++v) {
        const aiVector3D& p = source->mVertices[v];
        const Eigen::Vector4d p_G = X * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
        const Eigen::Vector3d vertex = p_G.head<3>().cwiseProduct(scale);
        if (!vertex.allFinite()) {
          throw MeshError(path, "mesh file '" + path + "' has a non-finite vertex");
        }
        piece->vertices.push_back(vertex);
      }
      for (unsigned int f = 0; f < source->mNumFaces; ++f) {
        const aiFace& face = source->mFaces[f];
        if (face.mNumIndices != 3) continue;
        bool in_range = true;
        for (int c = 0; c < 3; ++c) in_range = in_range && face.mIndices[c] < source->mNumVertices;
        if (!in_range) continue;
        piece->triangles.emplace_back(static_cast<int>(face.mIndices[0]),
                                      static_cast<int>(face.mIndices[1]),
                                      static_cast<int>(face.mIndices[2]));
      }
      if (piece->triangles.empty()) continue;
      const int offset = static_cast<int>(merged->vertices.size());
      merged->vertices.insert(merged->vertices.end(), piece->vertices.begin(),
                              piece->vertices.end());
      for (const Eigen::Vector3i& t : piece->triangles) {
        merged->triangles.push_back(t + Eigen::Vector3i::Constant(offset));
      }
      asset->pieces.push_back(std::move(piece));
    }
    for (unsigned int c = 0; c < node->mNumChildren; ++c) {
      if (node->mChildren[c] != nullptr) stack.emplace_back(node->mChildren[c], X);
    }
  }
  if (merged->triangles.empty()) {
    throw MeshError(path, "mesh file '" + path + "' holds no triangles");
  }
  asset->mesh = std::move(merged);

  for (std::size_t i = 0; i < asset->pieces.size(); ++i) {
    std::shared_ptr<const TriangleMesh> hull = ConvexHull(asset->pieces[i]->vertices);
    if (!hull) continue;  // Degenerate (flat) pieces have no volume to hull.
    asset->convex_pieces.push_back(std::move(hull));
    asset->convex_piece_source.push_back(static_cast<int>(i));
  }
  return asset;
}

// ---------------------------------------------------------------------------------------------
// The cache.

struct CacheKey {
  std::string path;
  std::array<double, 3> scale;
  bool operator<(const CacheKey& other) const {
    return std::tie(path, scale) < std::tie(other.path, other.scale);
  }
};

// What identifies the file's contents without reading it.
struct FileStamp {
  std::uintmax_t size = 0;
  fs::file_time_type modified{};
  bool operator==(const FileStamp& other) const = default;
};

struct CacheEntry {
  FileStamp stamp;
  std::shared_ptr<const MeshAsset> asset;
};

struct MeshCache {
  std::mutex mutex;
  std::map<CacheKey, CacheEntry> entries;
  std::size_t hits = 0;
  std::size_t misses = 0;
};

MeshCache& TheCache() {
  static MeshCache cache;
  return cache;
}

FileStamp StampOf(const std::string& path) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (error || !fs::exists(status)) {
    throw MeshError(path, "mesh file '" + path + "' does not exist");
  }
  if (!fs::is_regular_file(status)) {
    throw MeshError(path, "mesh file '" + path + "' is not a regular file");
  }
  FileStamp stamp;
  stamp.size = fs::file_size(path, error);
  if (error) throw MeshError(path, "cannot read mesh file '" + path + "': " + error.message());
  stamp.modified = fs::last_write_time(path, error);
  if (error) throw MeshError(path, "cannot read mesh file '" + path + "': " + error.message());
  return stamp;
}

}  // namespace

std::shared_ptr<const TriangleMesh> ConvexHull(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return nullptr;
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) return nullptr;
  }
  Eigen::Vector3d lo = points.front();
  Eigen::Vector3d hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (!((hi - lo).norm() > 0.0)) return nullptr;
  return RunQhull(points);
}

std::shared_ptr<const MeshAsset> LoadMesh(const std::string& path, const Eigen::Vector3d& scale,
                                          bool use_cache) {
  if (!scale.allFinite() || (scale.array() == 0.0).any()) {
    throw std::invalid_argument("mesh scale must be finite and non-zero for '" + path + "'");
  }
  const std::string normalized = fs::absolute(fs::path(path)).lexically_normal().string();
  const FileStamp stamp = StampOf(normalized);
  const CacheKey key{normalized, {scale.x(), scale.y(), scale.z()}};
  MeshCache& cache = TheCache();
  if (use_cache) {
    std::lock_guard<std::mutex> lock(cache.mutex);
    auto it = cache.entries.find(key);
    if (it != cache.entries.end() && it->second.stamp == stamp) {
      ++cache.hits;
      return it->second.asset;
    }
    ++cache.misses;
  }
  // Read outside the lock so that different files load in parallel.
  std::shared_ptr<const MeshAsset> asset = ReadMeshFile(normalized, scale);
  if (!use_cache) return asset;
  std::lock_guard<std::mutex> lock(cache.mutex);
  CacheEntry& entry = cache.entries[key];
  // Another thread may have loaded the same file meanwhile: everyone gets one shared pointer.
  if (entry.asset && entry.stamp == stamp) return entry.asset;
  entry = CacheEntry{stamp, asset};
  return asset;
}

MeshCacheStats GetMeshCacheStats() {
  MeshCache& cache = TheCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  return MeshCacheStats{cache.entries.size(), cache.hits, cache.misses};
}

void ClearMeshCache() {
  MeshCache& cache = TheCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  cache.entries.clear();
  cache.hits = 0;
  cache.misses = 0;
}

}  // namespace uamp::planner
