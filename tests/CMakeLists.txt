# Unit and simulation tests (Check), run by ctest.
add_library(cfii_testsupport STATIC support.c)
target_include_directories(cfii_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(cfii_testsupport PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(cfii_testsupport PUBLIC CFII_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(cfii_testsupport PUBLIC cfii_core PkgConfig::CHECK)

foreach(t expr controller scenario closedloop example1 paper sweep)
  add_executable(check_${t} check_${t}.c)
  target_compile_options(check_${t} PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(check_${t} PRIVATE cfii_testsupport)
  add_test(NAME ${t} COMMAND check_${t})
  # No time limit: the suites run without forking (support.c).
  set_tests_properties(${t} PROPERTIES TIMEOUT 0)
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli PROPERTIES TIMEOUT 0)
add_test(NAME bounds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bounds.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plots.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
set_tests_properties(bounds plots PROPERTIES TIMEOUT 0)
add_test(NAME sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_cli PROPERTIES TIMEOUT 0)
