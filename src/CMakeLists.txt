add_library(jawsim_core
  active_set.cpp
  body.cpp
  errors.cpp
  face_skin.cpp
  forces.cpp
  integrator.cpp
  json_reader.cpp
  lattice_builders.cpp
  node_incidence.cpp
  output_dir.cpp
  runner.cpp
  scene.cpp
  simulation.cpp
  skin_model.cpp
  surface_mesh.cpp
  workspace.cpp
)
target_include_directories(jawsim_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jawsim_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(jawsim_core PRIVATE JAWSIM_ASSET_DIR="${JAWSIM_ASSET_DIR}")
jawsim_target_defaults(jawsim_core)

add_executable(jawsim app/main.cpp)
target_link_libraries(jawsim PRIVATE jawsim_core CLI11::CLI11)
jawsim_target_defaults(jawsim)
