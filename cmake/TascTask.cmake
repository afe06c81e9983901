# tasc_add_task(<name> <task.yaml>)
#
# Compiles a task file ahead of time into C++ (exact l/h Jacobians, fixed sizes, no heap)
# and makes a static library tasc::task::<name> whose header is <name>/<name>.hpp.
# The generated code is rebuilt when the task file or any template it includes changes.
#
# tasc-taskc writes the code as several translation units (docs/task-format.md, "The
# generated code"), each only when its content changed, so that an edit rebuilds only what it
# touches (a nominal value: <name>.cpp alone) and the loops compile in parallel.
function(tasc_add_task name file)
  get_filename_component(task_file "${file}" ABSOLUTE)
  set(gen_root "${CMAKE_CURRENT_BINARY_DIR}/tasc_generated")
  set(out "${gen_root}/${name}")
  set(sources "${out}/${name}.cpp" "${out}/${name}_shared.cpp" "${out}/${name}_direct.cpp"
              "${out}/${name}_kinematics.cpp"
              "${out}/${name}_equations.cpp")
  foreach(part RANGE 3)  # the generator's kParts loop translation units
    list(APPEND sources "${out}/${name}_loops_${part}.cpp")
  endforeach()
  add_custom_command(
    OUTPUT "${out}/${name}.hpp" "${out}/${name}_internal.hpp" ${sources}
    COMMAND tasc::taskc "${task_file}" --name ${name} --out-dir "${out}" --depfile "${out}/${name}.d"
    DEPENDS "${task_file}" tasc::taskc
    DEPFILE "${out}/${name}.d"
    COMMENT "tasc: compiling task '${name}' from ${file}"
    VERBATIM)
  add_library(tasc_task_${name} STATIC ${sources} "${out}/${name}.hpp" "${out}/${name}_internal.hpp")
  add_library(tasc::task::${name} ALIAS tasc_task_${name})
  target_include_directories(tasc_task_${name} PUBLIC "$<BUILD_INTERFACE:${gen_root}>")
  target_link_libraries(tasc_task_${name} PUBLIC tasc::kernel)
  if(COMMAND tasc_warnings)
    tasc_warnings(tasc_task_${name})
  endif()
  set_property(GLOBAL APPEND PROPERTY TASC_TASKS ${name})
endfunction()
