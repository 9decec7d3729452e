# Browser test of the dashboard (web_static/): a real gsd + two uav-sim processes, Debian's
# Chromium driven by playwright-core (installed into web_static/node_modules by
# scripts/install-deps.sh). Screenshots, logs and results.json land in
# ${CMAKE_CURRENT_BINARY_DIR}/dashboard.
find_program(GS_NODE node)
if(NOT GS_NODE)
  message(WARNING "node not found: the dashboard browser test is not registered "
                  "(scripts/install-deps.sh installs nodejs)")
  return()
endif()

add_test(NAME web_dashboard
         COMMAND ${GS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.mjs
                 ${CMAKE_CURRENT_BINARY_DIR}/dashboard)
set_tests_properties(web_dashboard PROPERTIES
  LABELS "browser;slow"
  SKIP_RETURN_CODE 77
  TIMEOUT 300
  # Its mid-mission pause must stay inside the UAVs' 3 s DDS liveliness lease: keep the
  # machine's two cores for it rather than racing another test for them.
  RUN_SERIAL TRUE
  ENVIRONMENT "GS_BIN_DIR=${CMAKE_BINARY_DIR}/bin;GS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
