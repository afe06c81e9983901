# The rooms' include rule, enforced (docs/architecture.md): hal includes nothing of the
# kernel, the simulated world or the loop, and links no other tasc target.
set(hal_links "")
foreach(t tasc_hal tasc_hal_objects)
  foreach(p LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(l ${t} ${p})
    if(l)
      list(APPEND hal_links ${l})
    endif()
  endforeach()
endforeach()
# $<LINK_ONLY:x> (a static library's private links): x; other generator expressions: their text.
string(REGEX REPLACE "\\$<LINK_ONLY:([^>]*)>" "\\1" hal_links "${hal_links}")
string(REPLACE "$<" "" hal_links "${hal_links}")
string(REPLACE ">" "" hal_links "${hal_links}")
string(REPLACE ";" "|" hal_links "${hal_links}")
add_test(NAME architecture.hal_includes_no_kernel
         COMMAND ${CMAKE_COMMAND} -DHAL_DIR=${PROJECT_SOURCE_DIR}/hal "-DHAL_LINKS=${hal_links}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_hal_rule.cmake)
# The checker fails on a hal file that includes the kernel, and on a hal link to a tasc
# target, naming them (run_and_match.sh: the exit status and the output).
add_test(NAME architecture.selftest_bad_include
         COMMAND bash ${run_and_match} nonzero "bad_source\\.hpp:4: includes 'tasc/task_kernel\\.hpp'" --
                 ${CMAKE_COMMAND} -DHAL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/bad_hal
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_hal_rule.cmake)
add_test(NAME architecture.selftest_bad_link
         COMMAND bash ${run_and_match} nonzero "the hal targets link 'tasc::kernel'" --
                 ${CMAKE_COMMAND} -DHAL_DIR=${PROJECT_SOURCE_DIR}/hal "-DHAL_LINKS=yaml-cpp|tasc::kernel"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_hal_rule.cmake)
