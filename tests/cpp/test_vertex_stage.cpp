// The vertex stage (vertex_stage.h): which objects hide their back faces this frame.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "lumen/camera.h"
#include "lumen/mesh_topology.h"
#include "lumen/primitives.h"
#include "lumen/vertex_stage.h"

using namespace lumen;

namespace {

Mesh solid(Mesh m) {
  m.closed = encloses_volume(m);
  return m;
}

// Whether each object hides its back faces, seen from `eye` towards the origin.
std::vector<uint8_t> hides(const std::vector<FrameObject>& objects, vec3 eye, float near = 0.01f) {
  Camera c;
  c.eye = eye;
  c.near = near;
  const FrameTransforms t{view_from_world(c), clip_from_view(c, 64, 48), focal_length_px(c, 64, 48)};
  ViewGeometry g;
  run_vertex_stage(objects, t, 2, g);
  return g.object_hides_back_faces;
}

}  // namespace

TEST(VertexStage, ClosedMeshesWhollyBeforeTheNearPlaneHideTheirBackFaces) {
  const Mesh sphere = solid(make_uv_sphere(32)), box = solid(make_box()), rectangle = solid(make_rectangle());
  ASSERT_TRUE(sphere.closed && box.closed && !rectangle.closed);
  const mat4 I(1.0f);
  EXPECT_EQ(hides({{&sphere, I}, {&box, glm::translate(I, vec3(3, 0, 0))}, {&rectangle, I}}, vec3(0, 0, 6)),
            (std::vector<uint8_t>{1, 1, 0}));
  // The eye inside the box: its inside is what it sees.
  EXPECT_EQ(hides({{&box, glm::scale(I, vec3(10.0f))}}, vec3(0, 0, 6)), std::vector<uint8_t>{0});
  // The eye outside, the near plane through the sphere: its inside shows through the cut.
  EXPECT_EQ(hides({{&sphere, I}}, vec3(0, 0, 1.5f), 0.6f), std::vector<uint8_t>{0});
  EXPECT_EQ(hides({{&sphere, I}}, vec3(0, 0, 1.5f), 0.4f), std::vector<uint8_t>{1});
  // A mirror keeps the solid a solid (the stage undoes its winding), and so does a thin one; a
  // flattening scale does not (its back faces would lie on its front ones).
  EXPECT_EQ(hides({{&sphere, glm::scale(I, vec3(-1, 1, 1))}}, vec3(0, 0, 6)), std::vector<uint8_t>{1});
  EXPECT_EQ(hides({{&sphere, glm::scale(I, vec3(1, 1, 1e-3f))}}, vec3(0, 0, 6)), std::vector<uint8_t>{1});
  for (float flat : {0.0f, 1e-9f})
    EXPECT_EQ(hides({{&sphere, glm::scale(I, vec3(1, 1, flat))}}, vec3(0, 0, 6)), std::vector<uint8_t>{0}) << flat;
}

// A frame whose objects are the same meshes with the same windings as the last one's keeps its
// triangle list; any other change writes it again: every frame's list is the one a fresh stage
// writes.
TEST(VertexStage, TheTrianglesAreKeptOnlyForTheSameMeshesAndWindings) {
  const Mesh sphere = solid(make_uv_sphere(16)), box = solid(make_box());
  const mat4 I(1.0f), right = glm::translate(I, vec3(3, 0, 0)), mirror = glm::scale(I, vec3(-1, 1, 1));
  Camera c;
  c.eye = vec3(0, 1, 8);
  const FrameTransforms t{view_from_world(c), clip_from_view(c, 64, 48), focal_length_px(c, 64, 48)};
  const std::vector<std::vector<FrameObject>> frames = {
      {{&sphere, I}, {&box, right}},
      {{&sphere, right}, {&box, I}},                 // moved: the same list
      {{&sphere, mirror}, {&box, I}},                // the sphere mirrored: its winding turned
      {{&sphere, mirror * right}, {&box, mirror}},   // both
      {{&box, I}, {&sphere, I}},                     // another order
      {{&box, I}},                                   // fewer
      {{&box, I}, {&box, right}, {&sphere, mirror}},  // more
      {{&box, I}, {&box, right}, {&sphere, mirror}},
  };
  ViewGeometry kept;
  for (size_t f = 0; f < frames.size(); ++f) {
    run_vertex_stage(frames[f], t, 2, kept);
    ViewGeometry fresh;
    run_vertex_stage(frames[f], t, 2, fresh);
    EXPECT_EQ(kept.triangles, fresh.triangles) << "frame " << f;
    EXPECT_EQ(kept.triangle_object, fresh.triangle_object) << "frame " << f;
  }
  // (the mirrored sphere's triangles are its own, turned)
  ViewGeometry plain, mirrored;
  run_vertex_stage({{&sphere, I}}, t, 1, plain);
  run_vertex_stage({{&sphere, mirror}}, t, 1, mirrored);
  ASSERT_EQ(plain.triangles.size(), mirrored.triangles.size());
  EXPECT_EQ(mirrored.triangles[0], uvec3(plain.triangles[0].x, plain.triangles[0].z, plain.triangles[0].y));
}
