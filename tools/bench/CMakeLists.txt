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
