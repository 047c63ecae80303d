# polyiso_warnings(target): our own code builds with -Wall -Wextra -Wpedantic, as errors by default.
function(polyiso_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ (std::regex, std::function)
  # when the sanitizers change inlining; keep the sanitizer build usable with -Werror.
  if(POLYISO_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
  if(POLYISO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
