# `cmake --install`: the libraries, headers, the tasc CLI, tasc-simcart, the task compiler,
# the Python package and a CMake package, so that a consumer project can
#
#   find_package(tasc REQUIRED)
#   tasc_add_task(mytask mytask.yaml)                 # its own task, compiled by tasc-taskc
#   target_link_libraries(app PRIVATE tasc::task::mytask tasc::kernel)
#
# Installed targets (namespace tasc::): kernel, hal, tasks, sim, loop, embed, c,
# task::<shipped task>, and the executables taskc, tasc, simcart.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TASC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/tasc" CACHE STRING "CMake package directory")
set(TASC_INSTALL_PYTHONDIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Directory of the Python package tasc (Debian layout; add it to PYTHONPATH for another prefix)")
set(tasc_generated_include "${CMAKE_INSTALL_INCLUDEDIR}/tasc/generated")

get_property(tasc_all_tasks GLOBAL PROPERTY TASC_TASKS)
set(tasc_shipped_tasks "")
foreach(t IN LISTS tasc_all_tasks)
  get_target_property(dir tasc_task_${t} SOURCE_DIR)
  if(dir STREQUAL "${PROJECT_SOURCE_DIR}/tasks")  # the test-only tasks stay in the build tree
    list(APPEND tasc_shipped_tasks ${t})
  endif()
endforeach()

set(tasc_export_libs tasc_kernel tasc_hal tasc_tasks tasc_json tasc_sim tasc_loop tasc_embed tasc_c)
foreach(t IN LISTS tasc_shipped_tasks)
  list(APPEND tasc_export_libs tasc_task_${t})
  set_target_properties(tasc_task_${t} PROPERTIES EXPORT_NAME task::${t})
  set_property(TARGET tasc_task_${t} APPEND PROPERTY INTERFACE_INCLUDE_DIRECTORIES
               "$<INSTALL_INTERFACE:${tasc_generated_include}>")
  install(FILES "${PROJECT_BINARY_DIR}/tasks/tasc_generated/${t}/${t}.hpp" DESTINATION "${tasc_generated_include}/${t}")
endforeach()
foreach(lib kernel hal tasks json sim loop embed c)
  set_target_properties(tasc_${lib} PROPERTIES EXPORT_NAME ${lib})
  set_property(TARGET tasc_${lib} APPEND PROPERTY INTERFACE_INCLUDE_DIRECTORIES
               "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
endforeach()
set_target_properties(tasc-taskc PROPERTIES EXPORT_NAME taskc)
set_target_properties(tasc PROPERTIES EXPORT_NAME tasc)
set_target_properties(tasc-simcart PROPERTIES EXPORT_NAME simcart)

install(TARGETS ${tasc_export_libs} tasc-taskc tasc tasc-simcart
        EXPORT tascTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS tasc-c-example RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Headers: the kernel, hal, the loop, the C API and the run-time face.
foreach(dir kernel/include hal/include kernel/json/include kernel/sim/include kernel/loop/include bindings/c/include)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()

# The task templates (robots, sensors) a consumer's task file may include, and the hal configs.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/tasks/templates/" DESTINATION ${CMAKE_INSTALL_DATADIR}/tasc/templates)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/hal/config/" DESTINATION ${CMAKE_INSTALL_DATADIR}/tasc/hal)
# The example cell files (docs/cell-config.md) next to them: share/tasc/cells/can-cell.yaml names
# ../hal/rosta-sensors.yaml, in the source tree through the link config/hal -> ../hal/config.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/config/cells/" DESTINATION ${CMAKE_INSTALL_DATADIR}/tasc/cells)
install(FILES "${PROJECT_SOURCE_DIR}/bindings/c/examples/embed_kernel.c" DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# The Python package: the module and the same plotting.py `tasc run` uses.
if(TARGET tasc_python)
  install(TARGETS tasc_python LIBRARY DESTINATION "${TASC_INSTALL_PYTHONDIR}/tasc")
  install(FILES "${PROJECT_SOURCE_DIR}/bindings/python/tasc/__init__.py"
                "${PROJECT_SOURCE_DIR}/bindings/python/tasc/plotting.py"
          DESTINATION "${TASC_INSTALL_PYTHONDIR}/tasc")
endif()

# The CMake package.
install(EXPORT tascTargets NAMESPACE tasc:: DESTINATION "${TASC_INSTALL_CMAKEDIR}")
install(FILES "${PROJECT_SOURCE_DIR}/cmake/TascTask.cmake" "${PROJECT_SOURCE_DIR}/cmake/TascWarnings.cmake"
        DESTINATION "${TASC_INSTALL_CMAKEDIR}")
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/tascConfig.cmake.in"
                              "${PROJECT_BINARY_DIR}/tascConfig.cmake"
                              INSTALL_DESTINATION "${TASC_INSTALL_CMAKEDIR}"
                              PATH_VARS TASC_INSTALL_PYTHONDIR CMAKE_INSTALL_DATADIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/tascConfigVersion.cmake"
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/tascConfig.cmake" "${PROJECT_BINARY_DIR}/tascConfigVersion.cmake"
        DESTINATION "${TASC_INSTALL_CMAKEDIR}")

# An installed `tasc run` plots with the installed plotting.py (bindings/cli/run_command.cpp).
set_property(TARGET tasc APPEND PROPERTY COMPILE_DEFINITIONS
             "TASC_INSTALLED_PLOT_SCRIPT=\"${TASC_INSTALL_PYTHONDIR}/tasc/plotting.py\"")
