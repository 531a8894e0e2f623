// env_test_helpers.h: worlds the env tests render through the cube pass.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "raster/pipeline.h"
#include "scenes/cube_pass.h"
#include "scenes/scene.h"
#include "shading/basic.h"
#include "textures/cubemap.h"

namespace scenes_test {

using scenes::cube_pass_cull;
using scenes::CubeFacePass;
using scenes::render_cube_pass;

/// A cube map of size x size rendered by render_cube_pass at the origin, from six walls
/// (quads facing the centre, 10 units away along each axis, colours in face order)
/// each with a marker quad (half the wall's colour) over the quadrant of the wall
/// towards +u, +v (from 1 unit off the axis, to keep the axis itself clear), where
/// (u, v) are the wall's two other axes in x, y, z order (+X wall: +y, +z; +Y wall:
/// +x, +z; +Z wall: +x, +y). Level 0 only is meaningful.
inline textures::CubeMap render_wall_cube(raster::Renderer& r, int size, const std::array<glm::vec3, 6>& colours) {
  using V = shading::FlatProgram::Vertex;
  // per face: axis a (sign sg), the two other axes u < v in x, y, z order
  std::vector<V> verts;
  std::vector<uint32_t> idx;
  std::vector<glm::vec4> quad_colour;
  const auto quad = [&](glm::vec3 o, glm::vec3 du, glm::vec3 dv, glm::vec3 towards_centre, glm::vec4 c) {
    // counter-clockwise seen from the centre: flip the order if du x dv points away
    const uint32_t b = uint32_t(verts.size());
    const bool ccw = glm::dot(glm::cross(du, dv), towards_centre) > 0.f;
    verts.push_back({o});
    verts.push_back({o + du});
    verts.push_back({o + du + dv});
    verts.push_back({o + dv});
    if (ccw)
      idx.insert(idx.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    else
      idx.insert(idx.end(), {b, b + 2, b + 1, b, b + 3, b + 2});
    quad_colour.push_back(c);
  };
  for (int f = 0; f < 6; ++f) {
    const int a = f / 2;
    const float sg = (f & 1) ? -1.f : 1.f;
    const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
    glm::vec3 n(0.f), eu(0.f), ev(0.f);
    n[a] = sg, eu[u] = 1.f, ev[v] = 1.f;
    const glm::vec4 c(colours[f], 1.f), half(colours[f] * 0.5f, 1.f);
    quad(n * 10.f - eu * 20.f - ev * 20.f, eu * 40.f, ev * 40.f, -n, c);
    quad(n * 9.9f + eu + ev, eu * 19.f, ev * 19.f, -n, half);  // marker, in front of the wall
  }
  textures::CubeMap cube(size, true);
  std::array<raster::Frame, 6> frames;
  render_cube_pass(r, cube, frames, glm::vec3(0.f), 0x3F, -1, scenes::clear_values(), raster::FrameOptions{}, false,
                   [&](const CubeFacePass& p) {
                     raster::DrawState st;
                     st.cull = cube_pass_cull(raster::CullMode::kBack);
                     for (size_t q = 0; q < quad_colour.size(); ++q) {
                       shading::FlatProgram prog;
                       prog.mvp = p.view_proj;
                       prog.colour = quad_colour[q];
                       p.frame.draw(r, prog, std::span<const V>(verts),
                                    std::span<const uint32_t>(idx.data() + 6 * q, 6), st);
                     }
                   });
  return cube;
}

}  // namespace scenes_test
