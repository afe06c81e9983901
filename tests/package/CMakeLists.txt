# The Debian package (cmake/TascPackage.cmake): built with cpack from this build dir, unpacked
# into a scratch root (dpkg -x: nothing is installed on the machine) and run from there.
# package.deb makes it (about a minute: it installs everything and runs dpkg-shlibdeps), the
# others use it (CTest fixture tasc_deb).
set(script ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
foreach(step deb tree unit)
  add_test(NAME package.${step} COMMAND bash ${script} ${step} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${work})
endforeach()
set_tests_properties(package.deb PROPERTIES FIXTURES_SETUP tasc_deb TIMEOUT 900)
# The tree's run is paced in real time and its doctor measures wake-up latency, and so is the
# unit's command line (a real-time run of the simulated cell).
set_tests_properties(package.tree package.unit PROPERTIES FIXTURES_REQUIRED tasc_deb TIMEOUT 300
                     RESOURCE_LOCK realtime_timing)
set_tests_properties(package.deb package.tree package.unit PROPERTIES LABELS "package;slow")

# The unit as the build tree would run it (ExecStart = this build's tasc): systemd-analyze
# verify accepts it without a word (works without a running systemd).
file(READ "${PROJECT_SOURCE_DIR}/packaging/systemd/tasc@.service.in" unit_text)
string(REPLACE "@TASC_INSTALL_FULL_BINDIR@/tasc" "$<TARGET_FILE:tasc>" unit_text "${unit_text}")
string(REPLACE "@TASC_INSTALL_FULL_DOCDIR@" "${PROJECT_SOURCE_DIR}/docs" unit_text "${unit_text}")
file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/tasc@sim-cell.service" CONTENT "${unit_text}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/packaging/systemd/tasc@.service.in")
add_test(NAME package.unit_verify COMMAND bash -c
  "out=$(systemd-analyze verify --man=no \"$0\" 2>&1); rc=$?; echo \"$out\"; echo \"[systemd-analyze exit status $rc]\"; [ $rc -eq 0 ] && [ -z \"$out\" ]"
  "${CMAKE_CURRENT_BINARY_DIR}/tasc@sim-cell.service")
set_tests_properties(package.unit_verify PROPERTIES TIMEOUT 60)
