# Google Benchmark targets (speed is measured here, never in timed tests).
add_executable(bench_skin bench_skin.cpp)
target_link_libraries(bench_skin PRIVATE jawsim_all jawsim_one_thread_openmp benchmark::benchmark)
jawsim_target_defaults(bench_skin)

# The mesh importer's child process against an in-process read (README: Mesh import).
add_executable(bench_mesh_import bench_mesh_import.cpp)
target_link_libraries(bench_mesh_import PRIVATE jawsim_all jawsim_one_thread_openmp benchmark::benchmark)
jawsim_target_defaults(bench_mesh_import)

# The implicit solvers' assembly, factorization and solve on the bundled faces.
add_executable(bench_face_solver bench_face_solver.cpp)
target_link_libraries(bench_face_solver PRIVATE jawsim_all jawsim_one_thread_openmp benchmark::benchmark)
jawsim_target_defaults(bench_face_solver)

# The jaw rig on chew.json's motion: build, tooth hulls, its Bullet steps, the gap query.
add_executable(bench_rig bench_rig.cpp)
target_link_libraries(bench_rig PRIVATE jawsim_all jawsim_one_thread_openmp benchmark::benchmark)
jawsim_target_defaults(bench_rig)

# Each benchmark binary still runs on the bundled scenes and meshes it loads: a smoke run
# of its cheapest cases (the coarse face, the smallest grid), one short repetition each,
# no time asserted. A benchmark that throws on a changed scene file fails here (the
# face-solver benchmark did when chew.json moved to the head).
if(JAWSIM_BUILD_TESTS)
  set(jawsim_bench_smoke
      "bench_face_solver\;^BM_Face[A-Za-z]+/0(/1)?$"
      "bench_skin\;/1024(/1)?$"
      "bench_rig\;^BM_Rig(Build|TeethGap)$"
      "bench_mesh_import\;^BM_ImportMesh/mandible_in_process$")
  foreach(entry IN LISTS jawsim_bench_smoke)
    list(GET entry 0 bench)
    list(GET entry 1 filter)
    add_test(NAME Benchmarks.${bench}Runs
             COMMAND ${bench} --benchmark_filter=${filter} --benchmark_min_time=0.001)
  endforeach()
endif()
