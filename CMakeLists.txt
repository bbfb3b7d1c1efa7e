cmake_minimum_required(VERSION 3.18)
project(cfii VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 -g")
# An installed cfii finds the shared libraries it was linked with (a cluster
# module's SUNDIALS, say) without LD_LIBRARY_PATH.
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

# cfii_pick_dir(PKG CONFIG SUB): where find_package looks for PKG. A PKG_DIR
# given on the command line is kept, and must hold PKG's CMake package file
# CONFIG (installed in PREFIX/lib/cmake/SUB): CMake would otherwise look
# elsewhere, silently. One that this file chose at an earlier configure is
# chosen again, so that a .deps/ built or removed since is seen: the build
# of scripts/build-deps.sh in .deps/SUB/lib/cmake/SUB when it is there, else
# CMake's own search (PKG_ROOT, which cluster modules and spack set, then
# the system). cfii_picked_dir(PKG) after find_package records the choice.
macro(cfii_pick_dir pkg config sub)
  if(DEFINED CFII_${pkg}_AUTO AND "${${pkg}_DIR}" STREQUAL "${CFII_${pkg}_AUTO}")
    unset(${pkg}_DIR CACHE)
    unset(${pkg}_DIR)
  endif()
  set(cfii_d "${${pkg}_DIR}")
  set(cfii_${pkg}_given "${cfii_d}")
  if(cfii_d AND NOT EXISTS "${cfii_d}/${config}")
    set(cfii_hint "")
    foreach(cfii_s lib/cmake/${sub} lib64/cmake/${sub} lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/${sub})
      if(EXISTS "${cfii_d}/${cfii_s}/${config}")
        set(cfii_hint " (did you mean -D${pkg}_DIR=${cfii_d}/${cfii_s}?)")
      endif()
    endforeach()
    message(FATAL_ERROR "cfii: -D${pkg}_DIR=${cfii_d}: there is no ${config} in that folder${cfii_hint}; "
                        "it is the folder of the package's CMake files, PREFIX/lib/cmake/${sub}")
  endif()
  if(NOT cfii_d AND EXISTS "${PROJECT_SOURCE_DIR}/.deps/${sub}/lib/cmake/${sub}/${config}")
    set(${pkg}_DIR "${PROJECT_SOURCE_DIR}/.deps/${sub}/lib/cmake/${sub}")
  endif()
endmacro()
macro(cfii_picked_dir pkg)
  if(cfii_${pkg}_given)
    set(CFII_${pkg}_AUTO "" CACHE INTERNAL "")
  else()
    set(CFII_${pkg}_AUTO "${${pkg}_DIR}" CACHE INTERNAL "")
  endif()
endmacro()

cfii_pick_dir(SUNDIALS SUNDIALSConfig.cmake sundials)
find_package(SUNDIALS CONFIG COMPONENTS cvode nvecserial sunlinsoldense sunmatrixdense)
if(NOT SUNDIALS_FOUND)
  message(FATAL_ERROR "cfii: no SUNDIALS (CVODE) found. Build one into .deps/ with "
          "scripts/build-deps.sh, install Debian's libsundials-dev, or point CMake at an existing "
          "one: -DSUNDIALS_DIR=PREFIX/lib/cmake/sundials (a cluster module, spack: "
          "-DSUNDIALS_DIR=$(spack location -i sundials)/lib/cmake/sundials).")
endif()
# 6.2 added CVodeSetDeltaGammaMaxLSetup, which cfii sets.
if(SUNDIALS_VERSION VERSION_LESS 6.2 OR NOT SUNDIALS_VERSION VERSION_LESS 8)
  message(FATAL_ERROR "cfii: SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}: cfii builds with "
          "SUNDIALS 6 (6.2 or later) or 7 (point -DSUNDIALS_DIR at one, or run scripts/build-deps.sh)")
endif()
message(STATUS "SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
cfii_picked_dir(SUNDIALS)
# muparser: likewise, the static build of scripts/build-deps.sh first.
cfii_pick_dir(muparser muparserConfig.cmake muparser)
find_package(muparser CONFIG)
if(NOT muparser_FOUND)
  message(FATAL_ERROR "cfii: no muparser found. Build it into .deps/ with scripts/build-deps.sh, "
          "install Debian's libmuparser-dev, or point CMake at one: -Dmuparser_DIR=PREFIX/lib/cmake/muparser")
endif()
cfii_picked_dir(muparser)
get_target_property(CFII_MUPARSER_TYPE muparser::muparser TYPE)
message(STATUS "muparser from ${muparser_DIR} (${CFII_MUPARSER_TYPE})")
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)

# Static archives where they are known to link. Each shared library costs
# start-up time in the dynamic linker, and start-up is a large part of a
# 20 ms run (OpenBLAS alone adds about 2 ms); the archives cost nothing until
# used. Each group of archives is taken only when a program links with it
# (an archive does not say what it needs: Debian 13's SuiteSparse archives
# need OpenMP, for one); otherwise the shared libraries.
option(CFII_STATIC_DEPS "link libyaml, nettle, KLU and LAPACK from their static archives when they link" ON)
include(CheckCSourceCompiles)
# cfii_links(VAR SYMBOLS LIBS...): whether a C program that calls each of
# SYMBOLS links with LIBS (cached in VAR).
function(cfii_links var symbols)
  set(decl "")
  set(body "")
  foreach(f ${symbols})
    string(APPEND decl "char ${f}(void);\n")
    string(APPEND body "  r += ${f}();\n")
  endforeach()
  set(CMAKE_REQUIRED_LIBRARIES ${ARGN})
  set(CMAKE_REQUIRED_QUIET ON)
  check_c_source_compiles("${decl}int main(void)\n{\n  int r = 0;\n${body}  return r;\n}\n" ${var})
endfunction()

# libyaml and nettle: their pkg-config modules, or the archives.
set(CFII_DEPS PkgConfig::YAML PkgConfig::NETTLE)
if(CFII_STATIC_DEPS)
  find_library(CFII_YAML_A NAMES libyaml.a HINTS ${YAML_LIBRARY_DIRS})
  find_library(CFII_NETTLE_A NAMES libnettle.a HINTS ${NETTLE_LIBRARY_DIRS})
  if(CFII_YAML_A AND CFII_NETTLE_A)
    cfii_links(CFII_YAML_NETTLE_STATIC "yaml_parser_initialize;nettle_sha256_init"
               ${CFII_YAML_A} ${CFII_NETTLE_A})
    if(CFII_YAML_NETTLE_STATIC)
      set(CFII_DEPS ${CFII_YAML_A} ${CFII_NETTLE_A})
      include_directories(${YAML_INCLUDE_DIRS} ${NETTLE_INCLUDE_DIRS})
    endif()
  endif()
endif()

# KLU (SuiteSparse's sparse LU) on SUNDIALS' compressed-column matrix.
# SuiteSparse 7 and later (Debian 13, spack, conda-forge) ship CMake
# packages whose targets carry their own dependencies; SuiteSparse 5
# (Debian 12) ships neither those nor pkg-config files, so its five
# libraries are found by name.
set(CFII_KLU "")
if(TARGET SUNDIALS::sunmatrixsparse)
  find_package(KLU CONFIG QUIET)
  if(KLU_FOUND AND TARGET SuiteSparse::KLU)
    set(klu_shared SuiteSparse::KLU)
    set(klu_static "")
    if(TARGET SuiteSparse::KLU_static)
      set(klu_static SuiteSparse::KLU_static)
    endif()
    set(klu_from "SuiteSparse's CMake package (KLU ${KLU_VERSION})")
  else()
    find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
    set(klu_shared "")
    set(klu_static "")
    foreach(l klu amd colamd btf suitesparseconfig)
      find_library(CFII_${l}_SO NAMES ${l})
      find_library(CFII_${l}_A NAMES lib${l}.a)
      list(APPEND klu_shared ${CFII_${l}_SO})
      list(APPEND klu_static ${CFII_${l}_A})
    endforeach()
    if(NOT KLU_INCLUDE_DIR OR klu_shared MATCHES "NOTFOUND")
      set(klu_shared "")
    endif()
    if(NOT KLU_INCLUDE_DIR OR klu_static MATCHES "NOTFOUND")
      set(klu_static "")
    endif()
    set(klu_from "${KLU_INCLUDE_DIR}")
  endif()
  if(CFII_STATIC_DEPS AND klu_static)
    cfii_links(CFII_KLU_STATIC_LINKS "klu_l_defaults;klu_l_analyze" ${klu_static} m)
    if(CFII_KLU_STATIC_LINKS)
      set(CFII_KLU ${klu_static})
    endif()
  endif()
  if(NOT CFII_KLU AND klu_shared)
    cfii_links(CFII_KLU_SHARED_LINKS "klu_l_defaults;klu_l_analyze" ${klu_shared} m)
    if(CFII_KLU_SHARED_LINKS)
      set(CFII_KLU ${klu_shared})
    endif()
  endif()
endif()
if(CFII_KLU)
  message(STATUS "KLU from ${klu_from}: ${CFII_KLU}")
else()
  message(WARNING "no KLU that links (Debian: libsuitesparse-dev; elsewhere -DKLU_DIR= or "
                  "CMAKE_PREFIX_PATH at SuiteSparse): only dense linear solvers")
endif()

# LAPACK: the reference LAPACK and BLAS (Debian's liblapack-dev and
# libblas-dev), not OpenBLAS, whose thread pool starts with the process:
# cfii's LAPACK matrices are a few rows, used at load time. Their archives
# with gfortran's runtime from gcc's own archives when that links, else
# whatever FindLAPACK finds (-DBLA_VENDOR= chooses).
if(CFII_STATIC_DEPS)
  set(ref /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libgfortran.a
                  OUTPUT_VARIABLE gf_a OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libquadmath.a
                  OUTPUT_VARIABLE qm_a OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(EXISTS ${ref}/lapack/liblapack.a AND EXISTS ${ref}/blas/libblas.a AND IS_ABSOLUTE "${gf_a}"
     AND IS_ABSOLUTE "${qm_a}")
    set(lapack_a ${ref}/lapack/liblapack.a ${ref}/blas/libblas.a ${gf_a} ${qm_a} m)
    cfii_links(CFII_LAPACK_STATIC "dgetrf_;dgetrs_" ${lapack_a})
    if(CFII_LAPACK_STATIC)
      set(LAPACK_FOUND TRUE)
      set(LAPACK_LIBRARIES ${lapack_a})
      message(STATUS "LAPACK: the reference, static")
    endif()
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
  src/error.c src/ofile.c src/expr.c src/linalg.c src/controller.c src/sparsity.c src/closedloop.c
  src/scenario.c src/scn_yaml.c src/scn_sections.c src/scn_gains.c src/scn_set.c
  src/integrator.c src/integ_nls.c src/integ_direct.c src/integ_dense.c src/integ_klu.c
  src/output.c src/run.c src/sweep.c src/sched.c src/batch.c src/cli.c
  src/numfmt.cc)
target_include_directories(cfii_core PUBLIC include)
if(CFII_KLU AND KLU_INCLUDE_DIR)
  target_include_directories(cfii_core PRIVATE ${KLU_INCLUDE_DIR})
endif()
target_compile_options(cfii_core PRIVATE -Wall -Wextra -Werror)
set_source_files_properties(src/numfmt.cc PROPERTIES COMPILE_OPTIONS "-std=c++17")
if(CFII_KLU)
  set(CFII_KLU_SUNDIALS SUNDIALS::sunmatrixsparse)
  target_compile_definitions(cfii_core PRIVATE CFII_HAVE_KLU)
endif()
target_compile_definitions(cfii_core PRIVATE CFII_VERSION="${PROJECT_VERSION}")
target_link_libraries(cfii_core
  PUBLIC SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsoldense SUNDIALS::sunmatrixdense
         ${CFII_KLU_SUNDIALS} ${CFII_KLU} muparser::muparser Threads::Threads ${CFII_DEPS} ${LAPACK_LIBRARIES} m)

# libFuzzer targets (dev/fuzz.sh configures this with clang).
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
  # Every library an archive (imported targets by their type), and a
  # program that calls into each of them links with -static.
  set(archives TRUE)
  foreach(l ${CFII_DEPS} ${CFII_KLU} ${LAPACK_LIBRARIES})
    if(TARGET ${l})
      get_target_property(type ${l} TYPE)
      if(NOT type STREQUAL "STATIC_LIBRARY")
        set(archives FALSE)
      endif()
    elseif(NOT l MATCHES "\\.a$" AND NOT l STREQUAL "m")
      set(archives FALSE)
    endif()
  endforeach()
  if(archives)
    set(syms "yaml_parser_initialize;nettle_sha256_init;dgetrf_;CVodeCreate;mupCreate")
    if(CFII_KLU)
      list(APPEND syms klu_l_defaults)
    endif()
    set(CMAKE_REQUIRED_LINK_OPTIONS -static)
    cfii_links(CFII_STATIC_PROGRAM_LINKS "${syms}" SUNDIALS::cvode ${CFII_KLU} muparser::muparser
               Threads::Threads ${CFII_DEPS} ${LAPACK_LIBRARIES} stdc++ m)
    unset(CMAKE_REQUIRED_LINK_OPTIONS)
    if(CFII_STATIC_PROGRAM_LINKS)
      set(CFII_EXE_STATIC ON)
      target_link_options(cfii PRIVATE -static)
    endif()
  endif()
endif()
message(STATUS "cfii program linked statically: ${CFII_EXE_STATIC}")

# Installed like a native tool: cmake --install build --prefix PREFIX puts
# the program in PREFIX/bin, its man page in PREFIX/share/man/man1, the
# paper's scenarios in PREFIX/share/cfii/scenarios, the user scripts in
# PREFIX/share/cfii/scripts, the batch systems' templates in
# share/cfii/slurm, pbs, gridengine, lsf and htcondor, and wrappers that run
# them from any folder in PREFIX/bin (cfii-plot, cfii-plot-sweep,
# cfii-check-bounds, cfii-slurm-submit, cfii-pbs-submit, cfii-sge-submit,
# cfii-lsf-submit, cfii-condor-submit). The wrappers find the data folder
# relative to themselves, so the tree can be moved.
include(GNUInstallDirs)
install(TARGETS cfii RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES docs/cfii.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES scenarios/example1.yaml scenarios/example1_nussbaum.yaml scenarios/example2_usv.yaml
              scenarios/chain3.yaml scenarios/tutorial_pendulums.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/scenarios)
install(PROGRAMS scripts/plot.py scripts/plot-sweep.py scripts/check_bounds.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/scripts)
install(FILES scripts/cfiiplot.py scripts/cfiicsv.py scripts/requirements.txt
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/scripts)
# The plot scripts ask the installed cfii (cfii check --json) for a
# scenario's limits and bounds: cfii-bindir holds the way from their folder
# to PREFIX/bin, as the wrappers hold theirs to the data.
file(RELATIVE_PATH SCRIPTS_TO_BIN ${CMAKE_INSTALL_FULL_DATADIR}/cfii/scripts ${CMAKE_INSTALL_FULL_BINDIR})
file(WRITE ${PROJECT_BINARY_DIR}/wrappers/cfii-bindir "${SCRIPTS_TO_BIN}\n")
install(FILES ${PROJECT_BINARY_DIR}/wrappers/cfii-bindir DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/scripts)
install(FILES scripts/submit-args.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii)
install(PROGRAMS scripts/slurm/submit.sh scripts/slurm/sweep.sbatch scripts/slurm/merge.sbatch
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/slurm)
install(PROGRAMS scripts/pbs/submit.sh scripts/pbs/sweep.pbs scripts/pbs/merge.pbs
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/pbs)
install(PROGRAMS scripts/gridengine/submit.sh scripts/gridengine/sweep.sge scripts/gridengine/merge.sge
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/gridengine)
install(PROGRAMS scripts/lsf/submit.sh scripts/lsf/sweep.lsf scripts/lsf/merge.lsf
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/lsf)
install(PROGRAMS scripts/htcondor/submit.sh scripts/htcondor/sweep.sh scripts/htcondor/merge.sh
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/htcondor)
install(FILES scripts/htcondor/sweep.sub DESTINATION ${CMAKE_INSTALL_DATADIR}/cfii/htcondor)
file(RELATIVE_PATH WRAPPER_REL ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR})
foreach(w "cfii-plot|scripts/plot.py|\"\${CFII_PYTHON:-python3}\""
          "cfii-plot-sweep|scripts/plot-sweep.py|\"\${CFII_PYTHON:-python3}\""
          "cfii-check-bounds|scripts/check_bounds.py|\"\${CFII_PYTHON:-python3}\""
          "cfii-slurm-submit|slurm/submit.sh|bash" "cfii-pbs-submit|pbs/submit.sh|bash"
          "cfii-sge-submit|gridengine/submit.sh|bash" "cfii-lsf-submit|lsf/submit.sh|bash"
          "cfii-condor-submit|htcondor/submit.sh|bash")
  string(REPLACE "|" ";" w "${w}")
  list(GET w 0 WRAPPER_NAME)
  list(GET w 1 WRAPPER_WHAT)
  list(GET w 2 WRAPPER_INTERP)
  configure_file(cmake/wrapper.sh.in wrappers/${WRAPPER_NAME} @ONLY)
  install(PROGRAMS ${PROJECT_BINARY_DIR}/wrappers/${WRAPPER_NAME} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

include(CTest)
if(BUILD_TESTING)
  if(NOT CHECK_FOUND)
    message(FATAL_ERROR "the tests need Check (Debian: check); or configure with -DBUILD_TESTING=OFF")
  endif()
  add_subdirectory(tests)
endif()
