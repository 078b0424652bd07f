# libFuzzer targets, one per parser (OHBY_FUZZ=ON, clang): fuzz_<name> from fuzz_<name>.cpp.
# The library is already instrumented (fuzzer-no-link, ASan, UBSan) by the top-level options;
# -fsanitize=fuzzer adds libFuzzer's main. Run them with tests/fuzz/run.sh.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzz_srcs)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # The parser modules only: ohby_all would also pull in ohby_app and the tools' code.
  target_link_libraries(${name} PRIVATE ohby_capture ohby_io ohby_link ohby_mission ohby_plan)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND fuzz_targets ${name})
endforeach()
add_custom_target(fuzz DEPENDS ${fuzz_targets})
