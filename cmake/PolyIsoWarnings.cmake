# polyiso_warnings(target): our own code builds with -Wall -Wextra -Wpedantic, as errors by default.
function(polyiso_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(POLYISO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
