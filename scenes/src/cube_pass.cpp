// The cube pass (see cube_pass.h): the faces recorded in parallel, rendered as one
// job, then the mip chain built.
#include "scenes/cube_pass.h"

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "raster/tsan.h"
#include "scenes/camera.h"
#include "scenes/scene.h"

namespace scenes {

raster::CullMode cube_pass_cull(raster::CullMode main_pass) {
  static_assert(kCubeFaceProjMirrors, "the cull swap assumes cube_face_proj mirrors the image");
  switch (main_pass) {
    case raster::CullMode::kBack:
      return raster::CullMode::kFront;
    case raster::CullMode::kFront:
      return raster::CullMode::kBack;
    default:
      return raster::CullMode::kNone;
  }
}

void render_cube_pass(raster::Renderer& r, textures::CubeMap& cube, std::array<raster::Frame, 6>& frames,
                      glm::vec3 centre, uint32_t face_mask, int last_level, const raster::ClearValues& clear,
                      const raster::FrameOptions& options, bool face_backgrounds,
                      const std::function<void(const CubeFacePass&)>& draw, const std::function<void()>& alongside) {
  const int n = cube.size(0);
  const glm::mat4 proj = cube_face_proj(kCubeNear, kCubeFar);
  std::array<raster::Frame*, 6> active{};
  std::array<int, 6> faces{};
  size_t count = 0;
  for (int f = 0; f < 6; ++f)
    if (face_mask >> f & 1u) faces[count] = f, active[count++] = &frames[f];
  const auto record_face = [&](size_t k) {
    // render straight into level 0 of the face (rows row_stride apart, border excluded)
    const int f = faces[k];
    raster::Frame& fr = *active[k];
    raster::FrameOptions o = options;
    o.rows_up = kCubeFaceProjMirrors;  // row 0 of a face is t = 0, GL's window y = 0
    if (face_backgrounds) o.background = cube.face_texels(f, 0), o.background_stride = cube.row_stride(0);
    fr.begin(raster::RenderTarget{n, n, cube.face_texels(f, 0), nullptr, nullptr, cube.row_stride(0)}, clear, o);
    draw(CubeFacePass{f, proj * cube_face_view(f, centre), centre, fr});
  };
  // TSan cannot see oneTBB's synchronization: these edges made visible (raster/tsan.h)
  static const char face_token = 0, alongside_token = 0;
  raster::detail::annotated_parallel(&alongside_token, [&] {
    r.arena().execute([&] {
      // The faces' draws are recorded as parallel tasks (each draw's own parallel
      // loops are short), and `alongside` meanwhile; then the faces' tiles render as
      // one job, which `alongside` may still overlap.
      tbb::task_group g;
      if (alongside) g.run(raster::detail::annotated_task(&alongside_token, alongside));
      try {
        raster::detail::annotated_parallel(&face_token, [&] {
          tbb::parallel_for(size_t(0), count, raster::detail::annotated_task(&face_token, record_face));
        });
        raster::Frame::render_frames(r, std::span<raster::Frame* const>(active.data(), count));
      } catch (...) {
        g.cancel();
        g.wait();
        throw;
      }
      g.wait();
    });
  });
  r.arena().execute([&] { cube.build_mips(1, last_level); });
}

}  // namespace scenes
