// FCL geometry for the collision world: primitives, exact meshes, convex pieces (Qhull hulls when
// the importer gave none), their bounding volumes, and a process-wide cache so that meshes are
// converted once, not at every planning step.

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "collision_internal.h"

namespace uamp::planner::detail {
namespace {

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Bounding sphere of a point set: centre of its AABB, radius to the farthest point.
BoundingSphere SphereOfPoints(const std::vector<Eigen::Vector3d>& points) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : points) box.extend(p);
  BoundingSphere sphere;
  sphere.center = box.center();
  for (const Eigen::Vector3d& p : points) {
    sphere.radius = std::max(sphere.radius, (p - sphere.center).norm());
  }
  return sphere;
}

std::shared_ptr<const fcl::CollisionGeometryd> MakeConvex(const TriangleMesh& mesh) {
  auto vertices =
      std::make_shared<std::vector<fcl::Vector3d>>(mesh.vertices.begin(), mesh.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  }
  auto convex =
      std::make_shared<fcl::Convexd>(vertices, static_cast<int>(mesh.triangles.size()), faces);
  convex->computeLocalAABB();
  return convex;
}

std::shared_ptr<const fcl::CollisionGeometryd> MakeBvh(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  bvh->computeLocalAABB();
  return bvh;
}

// A prism of `sides` sides circumscribing a cylinder of radius r and length l along z.
TriangleMesh CircumscribedPrism(double radius, double length, int sides) {
  const double R = radius / std::cos(M_PI / sides);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < sides; ++i) {
    // Vertices at odd multiples of π/sides, so the flat sides touch the cylinder.
    const double angle = (2 * i + 1) * M_PI / sides;
    for (double z : {-0.5 * length, 0.5 * length}) {
      points.emplace_back(R * std::cos(angle), R * std::sin(angle), z);
    }
  }
  return ConvexHull(points);
}

void SetBoxFromPoints(const std::vector<Eigen::Vector3d>& points, ShapeGeometry* g) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : points) box.extend(p);
  g->box_center_G = box.center();
  g->box_half = 0.5 * box.sizes();
  g->sphere_G = SphereOfPoints(points);
}

void RequirePositive(double value, const char* quantity, const std::string& what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(what + ": " + quantity + " must be positive and finite, got " +
                                std::to_string(value));
  }
}

// Each polytope's bounding box (its vertices' extent along G's axes).
void SetPolytopeBoxes(ShapeGeometry* g) {
  for (Polytope& p : g->polytopes) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Eigen::Vector3d& v : p.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    if (p.vertices.empty()) lo = hi = Eigen::Vector3d::Zero();
    p.box_center = 0.5 * (lo + hi);
    p.box_half = 0.5 * (hi - lo);
    const int count = static_cast<int>(p.vertices.size());
    std::vector<char> taken(count, 0);
    p.scan_order.clear();
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          // The 6 axes and 8 diagonals, each way (the zero vector and the edge midpoints skipped).
          const int nonzero = (dx != 0) + (dy != 0) + (dz != 0);
          if (nonzero != 1 && nonzero != 3) continue;
          const Eigen::Vector3d direction(dx, dy, dz);
          int best = -1;
          for (int i = 0; i < count; ++i) {
            if (best < 0 || p.vertices[i].dot(direction) > p.vertices[best].dot(direction))
              best = i;
          }
          if (best >= 0 && !taken[best]) {
            taken[best] = 1;
            p.scan_order.push_back(best);
          }
        }
      }
    }
    for (int i = 0; i < count; ++i) {
      if (!taken[i]) p.scan_order.push_back(i);
    }
    p.normal_support.clear();
    for (const Eigen::Vector3d& normal : p.normals) {
      double support = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& v : p.vertices) support = std::max(support, v.dot(normal));
      p.normal_support.push_back(support);
    }
  }
}

std::shared_ptr<const ShapeGeometry> MakeMeshGeometry(const Geometry& geometry,
                                                      const std::string& what) {
  const TriangleMesh& mesh = *geometry.mesh;
  if (mesh.triangles.empty() || mesh.vertices.size() < 3) {
    throw std::invalid_argument(what + ": mesh '" + geometry.mesh_file + "' has no triangles");
  }
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (!AllFinite(v)) {
      throw std::invalid_argument(what + ": mesh '" + geometry.mesh_file +
                                  "' has a non-finite vertex");
    }
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int n = static_cast<int>(mesh.vertices.size());
    if (t.minCoeff() < 0 || t.maxCoeff() >= n) {
      throw std::invalid_argument(what + ": mesh '" + geometry.mesh_file +
                                  "' has a triangle with a vertex index out of range");
    }
  }
  auto g = std::make_shared<ShapeGeometry>();
  g->type = GeometryType::kMesh;
  g->core = ShapeGeometry::Core::kConvex;
  g->collision = MakeBvh(mesh);
  g->clearance = g->collision;
  std::vector<Eigen::Vector3d> all_points = mesh.vertices;
  auto add_piece = [&](const TriangleMesh& hull) {
    g->pieces.push_back(MakeConvex(hull));
    g->polytopes.push_back(PolytopeOfHull(hull));
    g->piece_spheres_G.push_back(SphereOfPoints(hull.vertices));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& v : hull.vertices) mean += v;
    g->piece_interior_G.push_back(mean / static_cast<double>(hull.vertices.size()));
    all_points.insert(all_points.end(), hull.vertices.begin(), hull.vertices.end());
  };
  for (const auto& piece : geometry.convex_pieces) {
    if (!piece || piece->vertices.empty()) continue;
    // Hull the importer's piece again: FCL and the separating-axis test need a true convex
    // polytope with outward faces, whatever the piece's triangles were.
    for (const Eigen::Vector3d& v : piece->vertices) {
      if (!AllFinite(v)) {
        throw std::invalid_argument(what + ": a convex piece of mesh '" + geometry.mesh_file +
                                    "' has a non-finite vertex");
      }
    }
    add_piece(ConvexHull(piece->vertices));
  }
  if (g->pieces.empty()) add_piece(ConvexHull(mesh.vertices));
  SetBoxFromPoints(all_points, g.get());
  SetPolytopeBoxes(g.get());
  return g;
}

// Meshes are converted once per TriangleMesh object (models share their meshes by shared_ptr).
struct MeshCacheEntry {
  std::weak_ptr<const TriangleMesh> mesh;
  std::vector<std::weak_ptr<const TriangleMesh>> pieces;
  std::shared_ptr<const ShapeGeometry> geometry;
};

std::mutex& MeshCacheMutex() {
  static std::mutex mutex;
  return mutex;
}

std::map<const TriangleMesh*, MeshCacheEntry>& MeshCache() {
  static std::map<const TriangleMesh*, MeshCacheEntry> cache;
  return cache;
}

bool SamePieces(const MeshCacheEntry& entry, const Geometry& geometry) {
  if (entry.pieces.size() != geometry.convex_pieces.size()) return false;
  for (std::size_t i = 0; i < entry.pieces.size(); ++i) {
    if (entry.pieces[i].lock() != geometry.convex_pieces[i]) return false;
  }
  return true;
}

std::shared_ptr<const ShapeGeometry> CachedMeshGeometry(const Geometry& geometry,
                                                        const std::string& what) {
  const TriangleMesh* key = geometry.mesh.get();
  {
    std::lock_guard<std::mutex> lock(MeshCacheMutex());
    auto& cache = MeshCache();
    auto it = cache.find(key);
    if (it != cache.end() && it->second.mesh.lock() == geometry.mesh &&
        SamePieces(it->second, geometry)) {
      return it->second.geometry;
    }
  }
  // Build outside the lock: hulls and BVHs of large meshes take a while.
  std::shared_ptr<const ShapeGeometry> built = MakeMeshGeometry(geometry, what);
  std::lock_guard<std::mutex> lock(MeshCacheMutex());
  auto& cache = MeshCache();
  for (auto it = cache.begin(); it != cache.end();) {
    it = it->second.mesh.expired() ? cache.erase(it) : std::next(it);
  }
  MeshCacheEntry entry;
  entry.mesh = geometry.mesh;
  for (const auto& piece : geometry.convex_pieces) entry.pieces.push_back(piece);
  entry.geometry = built;
  cache[key] = std::move(entry);
  return built;
}

}  // namespace

std::shared_ptr<const ShapeGeometry> MakeShapeGeometry(const Geometry& geometry, int cylinder_sides,
                                                       const std::string& what) {
  if (geometry.type == GeometryType::kMesh) return CachedMeshGeometry(geometry, what);
  auto g = std::make_shared<ShapeGeometry>();
  g->type = geometry.type;
  std::shared_ptr<fcl::ShapeBased> shape;
  switch (geometry.type) {
    case GeometryType::kBox: {
      const Eigen::Vector3d& size = geometry.box_size;
      for (int i = 0; i < 3; ++i) RequirePositive(size[i], "box size", what);
      shape = std::make_shared<fcl::Boxd>(size);
      g->box_half = 0.5 * size;
      g->core = ShapeGeometry::Core::kBox;
      break;
    }
    case GeometryType::kSphere:
      RequirePositive(geometry.radius, "sphere radius", what);
      shape = std::make_shared<fcl::Sphered>(geometry.radius);
      g->box_half = Eigen::Vector3d::Constant(geometry.radius);
      g->core = ShapeGeometry::Core::kPoint;
      g->radius = geometry.radius;
      break;
    case GeometryType::kCapsule:
      RequirePositive(geometry.radius, "capsule radius", what);
      if (!(geometry.length >= 0.0) || !std::isfinite(geometry.length)) {
        throw std::invalid_argument(what + ": capsule length must be non-negative and finite");
      }
      shape = std::make_shared<fcl::Capsuled>(geometry.radius, geometry.length);
      g->box_half = {geometry.radius, geometry.radius, 0.5 * geometry.length + geometry.radius};
      g->core = ShapeGeometry::Core::kSegment;
      g->radius = geometry.radius;
      g->half_length = 0.5 * geometry.length;
      break;
    case GeometryType::kCylinder: {
      RequirePositive(geometry.radius, "cylinder radius", what);
      RequirePositive(geometry.length, "cylinder length", what);
      shape = std::make_shared<fcl::Cylinderd>(geometry.radius, geometry.length);
      const double R = geometry.radius / std::cos(M_PI / cylinder_sides);
      g->box_half = {R, R, 0.5 * geometry.length};
      g->core = ShapeGeometry::Core::kConvex;
      break;
    }
    case GeometryType::kMesh:
      break;
  }
  shape->computeLocalAABB();
  g->collision = shape;
  g->sphere_G.radius = g->box_half.norm();
  if (geometry.type == GeometryType::kSphere) g->sphere_G.radius = geometry.radius;
  if (geometry.type == GeometryType::kCapsule) {
    g->sphere_G.radius = 0.5 * geometry.length + geometry.radius;
  }
  if (geometry.type == GeometryType::kCylinder) {
    g->sphere_G.radius = std::hypot(g->box_half.x(), g->box_half.z());
  }
  if (geometry.type == GeometryType::kCylinder) {
    // FCL 0.7's signed distance on cylinders is unreliable: use a circumscribed prism there and
    // for clearance (so a positive-margin check never says "farther" than the cylinder is).
    const TriangleMesh hull = CircumscribedPrism(geometry.radius, geometry.length, cylinder_sides);
    auto prism = MakeConvex(hull);
    g->clearance = prism;
    g->pieces.push_back(prism);
    g->polytopes.push_back(PolytopeOfHull(hull));
  } else {
    // Points and segments as zero-radius FCL shapes: GJK/EPA then works on polytopes.
    std::shared_ptr<fcl::ShapeBased> core = shape;
    if (g->core == ShapeGeometry::Core::kPoint) core = std::make_shared<fcl::Sphered>(0.0);
    if (g->core == ShapeGeometry::Core::kSegment) {
      core = std::make_shared<fcl::Capsuled>(0.0, geometry.length);
    }
    core->computeLocalAABB();
    g->clearance = core;
    g->pieces.push_back(core);
    Polytope polytope;
    if (g->core == ShapeGeometry::Core::kBox) {
      const Eigen::Vector3d& h = g->box_half;
      for (int i = 0; i < 8; ++i) {
        polytope.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                       (i & 4) ? h.z() : -h.z());
      }
      for (int k = 0; k < 3; ++k) {
        polytope.normals.push_back(Eigen::Vector3d::Unit(k));
        polytope.directions.push_back(Eigen::Vector3d::Unit(k));
      }
    } else if (g->core == ShapeGeometry::Core::kSegment) {
      polytope.vertices = {{0, 0, -g->half_length}, {0, 0, g->half_length}};
      polytope.directions = {Eigen::Vector3d::UnitZ()};
    } else {
      polytope.vertices = {Eigen::Vector3d::Zero()};
    }
    g->polytopes.push_back(std::move(polytope));
  }
  g->piece_spheres_G.push_back(g->sphere_G);
  g->piece_interior_G.push_back(Eigen::Vector3d::Zero());  // Primitives are centred on G.
  SetPolytopeBoxes(g.get());
  return g;
}

TriangleMesh ConvexHull(const std::vector<Eigen::Vector3d>& input, double thickness) {
  if (input.size() < 4) {
    throw std::invalid_argument("a convex hull needs at least 4 points, got " +
                                std::to_string(input.size()));
  }
  std::vector<Eigen::Vector3d> points = input;
  // Thicken flat or collinear sets along their thinnest directions: Qhull rejects them.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  const double extent = std::sqrt(std::max(eigen.eigenvalues()[2], 0.0));
  for (int axis = 0; axis < 2; ++axis) {
    if (std::sqrt(std::max(eigen.eigenvalues()[axis], 0.0)) < 1e-6 * std::max(extent, 1e-9)) {
      const Eigen::Vector3d offset = thickness * eigen.eigenvectors().col(axis);
      const std::size_t n = points.size();
      for (std::size_t i = 0; i < n; ++i) points.push_back(points[i] + offset);
      for (std::size_t i = 0; i < n; ++i) points[i] -= offset;
    }
  }
  std::vector<coordT> coordinates;
  coordinates.reserve(3 * points.size());
  for (const Eigen::Vector3d& p : points)
    coordinates.insert(coordinates.end(), {p.x(), p.y(), p.z()});

  qhT qh_storage;
  qhT* qh = &qh_storage;
  char* error_text = nullptr;
  std::size_t error_size = 0;
  FILE* errors = open_memstream(&error_text, &error_size);
  qh_zero(qh, errors);
  char options[] = "qhull Qt";
  const int exit_code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coordinates.data(),
                                     False, options, nullptr, errors);
  TriangleMesh hull;
  if (exit_code == 0) {
    std::vector<int> new_index(points.size(), -1);
    facetT* facet;
    FORALLfacets {
      if (facet->upperdelaunay) continue;
      int corner[3];
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) corner[k] = qh_pointid(qh, vertex->point);
        ++k;
      }
      if (k != 3) continue;
      for (int& c : corner) {
        if (new_index[c] < 0) {
          new_index[c] = static_cast<int>(hull.vertices.size());
          hull.vertices.push_back(points[c]);
        }
        c = new_index[c];
      }
      Eigen::Vector3i triangle(corner[0], corner[1], corner[2]);
      const Eigen::Vector3d normal(facet->normal[0], facet->normal[1], facet->normal[2]);
      const Eigen::Vector3d e1 = hull.vertices[triangle[1]] - hull.vertices[triangle[0]];
      const Eigen::Vector3d e2 = hull.vertices[triangle[2]] - hull.vertices[triangle[0]];
      if (e1.cross(e2).dot(normal) < 0) std::swap(triangle[1], triangle[2]);
      hull.triangles.push_back(triangle);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int still_long = 0, total_long = 0;
  qh_memfreeshort(qh, &still_long, &total_long);
  std::fclose(errors);
  std::string message = error_text ? std::string(error_text, error_size) : std::string();
  std::free(error_text);
  if (exit_code != 0 || hull.triangles.empty()) {
    throw std::invalid_argument("Qhull could not compute a convex hull of " +
                                std::to_string(input.size()) + " points: " + message);
  }
  return hull;
}

Polytope PolytopeOfHull(const TriangleMesh& hull) {
  Polytope polytope;
  polytope.vertices = hull.vertices;
  // Directions equal up to sign within ~1e-9 rad count once.
  auto add_unique = [](std::vector<Eigen::Vector3d>* set, const Eigen::Vector3d& v) {
    const double length = v.norm();
    if (!(length > 1e-12)) return;
    const Eigen::Vector3d u = v / length;
    for (const Eigen::Vector3d& w : *set) {
      if (u.cross(w).squaredNorm() < 1e-18) return;
    }
    set->push_back(u);
  };
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d& a = hull.vertices[t[0]];
    const Eigen::Vector3d& b = hull.vertices[t[1]];
    const Eigen::Vector3d& c = hull.vertices[t[2]];
    add_unique(&polytope.normals, (b - a).cross(c - a));
    for (int k = 0; k < 3; ++k) {
      const int i = t[k], j = t[(k + 1) % 3];
      const Eigen::Vector3d e = hull.vertices[j] - hull.vertices[i];
      // An edge between coplanar triangles (a diagonal of a face) is not an edge of the polytope,
      // but testing its direction as well only adds an axis that never wins wrongly: SAT over a
      // superset of the true axes still finds the minimum over the true ones or a larger overlap.
      add_unique(&polytope.directions, e);
    }
  }
  return polytope;
}

bool GlobMatch(const std::string& pattern, const std::string& text) {
  // Iterative matcher with single-star backtracking (linear in practice).
  std::size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

}  // namespace uamp::planner::detail
