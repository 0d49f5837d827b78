#pragma once
/// \file offscreen_renderer.hpp
/// The one interface the rest of jawsim renders through. Today's back end is OSMesa
/// (osmesa_renderer.hpp); Mesa 25.1 removed OSMesa, and an EGL surfaceless back end can
/// replace it behind this interface (the GL drawing itself only needs a current
/// GL 3.3 context and renders into its own framebuffer objects).

#include "jawsim/render/camera.hpp"
#include "jawsim/render/draw_mesh.hpp"
#include "jawsim/render/image.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace jawsim::render {

struct RenderSettings {
  Eigen::Vector3f background = Eigen::Vector3f(0.17f, 0.18f, 0.21f);  ///< RGB in [0, 1]
  /// Multisample anti-aliasing samples (0 = off). When the GL refuses a multisampled
  /// framebuffer the renderer falls back to supersampling.
  int msaa_samples = 4;
  /// Supersampling factor used when MSAA is off or unavailable: render s times the
  /// size, then a linear-filtered blit to the final size, which at exactly 2:1 averages
  /// each 2 x 2 block (a box filter). 1 = no anti-aliasing.
  int supersample = 2;
};

/// What the back end obtained.
struct RendererInfo {
  std::string backend;      ///< "OSMesa"
  std::string gl_version;   ///< glGetString(GL_VERSION)
  std::string gl_renderer;  ///< glGetString(GL_RENDERER)
  bool core_profile = false;
  int msaa_samples = 0;  ///< samples actually used (0 = none)
  int supersample = 1;   ///< supersampling factor actually used (1 = none)
};

class OffscreenRenderer {
 public:
  virtual ~OffscreenRenderer() = default;
  /// Draws `meshes` seen by `camera` into a width x height image (top row first).
  /// Buffers are kept between calls and reallocated only when the size changes.
  virtual Image render(const std::vector<DrawMesh>& meshes, const Camera& camera, int width,
                       int height) = 0;
  virtual const RendererInfo& info() const = 0;
};

/// The default back end (OSMesa). Throws std::runtime_error when no GL 3.3 context can
/// be created.
std::unique_ptr<OffscreenRenderer> make_offscreen_renderer(const RenderSettings& settings = {});

}  // namespace jawsim::render
