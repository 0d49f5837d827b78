# jawsim_target_defaults(<target>): warnings, sanitizers and CPU flags, per target.
function(jawsim_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wconversion-null)
  # sqrt and friends need not set errno (nothing reads it): sqrt becomes one
  # instruction with no error branch in the spring loop.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  if(JAWSIM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
                                             -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(JAWSIM_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
