# The Debian package (`cpack -G DEB` in the build directory, docs/deploy.md): everything
# `cmake --install` installs (TascInstall.cmake), under /usr, plus the systemd unit
# tasc@.service. The runtime dependencies are found by dpkg-shlibdeps (Debian's dpkg-dev)
# from the shared libraries the binaries link; what only the plots need is recommended.
include(GNUInstallDirs)

set(TASC_PACKAGE_PREFIX "/usr" CACHE PATH "Install prefix of the Debian package (cpack -G DEB)")

# The unit names the installed tasc (/usr/bin/tasc in the package): written at install time
# for the prefix of that install (cpack installs with CMAKE_INSTALL_PREFIX = the package's).
# systemd looks in <prefix>/lib/systemd/system for /usr and /usr/local alike (not the
# multiarch libdir).
install(CODE "
  set(TASC_INSTALL_FULL_BINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}\")
  set(TASC_INSTALL_FULL_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  string(SHA1 tasc_prefix_id \"\${CMAKE_INSTALL_PREFIX}\")
  set(tasc_unit \"${PROJECT_BINARY_DIR}/packaging/\${tasc_prefix_id}/tasc@.service\")
  configure_file(\"${PROJECT_SOURCE_DIR}/packaging/systemd/tasc@.service.in\" \"\${tasc_unit}\" @ONLY)
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\" TYPE FILE FILES \"\${tasc_unit}\")
")
install(FILES "${PROJECT_SOURCE_DIR}/docs/deploy.md" DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tasc)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "tasc maintainers <maintainers@users.noreply.tasc.example>")
set(CPACK_PACKAGING_INSTALL_PREFIX "${TASC_PACKAGE_PREFIX}")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # tasc_0.1.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # libyaml-cpp0.7, libddsc0debian, libsystemd0, libstdc++6, ...
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "${PROJECT_DESCRIPTION}
iTaSC-style constraint-based task specification compiled ahead of time, a fixed-rate
real-time loop, CiA 402 drives over SocketCAN, DDS state and commands. The tasc command
line (tasc run, tasc doctor), the systemd unit tasc@.service for a cell's configuration
/etc/tasc/<cell>.yaml, the libraries, headers and CMake package, the Python module.")
# systemd reads the new unit; no cell is enabled, started or restarted by the package
# (a running loop keeps its binary until someone restarts it when the cell is safe).
set(tasc_maint_dir "${PROJECT_BINARY_DIR}/packaging/debian")
foreach(script postinst postrm)
  file(WRITE "${tasc_maint_dir}/${script}"
       "#!/bin/sh\nset -e\nif [ -d /run/systemd/system ]; then systemctl daemon-reload >/dev/null 2>&1 || true; fi\nexit 0\n")
  file(CHMOD "${tasc_maint_dir}/${script}" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
       GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${tasc_maint_dir}/postinst;${tasc_maint_dir}/postrm")
include(CPack)
