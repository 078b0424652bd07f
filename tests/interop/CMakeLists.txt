# Interoperability with an independent MAVLink implementation (npm node-mavlink, pinned in
# package-lock.json; installed by `make -f Makefile.examples deps`).
add_test(NAME "interop: mission-upload vs node-mavlink vehicle"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${PROJECT_BINARY_DIR}/tools)
set_tests_properties("interop: mission-upload vs node-mavlink vehicle" PROPERTIES TIMEOUT 180)
