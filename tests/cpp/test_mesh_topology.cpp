// Whether a mesh bounds a solid (mesh_topology.h): closed, consistently wound, every piece facing
// out; the cases that are not, one flaw each.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "lumen/mesh_topology.h"
#include "lumen/obj_loader.h"
#include "lumen/primitives.h"

using namespace lumen;

namespace {

Mesh moved(Mesh m, vec3 by, float scale = 1.0f) {
  for (vec3& p : m.positions) p = p * scale + by;
  return m;
}

Mesh joined(const Mesh& a, const Mesh& b) {
  Mesh m = a;
  const uint32_t base = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  for (uvec3 t : b.triangles) m.triangles.push_back(t + base);
  return m;
}

Mesh inside_out(Mesh m) {
  for (uvec3& t : m.triangles) std::swap(t.y, t.z);
  return m;
}

}  // namespace

TEST(MeshTopology, SolidsAreClosed) {
  // The primitives that say so (Mesh::closed), found to be by the test itself.
  EXPECT_TRUE(make_box().closed && encloses_volume(make_box()));  // its corners repeated per face
  for (int n : {16, 24, 256})
    EXPECT_TRUE(make_uv_sphere(n).closed && encloses_volume(make_uv_sphere(n))) << n;  // seam, poles
  EXPECT_FALSE(make_rectangle().closed);
  EXPECT_TRUE(encloses_volume(joined(make_box(), moved(make_uv_sphere(32), vec3(5, 0, 0)))));
  // Far from the origin, and small: the welding follows the mesh's own extent.
  EXPECT_TRUE(encloses_volume(moved(make_uv_sphere(32), vec3(1e4f, -3e3f, 2e4f))));
  EXPECT_TRUE(encloses_volume(moved(make_box(), vec3(0.0f), 1e-4f)));
  // Shuffled triangle order and rotated corners change nothing.
  Mesh s = make_uv_sphere(20);
  std::mt19937 rng(3);
  std::shuffle(s.triangles.begin(), s.triangles.end(), rng);
  for (uvec3& t : s.triangles) t = uvec3(t.y, t.z, t.x);
  EXPECT_TRUE(encloses_volume(s));
}

TEST(MeshTopology, OpenOrInsideOutIsNot) {
  EXPECT_FALSE(encloses_volume(make_rectangle()));
  EXPECT_FALSE(encloses_volume(Mesh{}));
  EXPECT_FALSE(encloses_volume(inside_out(make_box())));  // normals in: its back faces are its outside
  // One piece inside out, far from the other (the total volume is still positive).
  EXPECT_FALSE(encloses_volume(joined(moved(make_box(), vec3(0.0f), 3.0f), moved(inside_out(make_box()), vec3(9, 0, 0)))));
  // A cavity: a box inside a bigger one, facing in, is not (a piece facing in).
  EXPECT_FALSE(encloses_volume(joined(moved(make_box(), vec3(0.0f), 3.0f), inside_out(make_box()))));
  Mesh holed = make_box();
  holed.triangles.pop_back();
  EXPECT_FALSE(encloses_volume(holed));
  Mesh flipped = make_box();
  std::swap(flipped.triangles[4].y, flipped.triangles[4].z);
  EXPECT_FALSE(encloses_volume(flipped));
  // A quad with both windings: closed and consistent, but flat (back faces lie on front ones).
  Mesh pillow = make_rectangle();
  for (uvec3 t : make_rectangle().triangles) pillow.triangles.push_back(uvec3(t.x, t.z, t.y));
  EXPECT_FALSE(encloses_volume(pillow));
  // Two boxes sharing a face: its edges belong to four triangles (not a manifold).
  EXPECT_FALSE(encloses_volume(joined(make_box(), moved(make_box(), vec3(2, 0, 0)))));
  // Nothing left once welded: every triangle has two vertices 1e-8 apart on a mesh 1 wide.
  Mesh collapsed;
  collapsed.positions = {vec3(0.0f), vec3(1e-8f, 0.0f, 0.0f), vec3(1.0f, 0.0f, 0.0f), vec3(1.0f, 1e-8f, 0.0f)};
  collapsed.triangles = {{0, 1, 2}, {2, 3, 0}, {1, 0, 3}, {3, 2, 0}};
  EXPECT_FALSE(encloses_volume(collapsed));
  // A face given twice.
  Mesh twice = make_box();
  twice.triangles.push_back(twice.triangles[0]);
  EXPECT_FALSE(encloses_volume(twice));
}

// Cutting a sphere open (one triangle, or a ring of them, gone) is seen.
TEST(MeshTopology, CutSpheresAreNot) {
  Mesh one = make_uv_sphere(32);
  one.triangles.erase(one.triangles.begin() + 100);
  EXPECT_FALSE(encloses_volume(one));
  Mesh cap = make_uv_sphere(32);  // the top pole's fan removed
  cap.triangles.erase(cap.triangles.begin(), cap.triangles.begin() + 32);
  EXPECT_FALSE(encloses_volume(cap));
}

// The shared test models: spot (a closed genus-0 cow) and fandisk are solids; the bunny (holes
// in its base), the teapot (lid and body apart) and Suzanne (open eyes) are not.
TEST(MeshTopology, SharedModels) {
  const std::string dir = std::string(LUMEN_SOURCE_DIR) + "/../shared/meshes";
  if (!std::filesystem::exists(dir + "/spot.obj")) GTEST_SKIP() << dir << " not found";
  EXPECT_TRUE(encloses_volume(load_obj(dir + "/spot.obj", "spot")));
  EXPECT_TRUE(encloses_volume(load_obj(dir + "/fandisk.obj", "fandisk")));
  EXPECT_FALSE(encloses_volume(load_obj(dir + "/stanford-bunny.obj", "bunny")));
  EXPECT_FALSE(encloses_volume(load_obj(dir + "/teapot.obj", "teapot")));
  EXPECT_FALSE(encloses_volume(load_obj(dir + "/suzanne.obj", "suzanne")));
}
