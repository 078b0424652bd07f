# Fault-injection tests (issue 10): output faults, in-place edits under faults, kill -9 during an
# edit, truncated logs, time going backwards, an unplugged serial device, a silent link. The long
# forms (200 kill trials, the load tests) are in examples/reliability.sh.
set(faults_dir ${CMAKE_CURRENT_SOURCE_DIR})
foreach(script output inplace kill9 time_order serial link_silent)
  if(EXISTS ${faults_dir}/${script}.sh)
    add_test(NAME "faults: ${script}"
             COMMAND bash ${faults_dir}/${script}.sh ${PROJECT_BINARY_DIR}/tools ${PROJECT_SOURCE_DIR})
    set_tests_properties("faults: ${script}" PROPERTIES TIMEOUT 120)
  endif()
endforeach()
