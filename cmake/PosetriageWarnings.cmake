# posetriage_target_defaults(<target>): warnings and options shared by every target.
#   POSETRIAGE_SANITIZE=address,undefined  builds every target with those sanitizers (frame
#                                           pointers kept; UBSan halts on the first error)
#   POSETRIAGE_FUZZ=ON                      adds libFuzzer's coverage instrumentation (clang only)
if(POSETRIAGE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "POSETRIAGE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang "
                      "-DCMAKE_CXX_COMPILER=clang++, or use scripts/fuzz.sh")
endif()

function(posetriage_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(POSETRIAGE_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
  if(POSETRIAGE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${POSETRIAGE_SANITIZE} -fno-omit-frame-pointer
                           -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${POSETRIAGE_SANITIZE})
  endif()
  if(POSETRIAGE_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
