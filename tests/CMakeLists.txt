include(GoogleTest)

# jawsim_add_test(<name> <sources...>): one gtest binary, its cases discovered by ctest.
function(jawsim_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE jawsim_all jawsim_one_thread_openmp GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    JAWSIM_BINARY="$<TARGET_FILE:jawsim>"
    JAWSIM_SOURCE_ASSETS="${JAWSIM_ASSET_DIR}")
  jawsim_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

jawsim_add_test(test_forces test_forces.cpp)
# append_g17 against snprintf("%.17g") (jawsim/base/g17.hpp).
jawsim_add_test(test_g17 test_g17.cpp)
jawsim_add_test(test_integrators test_integrators.cpp)
jawsim_add_test(test_implicit test_implicit.cpp)
# Steihaug's truncated CG in a trust region, the static solve's linear step.
jawsim_add_test(test_trust_region test_trust_region.cpp)
jawsim_add_test(test_rest_mode test_rest_mode.cpp)
jawsim_add_test(test_start_at_rest test_start_at_rest.cpp)
jawsim_add_test(test_face_skin test_face_skin.cpp)
jawsim_add_test(test_active_set test_active_set.cpp)
jawsim_add_test(test_face_scene test_face_scene.cpp)
# Blend frames between skull and mandible; the open mouth: skin covers teeth and jaw at
# full gape (issue 5).
jawsim_add_test(test_blend_frames test_blend_frames.cpp)
jawsim_add_test(test_face_open_mouth test_face_open_mouth.cpp)
# Skin-bone contact: depth, force and Jacobian, resting depth, the mandible's pieces, keys.
jawsim_add_test(test_bone_contact test_bone_contact.cpp)
jawsim_add_test(test_scene test_scene.cpp)
jawsim_add_test(test_cli test_cli.cpp)
# Replaces global operator new to count allocations: a binary of its own.
jawsim_add_test(test_no_allocation test_no_allocation.cpp)
add_dependencies(test_cli jawsim)
# Bad input, caps, signals and determinism through the binary (tests/cli_support.hpp).
jawsim_add_test(test_robustness test_robustness.cpp)
add_dependencies(test_robustness jawsim)
# The jaw rig (Bullet behind src/rig/): limits, servos, contact, interpolation, scenes.
jawsim_add_test(test_jaw_rig test_jaw_rig.cpp)
jawsim_add_test(test_jaw_scene test_jaw_scene.cpp)
# Replaces global operator new to count allocations: a binary of its own.
jawsim_add_test(test_jaw_no_allocation test_jaw_no_allocation.cpp)
# Offscreen rendering (OSMesa): silhouettes, depth, orientation, blending; PNG, camera,
# ffmpeg call; the face renderer on the bundled assets.
jawsim_add_test(test_render test_render.cpp)
jawsim_add_test(test_render_io test_render_io.cpp)
jawsim_add_test(test_render_face test_render_face.cpp)
# The Bullet soft body (--skin bullet, src/bullet/): analytic oscillator and chain,
# first-order convergence, damping and moving anchors against our RK4, refusals.
jawsim_add_test(test_bullet_skin test_bullet_skin.cpp)
# jawsim compare: files, columns, first-order distances, exit codes; run --skin bullet.
jawsim_add_test(test_compare test_compare.cpp)
add_dependencies(test_compare jawsim)
# jawsim run with rendering: frames, initial_final.png, --no-render, keys, --video.
jawsim_add_test(test_render_run test_render_run.cpp)
add_dependencies(test_render_run jawsim)
# jawsim study (src/study/): spectrum and stability theory against analytic lattices, the
# stability and work-precision sweeps on the one-node oscillator, the CLI end to end.
jawsim_add_test(test_study_spectrum test_study_spectrum.cpp)
jawsim_add_test(test_study_stability test_study_stability.cpp)
jawsim_add_test(test_study_work_precision test_study_work_precision.cpp)
jawsim_add_test(test_study test_study.cpp)
add_dependencies(test_study jawsim)
# The committed meshes are exactly what tools/gen_assets.py writes, and pass its checks.
find_program(JAWSIM_PYTHON3 python3 REQUIRED)
add_test(NAME Assets.GeneratorReproducesTheCommittedMeshes
         COMMAND ${JAWSIM_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/check_assets.py)
set_tests_properties(Assets.GeneratorReproducesTheCommittedMeshes PROPERTIES TIMEOUT 300)
# tools/jaw_csv_diff.py (jaw.csv against jaw.csv as mandible-point distances): its geometry
# against rotations and shifts whose displacements are known in closed form.
add_test(NAME Tools.JawCsvDiffMatchesClosedFormDisplacements
         COMMAND ${JAWSIM_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/jaw_csv_diff.py --self-test)
# The fuzzers' finds (tests/fuzz/regressions/) and seeds (tests/fuzz/corpus/) through the
# fuzz targets' entry points, with this compiler and no libFuzzer (tools/fuzz.sh fuzzes).
jawsim_add_test(test_fuzz_regressions test_fuzz_regressions.cpp fuzz/fuzz_entry.cpp)
target_compile_definitions(test_fuzz_regressions PRIVATE
  JAWSIM_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
# What a mesh file must pass before assimp reads it (jawsim/mesh/assimp_preflight.hpp).
jawsim_add_test(test_assimp_preflight test_assimp_preflight.cpp)

# The stage layering (cmake/JawsimStages.cmake): the tree follows it, and the check fails,
# naming file and rule, on a planted lattice header that includes the renderer and a
# planted lattice source that includes Bullet (tests/layering/planted/).
add_test(NAME Layering.TheTreeFollowsTheStageTable
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
add_test(NAME Layering.ALatticeHeaderIncludingTheRendererIsRefused
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering/planted
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(Layering.ALatticeHeaderIncludingTheRendererIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION
  "include/jawsim/lattice/uses_renderer.hpp: stage 'lattice' includes jawsim/render/ \\(it may use: lattice, base\\)")
add_test(NAME Layering.ALatticeSourceIncludingBulletIsRefused
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/layering/planted
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layering.cmake)
set_tests_properties(Layering.ALatticeSourceIncludingBulletIsRefused PROPERTIES
  PASS_REGULAR_EXPRESSION
  "src/lattice/uses_bullet.cpp: stage 'lattice' includes bullet \\(only rig and food and bullet may\\)")

# The installed package (tests/install/test_install.sh): a consumer project built against
# it, the installed binary alone on the default scene, and the Debian package. Not in the
# sanitizer build: the consumer links the static libraries, which would need the
# sanitizer runtime, and the installed tree is the Release one.
if(NOT JAWSIM_SANITIZE)
  foreach(part consumer binary deb)
    add_test(NAME Install.${part}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${part}
                     ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
    set_tests_properties(Install.${part} PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  endforeach()
endif()

# The mesh importer's child process and its wire format (jawsim/mesh/mesh_import.hpp).
jawsim_add_test(test_mesh_import test_mesh_import.cpp)
target_include_directories(test_mesh_import PRIVATE ${PROJECT_SOURCE_DIR}/src/mesh)

# glTF export and the viewer (src/export/, issue 17): the GLB read back, the Khronos
# glTF-Validator (node, tools/web), `jawsim export DIR`, viewer.html in headless Chromium.
jawsim_add_test(test_export test_export.cpp)
add_dependencies(test_export jawsim)
target_compile_definitions(test_export PRIVATE JAWSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Food in the mouth (src/food/): plate squeeze, spring-back and flow, pull-off,
# crushing and mass bookkeeping, the chewing scenes.
jawsim_add_test(test_food test_food.cpp)
jawsim_add_test(test_food_scene test_food_scene.cpp)
add_dependencies(test_food_scene jawsim)
# Replaces global operator new to count allocations: a binary of its own.
jawsim_add_test(test_food_no_allocation test_food_no_allocation.cpp)
