# Unit and simulation tests (Check), run by ctest.
add_library(cfii_testsupport STATIC support.c)
target_include_directories(cfii_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(cfii_testsupport PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(cfii_testsupport PUBLIC CFII_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(cfii_testsupport PUBLIC cfii_core PkgConfig::CHECK)

foreach(t expr numfmt controller scenario closedloop example1 paper sweep reference)
  add_executable(check_${t} check_${t}.c)
  target_compile_options(check_${t} PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(check_${t} PRIVATE cfii_testsupport)
  # No time limit (below): the suites run without forking (support.c).
  add_test(NAME ${t} COMMAND check_${t})
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME metrics COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/metrics.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME bounds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bounds.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plots.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME chain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/chain.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outputs.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME schedulers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/schedulers.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME submit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/submit.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME submit_schedulers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/submit-schedulers.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
# A one-host Grid Engine; skipped (77) where its packages cannot be installed.
add_test(NAME gridengine COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gridengine.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
set_tests_properties(gridengine PROPERTIES SKIP_RETURN_CODE 77)
# valgrind's memcheck replaces malloc only in a dynamically linked program,
# and LD_PRELOAD (tests/nomem.sh) needs one too: when cfii is linked
# statically (CMakeLists.txt), those tests run its twin, the same main.c on
# the same library with the C library shared.
if(CFII_EXE_STATIC)
  add_executable(cfii_dynamic ${PROJECT_SOURCE_DIR}/src/main.c)
  target_compile_options(cfii_dynamic PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(cfii_dynamic PRIVATE cfii_core)
  set(cfii_dyn $<TARGET_FILE:cfii_dynamic>)
else()
  set(cfii_dyn $<TARGET_FILE:cfii>)
endif()
add_test(NAME valgrind COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/valgrind.sh ${cfii_dyn} ${PROJECT_SOURCE_DIR})
add_test(NAME huge COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/huge.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
add_test(NAME values COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/values.sh $<TARGET_FILE:cfii> ${PROJECT_SOURCE_DIR})
# Out of memory in the CSV writer's thread, by a preloaded shim; not under
# the sanitizers, whose runtimes must come first and own malloc.
if(NOT CFII_SANITIZE)
  add_library(failthread MODULE failthread.c)
  target_compile_options(failthread PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(failthread PRIVATE ${CMAKE_DL_LIBS})
  add_test(NAME nomem COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/nomem.sh ${cfii_dyn}
           $<TARGET_FILE:failthread> ${PROJECT_SOURCE_DIR})
endif()

# The same scenarios under the other SUNDIALS major version: CFII_COMPARE_WITH
# names a cfii built against it (scripts/test.sh sets it).
set(CFII_COMPARE_WITH "" CACHE FILEPATH "a cfii built with the other SUNDIALS major version, for the sundials_agree test")
if(CFII_COMPARE_WITH)
  add_test(NAME sundials_agree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sundials-agree.sh
           $<TARGET_FILE:cfii> ${CFII_COMPARE_WITH} ${PROJECT_SOURCE_DIR})
endif()

# cmake --install into a temporary prefix, and the installed program, man
# page, scenarios and scripts used from another folder.
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})

# The quick subset (ctest -L quick): the unit and simulation suites and the
# command line, no valgrind, SLURM, Grid Engine, plots or large runs; what CI runs as an
# ordinary user.
set_tests_properties(expr numfmt controller scenario closedloop example1 paper sweep reference cli metrics
                     bounds sweep_cli schedulers outputs submit submit_schedulers install PROPERTIES LABELS quick)
# No time limit on any test (ctest's default is 1500 s).
get_property(all DIRECTORY PROPERTY TESTS)
set_tests_properties(${all} PROPERTIES TIMEOUT 0)
