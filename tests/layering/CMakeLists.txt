# The one-way module dependencies (README, Layout), checked on the source tree; and the check
# itself on a planted violation, so that it is known to fail when it should.
add_test(NAME test_module_layering
  COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/check-layering.sh ${CMAKE_SOURCE_DIR})
add_test(NAME test_module_layering_detects
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_layering_check.sh
          ${CMAKE_SOURCE_DIR}/scripts/check-layering.sh)
set_tests_properties(test_module_layering test_module_layering_detects
  PROPERTIES LABELS unit TIMEOUT 60)
