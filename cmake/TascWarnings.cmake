# tasc_warnings(target): the project's warning set; errors when TASC_WERROR is ON (CI).
function(tasc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${TASC_WERROR}>:-Werror>)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+
  # at -O2 and above (GCC bug 105329); the warning says nothing about our code there.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()
