# CMake helpers of snake_common, available to every package that finds it.

# snake_common_warnings(<target>...): -Wall -Wextra on each target; -Werror as well where SNAKE_WERROR is ON
# (CI builds with it, so a new warning fails the build there).
function(snake_common_warnings)
  foreach(t ${ARGN})
    target_compile_options(${t} PRIVATE -Wall -Wextra)
    if(SNAKE_WERROR)
      target_compile_options(${t} PRIVATE -Werror)
    endif()
  endforeach()
endfunction()
