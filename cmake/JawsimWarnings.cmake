# jawsim_target_defaults(<target>): warnings, sanitizers and CPU flags, per target.
function(jawsim_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wconversion-null)
  # sqrt and friends need not set errno (nothing reads it): sqrt becomes one
  # instruction with no error branch in the spring loop.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  if(JAWSIM_SANITIZE)
    # Every UB check fails the process (-fno-sanitize-recover), and so does a float to
    # integer conversion out of range.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined,float-cast-overflow
                                             -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    if(NOT JAWSIM_SANITIZE_FULL)
      # Without these the whole suite runs about 4 times faster under the sanitizers
      # (tools/test_sanitizers.sh): with GCC each one alone made a face simulation 3 to
      # 5 times slower, as its checks stop Eigen's small fixed-size products from being
      # inlined. Left out: ASan's use-after-scope and UBSan's alignment, null,
      # object-size, pointer-overflow and vptr (ASan still reports a null or wild access).
      target_compile_options(${target} PRIVATE -fno-sanitize-address-use-after-scope
                             -fno-sanitize=alignment,null,object-size,pointer-overflow,vptr)
    endif()
  endif()
  if(JAWSIM_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
