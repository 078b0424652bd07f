# Browser rendering tests: track-plot's SVG pictures rendered by headless Chromium and checked.
add_test(NAME "browser: track-plot SVG in headless chromium"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/track_plot_chromium.sh ${PROJECT_BINARY_DIR}/tools ${PROJECT_SOURCE_DIR})
set_tests_properties("browser: track-plot SVG in headless chromium" PROPERTIES TIMEOUT 300)
