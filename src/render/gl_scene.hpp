#pragma once
// The GL 3.3 core drawing shared by every back end. It needs a current context (the
// back end's job) and renders into its own framebuffer objects, so it never touches the
// window-system framebuffer: that is what makes OSMesa and EGL surfaceless
// interchangeable. Construct, use and destroy it with the context current.

#include "jawsim/render/offscreen_renderer.hpp"

#include <memory>
#include <vector>

namespace jawsim::render::detail {

class GlScene {
 public:
  /// Compiles the shaders and decides the anti-aliasing (MSAA, else supersampling).
  explicit GlScene(const RenderSettings& settings);
  ~GlScene();
  GlScene(const GlScene&) = delete;
  GlScene& operator=(const GlScene&) = delete;

  Image draw(const std::vector<DrawMesh>& meshes, const Camera& camera, int width, int height);

  int msaa_samples() const;  ///< 0 = no MSAA
  int supersample() const;   ///< 1 = none

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jawsim::render::detail
