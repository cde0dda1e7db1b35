# Which room may include which (README.md, Layout): the tree's quoted includes, and the check
# itself refusing a tree that breaks the rules.
add_test(NAME layers.includes_stay_in_their_rooms
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh ${PROJECT_SOURCE_DIR})
add_test(NAME layers.check_refuses_a_forbidden_include
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_includes_test.sh ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh)
set_tests_properties(layers.includes_stay_in_their_rooms layers.check_refuses_a_forbidden_include
  PROPERTIES LABELS unit)
