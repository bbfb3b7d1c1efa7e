cmake_minimum_required(VERSION 3.18)
project(cfii VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")

# The optimised CVODE of scripts/build-deps.sh when it is there, else the system's.
if(NOT SUNDIALS_DIR AND EXISTS "${PROJECT_SOURCE_DIR}/.deps/sundials/lib/cmake/sundials/SUNDIALSConfig.cmake")
  set(SUNDIALS_DIR "${PROJECT_SOURCE_DIR}/.deps/sundials/lib/cmake/sundials")
endif()
find_package(SUNDIALS CONFIG REQUIRED COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
message(STATUS "SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
# KLU (SuiteSparse's sparse LU) on SUNDIALS' compressed-column matrix.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
if(KLU_INCLUDE_DIR AND TARGET SUNDIALS::sunmatrixsparse)
  set(CFII_KLU SUNDIALS::sunmatrixsparse)
  set(CFII_KLU_LIBS klu amd colamd btf suitesparseconfig)
  message(STATUS "KLU from ${KLU_INCLUDE_DIR}")
else()
  message(WARNING "no KLU (Debian: libsuitesparse-dev): only dense linear solvers")
endif()
# muparser: the static build of scripts/build-deps.sh when it is there, else the system's.
if(NOT muparser_DIR AND EXISTS "${PROJECT_SOURCE_DIR}/.deps/muparser/lib/cmake/muparser/muparserConfig.cmake")
  set(muparser_DIR "${PROJECT_SOURCE_DIR}/.deps/muparser/lib/cmake/muparser")
endif()
find_package(muparser CONFIG REQUIRED)
get_target_property(CFII_MUPARSER_TYPE muparser::muparser TYPE)
message(STATUS "muparser from ${muparser_DIR} (${CFII_MUPARSER_TYPE})")
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)

# Static archives where Debian ships them. Each shared library costs start-up
# time in the dynamic linker, and start-up is a large part of a 20 ms run
# (OpenBLAS alone adds about 2 ms); the archives cost nothing until used.
option(CFII_STATIC_DEPS "link libyaml, nettle, KLU and LAPACK from their static archives when present" ON)
set(CFII_DEPS PkgConfig::YAML PkgConfig::NETTLE)
if(CFII_STATIC_DEPS)
  find_library(CFII_YAML_A NAMES libyaml.a)
  find_library(CFII_NETTLE_A NAMES libnettle.a)
  if(CFII_YAML_A AND CFII_NETTLE_A)
    set(CFII_DEPS ${CFII_YAML_A} ${CFII_NETTLE_A})
    include_directories(${YAML_INCLUDE_DIRS} ${NETTLE_INCLUDE_DIRS})
  endif()
  set(klu_a "")
  foreach(l ${CFII_KLU_LIBS})
    find_library(CFII_${l}_A NAMES lib${l}.a)
    list(APPEND klu_a ${CFII_${l}_A})
  endforeach()
  if(NOT klu_a MATCHES "NOTFOUND")
    set(CFII_KLU_LIBS ${klu_a})
  endif()
  # The reference LAPACK and BLAS (Debian's liblapack-dev and libblas-dev),
  # not OpenBLAS, whose thread pool starts with the process: cfii's LAPACK
  # matrices are a few rows, used at load time.
  set(ref /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
  if(EXISTS ${ref}/lapack/liblapack.a AND EXISTS ${ref}/blas/libblas.a)
    set(LAPACK_FOUND TRUE)
    # The Fortran runtime too, from gcc's own archives when it has them.
    set(fortran_rt gfortran)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libgfortran.a
                    OUTPUT_VARIABLE gf_a OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libquadmath.a
                    OUTPUT_VARIABLE qm_a OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(IS_ABSOLUTE "${gf_a}" AND IS_ABSOLUTE "${qm_a}")
      set(fortran_rt ${gf_a} ${qm_a})
    endif()
    set(LAPACK_LIBRARIES ${ref}/lapack/liblapack.a ${ref}/blas/libblas.a ${fortran_rt})
    message(STATUS "LAPACK: the reference, static")
  endif()
endif()
if(NOT LAPACK_FOUND)
  set(BLA_STATIC OFF)
  find_package(LAPACK REQUIRED)
endif()
pkg_check_modules(CHECK IMPORTED_TARGET check)

# AddressSanitizer and UndefinedBehaviorSanitizer over cfii and its tests.
option(CFII_SANITIZE "build with -fsanitize=address,undefined" OFF)
if(CFII_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(cfii_core STATIC
  src/error.c src/expr.c src/linalg.c src/scenario.c src/controller.c
  src/sparsity.c src/closedloop.c src/integrator.c src/output.c src/run.c src/sweep.c src/batch.c src/cli.c
  src/numfmt.cc)
target_include_directories(cfii_core PUBLIC include)
if(CFII_KLU)
  target_include_directories(cfii_core PRIVATE ${KLU_INCLUDE_DIR})
endif()
target_compile_options(cfii_core PRIVATE -Wall -Wextra -Werror)
set_source_files_properties(src/numfmt.cc PROPERTIES COMPILE_OPTIONS "-std=c++17")
target_compile_definitions(cfii_core PRIVATE CFII_VERSION="${PROJECT_VERSION}"
                           $<$<BOOL:${CFII_KLU}>:CFII_HAVE_KLU>)
target_link_libraries(cfii_core
  PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
         ${CFII_KLU} ${CFII_KLU_LIBS} muparser::muparser Threads::Threads ${CFII_DEPS} ${LAPACK_LIBRARIES} m)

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

# With muparser static, nothing else needs libstdc++ and libgcc as shared
# libraries (numfmt.cc uses only std::to_chars). Not under the sanitizers,
# whose runtimes replace operator new and delete.
if(CFII_STATIC_DEPS AND CFII_MUPARSER_TYPE STREQUAL "STATIC_LIBRARY" AND NOT CFII_SANITIZE
   AND NOT CFII_FUZZ)
  target_link_options(cfii_core INTERFACE -static-libstdc++ -static-libgcc)
endif()

add_executable(cfii src/main.c)
target_compile_options(cfii PRIVATE -Wall -Wextra -Werror)
target_link_libraries(cfii PRIVATE cfii_core)

# A fully static cfii when every library it links is an archive: no dynamic
# linker at start, which maps and relocates libc and libm for each process
# (0.25 to 0.45 ms of a 16 ms run here, docs/solver.md). Static glibc is
# fine for cfii, which uses no NSS, iconv or dlopen. valgrind cannot follow
# malloc in a static program, and LD_PRELOAD does not apply to it, so the
# tests that need those run a dynamically linked twin (tests/CMakeLists.txt).
option(CFII_STATIC_EXE "link the cfii program statically when all its libraries are archives" ON)
set(CFII_EXE_STATIC OFF)
# SUNDIALS::cvode is an interface target over cvode_static or cvode_shared.
get_target_property(CFII_CVODE_LINK SUNDIALS::cvode INTERFACE_LINK_LIBRARIES)
if(CFII_STATIC_EXE AND CFII_STATIC_DEPS AND CFII_MUPARSER_TYPE STREQUAL "STATIC_LIBRARY"
   AND CFII_CVODE_LINK MATCHES "_static" AND NOT CFII_SANITIZE AND NOT CFII_FUZZ)
  set(archives TRUE)
  foreach(l ${CFII_DEPS} ${CFII_KLU_LIBS} ${LAPACK_LIBRARIES})
    if(NOT l MATCHES "\\.a$")
      set(archives FALSE)
    endif()
  endforeach()
  include(CheckCSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static)
  set(CMAKE_REQUIRED_LIBRARIES m Threads::Threads)
  check_c_source_compiles("#include <math.h>\nint main(int c, char **v) { (void)v; return (int)tanh(c); }"
                          CFII_CAN_LINK_STATIC)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  unset(CMAKE_REQUIRED_LIBRARIES)
  if(archives AND CFII_CAN_LINK_STATIC)
    set(CFII_EXE_STATIC ON)
    target_link_options(cfii PRIVATE -static)
  endif()
endif()
message(STATUS "cfii program linked statically: ${CFII_EXE_STATIC}")

include(CTest)
if(BUILD_TESTING)
  if(NOT CHECK_FOUND)
    message(FATAL_ERROR "the tests need Check (Debian: check); or configure with -DBUILD_TESTING=OFF")
  endif()
  add_subdirectory(tests)
endif()
