# One static library per pipeline stage (cmake/JawsimStages.cmake): jawsim_<stage>,
# exported as jawsim::<stage>, built from src/<stage>/*.cpp with its public headers in
# include/jawsim/<stage>/. Each links only the stages it uses, so a file that reaches
# above its stage fails to link, and the include check below fails the build first.

# jawsim_add_stage(<stage> [PUBLIC deps...] [PRIVATE deps...]): the stage's library,
# linked to the stages it uses (PUBLIC: their headers are part of its interface) and to
# its third-party dependencies.
function(jawsim_add_stage stage)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp")
  add_library(jawsim_${stage} STATIC ${sources})
  add_library(jawsim::${stage} ALIAS jawsim_${stage})
  set_target_properties(jawsim_${stage} PROPERTIES EXPORT_NAME ${stage}
                                                   POSITION_INDEPENDENT_CODE ON)
  target_include_directories(jawsim_${stage}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${stage})
  set(uses "")
  foreach(s IN LISTS JAWSIM_USES_${stage})
    list(APPEND uses jawsim_${s})
  endforeach()
  target_link_libraries(jawsim_${stage} PUBLIC ${uses} ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  jawsim_target_defaults(jawsim_${stage})
  add_dependencies(jawsim_${stage} jawsim_layering)
  set_property(GLOBAL APPEND PROPERTY JAWSIM_STAGE_TARGETS jawsim_${stage})
endfunction()

# The layering check runs before any stage compiles, and again whenever a source or
# header changes.
file(GLOB_RECURSE jawsim_all_sources CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/src/*.cpp" "${PROJECT_SOURCE_DIR}/src/*.hpp"
     "${PROJECT_SOURCE_DIR}/include/*.hpp")
add_custom_command(
  OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/layering.stamp"
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
          -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layering.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
  DEPENDS ${jawsim_all_sources} ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake
          ${PROJECT_SOURCE_DIR}/cmake/JawsimStages.cmake
  COMMENT "Checking the stage layering (cmake/JawsimStages.cmake)"
  VERBATIM)
add_custom_target(jawsim_layering DEPENDS "${CMAKE_CURRENT_BINARY_DIR}/layering.stamp")

jawsim_add_stage(base)
jawsim_add_stage(lattice PUBLIC Eigen3::Eigen PRIVATE CHOLMOD::CHOLMOD ${CMAKE_DL_LIBS})
jawsim_add_stage(mesh PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
jawsim_add_stage(face PRIVATE nlohmann_json::nlohmann_json)
jawsim_add_stage(rig PRIVATE PkgConfig::BULLET)
# The food in the mouth: a tetrahedral soft body in the rig's Bullet world.
jawsim_add_stage(food PRIVATE PkgConfig::BULLET)
jawsim_add_stage(bullet PRIVATE PkgConfig::BULLET)
jawsim_add_stage(scene PRIVATE nlohmann_json::nlohmann_json)
# glTF export and the offline viewer page (issue 17).
jawsim_add_stage(export PRIVATE nlohmann_json::nlohmann_json)
# libOSMesa is opened at run time (src/render/gl.hpp: linking it costs every process
# 70 ms of start-up for libLLVM); only its headers are used here, and the soname of the
# library the build found is what the loader opens. libOSMesa alone: it exports the GL
# functions; adding -lGL breaks glGetString.
jawsim_add_stage(render PRIVATE PNG::PNG ${CMAKE_DL_LIBS})
target_include_directories(jawsim_render PRIVATE ${OSMESA_INCLUDE_DIRS})
jawsim_osmesa_soname(JAWSIM_OSMESA_SONAME)
target_compile_definitions(jawsim_render PRIVATE JAWSIM_OSMESA_SONAME="${JAWSIM_OSMESA_SONAME}")
jawsim_add_stage(run PRIVATE nlohmann_json::nlohmann_json)
jawsim_add_stage(study PRIVATE nlohmann_json::nlohmann_json)
# The paired SSE2 spring kernel and the scalar law must give bitwise equal forces
# (Forces.PairedKernelMatchesTheScalarLawBitwise); with -march=native the compiler would
# otherwise fuse the scalar law's multiply-adds and not the intrinsics'.
set_source_files_properties(lattice/forces.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# Everything below the command line, for tests, benchmarks and consumers.
add_library(jawsim_all INTERFACE)
add_library(jawsim::all ALIAS jawsim_all)
set_target_properties(jawsim_all PROPERTIES EXPORT_NAME all)
target_link_libraries(jawsim_all INTERFACE jawsim_study)
set_property(GLOBAL APPEND PROPERTY JAWSIM_STAGE_TARGETS jawsim_all)

# CHOLMOD's OpenMP regions on the calling thread without libgomp's per-region team
# (app/one_thread_openmp.cpp): for this project's programs (jawsim, tests, benchmarks),
# not part of the installed libraries.
add_library(jawsim_one_thread_openmp OBJECT app/one_thread_openmp.cpp)
jawsim_target_defaults(jawsim_one_thread_openmp)

add_executable(jawsim app/main.cpp)
target_link_libraries(jawsim PRIVATE jawsim_study CLI11::CLI11 jawsim_one_thread_openmp)
jawsim_target_defaults(jawsim)
add_dependencies(jawsim jawsim_layering)
