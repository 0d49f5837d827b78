add_library(jawsim_core
  active_set.cpp
  assimp_preflight.cpp
  blend_frames.cpp
  body.cpp
  compare.cpp
  errors.cpp
  face_mesh.cpp
  face_scene.cpp
  face_skin.cpp
  forces.cpp
  integrator.cpp
  json_parse.cpp
  json_reader.cpp
  lattice_builders.cpp
  mesh_checks.cpp
  node_incidence.cpp
  obj_writer.cpp
  output_dir.cpp
  progress.cpp
  render_sink.cpp
  rig/jaw_joint.cpp
  rig/jaw_motion.cpp
  rig/jaw_rig.cpp
  rig/jaw_rig_spec.cpp
  rig/jaw_scene.cpp
  rig/mass_properties.cpp
  rig/triangle_mesh.cpp
  run_limits.cpp
  run_summary.cpp
  runner.cpp
  scene.cpp
  simulation.cpp
  skin_model.cpp
  softbody/bullet_skin.cpp
  softbody/lattice_force.cpp
  softbody/skin_stepper.cpp
  surface_mesh.cpp
  workspace.cpp
)
target_include_directories(jawsim_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Bullet (double) and assimp stay private: only src/rig/ and src/softbody/ include them.
target_link_libraries(jawsim_core PUBLIC Eigen3::Eigen
                                  PRIVATE nlohmann_json::nlohmann_json PkgConfig::BULLET
                                          assimp::assimp)
target_compile_definitions(jawsim_core PRIVATE JAWSIM_ASSET_DIR="${JAWSIM_ASSET_DIR}")
# The runner renders frames (src/render_sink.cpp). jawsim_render uses only jawsim_core's
# headers (plain structs) and links nothing of it, so there is no cycle.
target_link_libraries(jawsim_core PRIVATE jawsim_render)
jawsim_target_defaults(jawsim_core)
# The paired SSE2 spring kernel and the scalar law must give bitwise equal forces
# (Forces.PairedKernelMatchesTheScalarLawBitwise); with -march=native the compiler would
# otherwise fuse the scalar law's multiply-adds and not the intrinsics'.
set_source_files_properties(forces.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# `jawsim study` (include/jawsim/study.hpp, include/jawsim/study/, src/study/): sweeps over
# simulate(), the spectrum, CSVs and study_summary.json; charts by tools/plot_study.py.
add_library(jawsim_study
  study/charts.cpp
  study/loglog.cpp
  study/measured_run.cpp
  study/scaling.cpp
  study/scene_variants.cpp
  study/spectrum.cpp
  study/stability_sweep.cpp
  study/stability_theory.cpp
  study/study.cpp
  study/trajectory.cpp
  study/work_precision.cpp
)
target_link_libraries(jawsim_study PUBLIC jawsim_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(jawsim_study PRIVATE JAWSIM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
jawsim_target_defaults(jawsim_study)

add_executable(jawsim app/main.cpp)
target_link_libraries(jawsim PRIVATE jawsim_core jawsim_study CLI11::CLI11)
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
