# posetriage_target_defaults(<target>): warnings and options shared by every target.
function(posetriage_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(POSETRIAGE_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
