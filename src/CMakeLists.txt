add_library(jawsim_core
  active_set.cpp
  body.cpp
  errors.cpp
  face_mesh.cpp
  face_scene.cpp
  face_skin.cpp
  forces.cpp
  integrator.cpp
  json_reader.cpp
  lattice_builders.cpp
  node_incidence.cpp
  obj_writer.cpp
  output_dir.cpp
  rig/jaw_joint.cpp
  rig/jaw_motion.cpp
  rig/jaw_rig.cpp
  rig/jaw_rig_spec.cpp
  rig/jaw_scene.cpp
  rig/mass_properties.cpp
  rig/triangle_mesh.cpp
  runner.cpp
  scene.cpp
  simulation.cpp
  skin_model.cpp
  surface_mesh.cpp
  workspace.cpp
)
target_include_directories(jawsim_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Bullet (double) and assimp stay private: only src/rig/ includes them.
target_link_libraries(jawsim_core PUBLIC Eigen3::Eigen
                                  PRIVATE nlohmann_json::nlohmann_json PkgConfig::BULLET
                                          assimp::assimp)
target_compile_definitions(jawsim_core PRIVATE JAWSIM_ASSET_DIR="${JAWSIM_ASSET_DIR}")
jawsim_target_defaults(jawsim_core)

add_executable(jawsim app/main.cpp)
target_link_libraries(jawsim PRIVATE jawsim_core CLI11::CLI11)
jawsim_target_defaults(jawsim)

# Offscreen rendering (include/jawsim/render/, src/render/): OSMesa, libpng, ffmpeg for
# the video. A leaf library that needs only headers of jawsim_core, so jawsim_core (the
# runner) can link it. GL and OSMesa headers stay inside src/render/.
add_library(jawsim_render
  render/camera.cpp
  render/draw_mesh.cpp
  render/face_renderer.cpp
  render/gl_scene.cpp
  render/image.cpp
  render/osmesa_renderer.cpp
  render/png_io.cpp
  render/video.cpp
)
target_include_directories(jawsim_render PUBLIC ${PROJECT_SOURCE_DIR}/include)
# libOSMesa alone: it exports the GL functions; adding -lGL breaks glGetString.
target_link_libraries(jawsim_render PUBLIC Eigen3::Eigen PRIVATE PkgConfig::OSMESA PNG::PNG)
jawsim_target_defaults(jawsim_render)
