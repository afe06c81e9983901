# The libFuzzer run (clang++-19, a separate project): 20 s over the frame decoders and the
# configuration parser, corpus in tests/hal/fuzz_corpus. Fails if clang-19 is missing.
set(TASC_FUZZ_SECONDS 20 CACHE STRING "libFuzzer run time of the hal.fuzz test (s)")
add_test(NAME hal.fuzz
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/build
          ${TASC_FUZZ_SECONDS})
set_tests_properties(hal.fuzz PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "fuzz: no crash")
