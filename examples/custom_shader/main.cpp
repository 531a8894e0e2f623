// custom_shader: a vertex + fragment program of our own (normals as colour, lit by
// a Lambert term) drawn on a built-in mesh (three.js's TorusKnotGeometry), written
// as a PNG.
//
// usage: custom_shader OUT.png [WIDTH HEIGHT]
#include <cstdio>
#include <exception>
#include <glm/glm.hpp>
#include <span>
#include <string>
#include <vector>

#include "lanes/lanes.h"      // lanes::Vec3, lanes::Rgba, normalize, dot, max
#include "raster/pipeline.h"  // raster::Renderer, raster::Frame
#include "raster/program.h"   // the raster::Program concept
#include "scenes/camera.h"    // scenes::Camera, model_matrix, normal_matrix
#include "scenes/geometry.h"  // scenes::torus_knot_geometry
#include "scenes/output.h"    // scenes::FrameImage, scenes::write_image
#include "scenes/scene.h"     // scenes::interleave, scenes::clear_values
#include "shading/vertex.h"   // shading::MeshVertex

// A program is a struct whose members are its uniforms (raster/program.h). The
// pipeline calls vertex() once per vertex and fragment() on packets of 8 pixels:
// fragment() is a template over the lane type F (an xsimd batch when rendering,
// float in a unit test), so it is written with lanes:: functions, without branches.
struct NormalLambertProgram {
  using Vertex = shading::MeshVertex;     // position, normal, uv (scenes::interleave)
  static constexpr int kVaryings = 3;     // the world-space normal, vertex to fragment
  static constexpr int kDerivatives = 0;  // no screen-space derivatives needed

  glm::mat4 mvp{1.f};                                          // projection * view * model
  glm::mat3 normal_matrix{1.f};                                // object to world space for normals
  glm::vec3 light = glm::normalize(glm::vec3(1.f, 1.f, 1.f));  // towards the light

  // Clip-space position (OpenGL conventions) and the varyings of one vertex.
  void vertex(const Vertex& in, float clip[4], float* var) const {
    const glm::vec4 p = mvp * glm::vec4(in.position, 1.f);
    const glm::vec3 n = normal_matrix * in.normal;
    clip[0] = p.x, clip[1] = p.y, clip[2] = p.z, clip[3] = p.w;
    var[0] = n.x, var[1] = n.y, var[2] = n.z;
  }

  // v: the varyings at the pixel centres (perspective-correct); the colour is the
  // normal mapped to [0, 1], darkened where it faces away from the light.
  template <class F>
  lanes::Rgba<F> fragment(const F* v, const F*, const F*) const {
    const lanes::Vec3<F> n = lanes::normalize(lanes::Vec3<F>(v[0], v[1], v[2]));
    const F lambert = lanes::max(lanes::dot(n, lanes::Vec3<F>(light.x, light.y, light.z)), F(0.f));
    const F k = F(0.3f) + F(0.7f) * lambert;
    const F half(0.5f);
    return {(n.x * half + half) * k, (n.y * half + half) * k, (n.z * half + half) * k, F(1.f)};
  }
};
static_assert(raster::Program<NormalLambertProgram>);

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4) {
    std::fprintf(stderr, "usage: %s OUT.png [WIDTH HEIGHT]\n", argv[0]);
    return 2;
  }
  try {
    const std::string out = argv[1];
    const int width = argc == 4 ? std::stoi(argv[2]) : 640, height = argc == 4 ? std::stoi(argv[3]) : 480;

    // A built-in mesh, interleaved into the vertex layout the program reads.
    const scenes::MeshData knot = scenes::torus_knot_geometry(1.f, 0.3f, 128, 16);
    const std::vector<shading::MeshVertex> vertices = scenes::interleave(knot);

    // Camera and object transforms (three.js conventions).
    scenes::Camera camera;
    camera.position = {0.f, 0.f, 4.f};
    const glm::mat4 model = scenes::model_matrix(glm::vec3(0.f), glm::vec3(0.4f, 0.6f, 0.f));
    NormalLambertProgram prog;
    prog.mvp = camera.proj(float(width) / float(height)) * camera.view() * model;
    prog.normal_matrix = scenes::normal_matrix(model);

    // One frame: clear, draw (back faces culled, depth tested), render the tiles.
    raster::Renderer renderer(0);  // 0: all cores
    scenes::FrameImage image(width, height, /*with_float=*/false);
    raster::Frame frame;
    frame.begin(image.target(), scenes::clear_values());
    frame.draw(renderer, prog, std::span(vertices), std::span(knot.indices));
    frame.render(renderer);

    scenes::write_image(out, image);
    std::printf("%s: %zu triangles, %lld rasterized\n", out.c_str(), knot.triangle_count(),
                static_cast<long long>(frame.counters().rasterized));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "custom_shader: %s\n", e.what());
    return 1;
  }
  return 0;
}
