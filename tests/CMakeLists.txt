# The tasc test suite: GoogleTest executables (one CTest test per TEST) and command-line
# tests of the `tasc` and `tasc-taskc` executables.
find_package(GTest REQUIRED)
include(GoogleTest)

# Reusable test support: the heap-allocation counter (tasc::allocation_counter, the one in
# kernel/realtime's room: it replaces the global allocation functions of every executable
# it is linked into) and header-only task helpers.
add_library(tasc_test_support INTERFACE)
target_include_directories(tasc_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tasc_test_support INTERFACE tasc::kernel tasc::allocation_counter)

# The good task files are compiled like the shipped tasks (tasc::task::minimal, ::bare).
tasc_add_task(minimal task_files/good/minimal.yaml)
tasc_add_task(bare task_files/good/bare.yaml)
# Edge cases the compiler accepts (long, deep, odd text): their generated code must compile.
tasc_add_task(edge_cases task_files/good/edge_cases.yaml)

# tasc_test(<name> LIBS...): tests/<name>.cpp linked with gtest_main and LIBS.
function(tasc_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE GTest::gtest_main tasc_test_support ${ARGN})
  target_compile_definitions(${name} PRIVATE TASC_TEST_TASK_FILES="${CMAKE_CURRENT_SOURCE_DIR}/task_files"
                                             TASC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  tasc_warnings(${name})
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
endfunction()

tasc_test(test_spatial tasc::kernel)
tasc_test(test_task_jacobians tasc::tasks)
tasc_test(test_loop_closure tasc::task::rosta tasc::task::tripod_laser)
tasc_test(test_no_allocation tasc::task::rosta tasc::task::tripod_laser)
target_compile_definitions(test_no_allocation PRIVATE EIGEN_RUNTIME_NO_MALLOC)
tasc_test(test_task_errors tasc_taskc_lib tasc::task::minimal tasc::task::bare tasc::task::edge_cases)
tasc_test(test_expression tasc_taskc_lib)
# The generated code's shape, and RoSta against the frozen output of the previous generator
# (bench/baseline, compiled in under its own namespace).
tasc_test(test_generated_code tasc_taskc_lib tasc::tasks tasc::task::minimal tasc::task::bare tasc::task::edge_cases)
target_sources(test_generated_code PRIVATE ${PROJECT_SOURCE_DIR}/bench/baseline/rosta_baseline.cpp)
target_include_directories(test_generated_code PRIVATE ${PROJECT_SOURCE_DIR}/bench)
tasc_test(test_differential_drive tasc::task::rosta)

# ----- command-line tests ------------------------------------------------------------------
# run_and_match.sh checks the exit status AND the output (PASS_REGULAR_EXPRESSION alone
# would ignore the exit status).
set(run_and_match ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_and_match.sh)

function(tasc_cli_test name expect)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "MATCH;COMMAND")
  add_test(NAME cli.${name} COMMAND bash ${run_and_match} ${expect} ${arg_MATCH} -- ${arg_COMMAND})
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 60)
endfunction()

tasc_cli_test(task_list zero MATCH "^rosta " "^tripod_laser " COMMAND $<TARGET_FILE:tasc> task list)
tasc_cli_test(task_check_rosta zero
  MATCH "\"task\": \"rosta\"" "\"points\": 1000" "max_rel_error" "\"ok\": true"
  COMMAND $<TARGET_FILE:tasc> task check rosta --points 1000 --json)
tasc_cli_test(task_check_tripod_laser zero
  MATCH "\"task\": \"tripod_laser\"" "\"points\": 1000" "max_rel_error" "\"ok\": true"
  COMMAND $<TARGET_FILE:tasc> task check tripod_laser --points 1000 --json --seed 3)
tasc_cli_test(task_check_text zero MATCH "worst [0-9.e+-]+: ok" "Lq" "Hf"
  COMMAND $<TARGET_FILE:tasc> task check rosta --points 20)
tasc_cli_test(task_info_rosta zero
  MATCH "chi_q 9, chi_f 24, chi_u 30" "4 loops" "differential drive"
  COMMAND $<TARGET_FILE:tasc> task info rosta)
tasc_cli_test(task_check_unknown nonzero
  MATCH "unknown task 'nosuchtask'" "compiled tasks: .*rosta" "tripod_laser"
  COMMAND $<TARGET_FILE:tasc> task check nosuchtask)
tasc_cli_test(task_check_bad_points nonzero MATCH "points"
  COMMAND $<TARGET_FILE:tasc> task check rosta --points 0)

tasc_cli_test(taskc_bad_file nonzero
  MATCH "open_loop\\.yaml:13:[0-9]+: error: loop 'contact' does not close back to its start"
  COMMAND $<TARGET_FILE:tasc-taskc> ${CMAKE_CURRENT_SOURCE_DIR}/task_files/bad/open_loop.yaml --check)
tasc_cli_test(taskc_bad_generate nonzero
  MATCH "unknown_field\\.yaml:11:5: error: unknown field 'handels'"
  COMMAND $<TARGET_FILE:tasc-taskc> ${CMAKE_CURRENT_SOURCE_DIR}/task_files/bad/unknown_field.yaml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/taskc_bad_out)
tasc_cli_test(taskc_good_file zero
  MATCH "^minimal: 6 robot, 6 feature, 6 uncertainty coordinates, 1 loops"
  COMMAND $<TARGET_FILE:tasc-taskc> ${CMAKE_CURRENT_SOURCE_DIR}/task_files/good/minimal.yaml --check)
tasc_cli_test(taskc_name_mismatch nonzero MATCH "the build names this task 'other'"
  COMMAND $<TARGET_FILE:tasc-taskc> ${CMAKE_CURRENT_SOURCE_DIR}/task_files/good/minimal.yaml --check --name other)

# The wrapper itself must fail on a wrong exit status and on missing output.
add_test(NAME cli.selftest_wrong_status COMMAND bash ${run_and_match} nonzero "hello" -- echo hello)
add_test(NAME cli.selftest_no_match COMMAND bash ${run_and_match} zero "goodbye" -- echo hello)
set_tests_properties(cli.selftest_wrong_status cli.selftest_no_match PROPERTIES WILL_FAIL TRUE)

# The command line's input checks, unknown words, --version.
add_subdirectory(cli)

# Kernel, simulated backend and closed-loop tests.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/CMakeLists.txt)
  add_subdirectory(kernel)
endif()
add_subdirectory(hal)
# The rooms of the simulated world and of the loop.
add_subdirectory(sim)
add_subdirectory(loop)
# The include rule of the rooms (docs/architecture.md), enforced.
add_subdirectory(architecture)
# The task compiler under libFuzzer (clang-19), like tests/hal/fuzz.
add_subdirectory(fuzz_taskc)
add_subdirectory(realtime)
add_subdirectory(dds)

# The faces: the C API, the Python module, the installed package.
add_subdirectory(c)
add_subdirectory(python)
add_subdirectory(install)
# The Debian package (cpack -G DEB), unpacked into a scratch root and run from there; its systemd unit.
add_subdirectory(package)
# Hardware-in-the-loop tests in a QEMU VM with vcan (label hil; tests/hil/README.md).
add_subdirectory(hil)
