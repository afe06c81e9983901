# The installed package: cmake --install into a temporary prefix, then the installed CLI,
# Python package and an out-of-tree consumer project (its own task via tasc_add_task()).
add_test(NAME install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(install.consumer PROPERTIES TIMEOUT 900 LABELS "install;slow" RUN_SERIAL TRUE)
