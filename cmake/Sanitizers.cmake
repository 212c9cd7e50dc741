# Sanitizer and fuzzing builds (docs/reliability.md). Included once from the root CMakeLists.txt,
# before the modules, so every target of the tree gets the same instrumentation.
#   -DJANSSEN_SANITIZE=address,undefined   compile and link everything with -fsanitize=<list>
#                                          (-O1 -g -fno-omit-frame-pointer, no recovery: the first
#                                          report aborts the process, so a test fails on it)
#   -DJANSSEN_FUZZ=ON                      clang only: also instrument for libFuzzer (fuzzer-no-link)
#                                          and build the fuzz targets of fuzz/ (ctest label `fuzz`)
# The preset `sanitize` of CMakePresets.json sets both with clang-14.
set(JANSSEN_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target (e.g. address,undefined); empty: none")
option(JANSSEN_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; label 'fuzz')" OFF)

if(JANSSEN_SANITIZE)
  add_compile_options(-fsanitize=${JANSSEN_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=${JANSSEN_SANITIZE})
  message(STATUS "Janssen: sanitizers ${JANSSEN_SANITIZE}")
endif()

if(JANSSEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "JANSSEN_FUZZ=ON needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  # Coverage feedback for libFuzzer in the libraries; the fuzz targets link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
