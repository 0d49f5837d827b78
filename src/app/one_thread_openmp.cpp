// OpenMP parallel regions run on the calling thread, without libgomp's per-region cost.
//
// Debian's CHOLMOD calls GOMP_parallel (libgomp's entry for `#pragma omp parallel`) for
// every loop over a supernode's columns, thousands per factorization. Even a region held
// to the calling thread (keep_cholmod_on_the_calling_thread in cholmod_factor.cpp) costs
// libgomp a team: a malloc, its set-up, and an unconditional futex wake from its final
// barrier, a system call, slow on a VM. A chew.json run made 31 000 of them, and they
// were 40 % of a factorization of the default face (bench_face_solver BM_FaceFactorize:
// 22 -> 13 ms).
//
// This definition, in the program, takes the place of libgomp's for the libraries loaded
// with it: the dynamic linker binds CHOLMOD's reference to the first definition in the
// global scope, and the program's comes first. It runs the region's body on the calling
// thread and does nothing else, which is the one-thread region libgomp would have run:
// CHOLMOD's regions hold static-schedule loops only, which take their share from
// omp_get_num_threads() and omp_get_thread_num(), and outside any team libgomp answers 1
// and 0, so the body runs every iteration. libcholmod imports nothing else from libgomp
// (`nm -D --undefined-only libcholmod.so.3`), OpenBLAS is Debian's serial build, and
// jawsim itself is not compiled with OpenMP.
//
// Linked into jawsim, the tests and the benchmarks only (the object library
// jawsim_one_thread_openmp), never into the installed stage libraries: a program that
// links those keeps its own OpenMP.

extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned /*num_threads*/,
                              unsigned /*flags*/) {
  fn(data);
}
