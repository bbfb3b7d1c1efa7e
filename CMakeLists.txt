cmake_minimum_required(VERSION 3.18)
project(cfii VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

# The optimised CVODE of scripts/build-sundials.sh when it is there, else the system's.
if(NOT SUNDIALS_DIR AND EXISTS "${PROJECT_SOURCE_DIR}/.deps/sundials/lib/cmake/sundials/SUNDIALSConfig.cmake")
  set(SUNDIALS_DIR "${PROJECT_SOURCE_DIR}/.deps/sundials/lib/cmake/sundials")
endif()
find_package(SUNDIALS CONFIG REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
message(STATUS "SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
find_package(muparser CONFIG REQUIRED)
find_package(LAPACK REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
pkg_check_modules(CHECK IMPORTED_TARGET check)

# AddressSanitizer and UndefinedBehaviorSanitizer over cfii and its tests.
option(CFII_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(CFII_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(cfii_core STATIC
  src/error.c src/expr.c src/linalg.c src/scenario.c src/controller.c
  src/closedloop.c src/integrator.c src/output.c src/run.c src/sweep.c src/batch.c src/cli.c)
target_include_directories(cfii_core PUBLIC include)
target_compile_options(cfii_core PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(cfii_core PRIVATE CFII_VERSION="${PROJECT_VERSION}")
target_link_libraries(cfii_core
  PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
         muparser::muparser PkgConfig::YAML PkgConfig::NETTLE ${LAPACK_LIBRARIES} m)

# libFuzzer targets (scripts/fuzz.sh configures this with clang).
option(CFII_FUZZ "build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(CFII_FUZZ)
  target_compile_options(cfii_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  foreach(f scenario expr)
    add_executable(fuzz_${f} fuzz/fuzz_${f}.c)
    target_compile_options(fuzz_${f} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${f} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${f} PRIVATE cfii_core)
  endforeach()
endif()

add_executable(cfii src/main.c)
target_compile_options(cfii PRIVATE -Wall -Wextra -Werror)
target_link_libraries(cfii PRIVATE cfii_core)

include(CTest)
if(BUILD_TESTING)
  if(NOT CHECK_FOUND)
    message(FATAL_ERROR "the tests need Check (Debian: check); or configure with -DBUILD_TESTING=OFF")
  endif()
  add_subdirectory(tests)
endif()
