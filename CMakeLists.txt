cmake_minimum_required(VERSION 3.18)
project(zener LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(GSL REQUIRED)
find_package(Threads REQUIRED)

# The C core, the one source list: eq. 18 and the stepper table, one point's
# integration, the threaded sweep, the period map, shooting, harmonic balance and
# its fold curves, the continuation driver, and our own step types.  The Python
# binding, the C tests, the fuzz harness and bench's C programs all link zener_core.
set(ZENER_SOURCES csrc/model.c csrc/integrate.c csrc/sweep.c csrc/flow.c csrc/shoot.c
    csrc/multishoot.c csrc/hb.c csrc/fold.c csrc/continue.c csrc/kernel.c csrc/rosenbrock.c
    csrc/ensemble.c)
# The core's identity (zener_version): a hash of ZENER_SOURCES and every header of csrc/,
# made again at build time whenever one of them changes (a grid store records it).
file(GLOB ZENER_HEADERS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS csrc/*.h)
set(ZENER_HASHED ${ZENER_SOURCES} ${ZENER_HEADERS})
string(REPLACE ";" "|" ZENER_HASHED_ARG "${ZENER_HASHED}")
set(ZENER_VERSION_H ${CMAKE_CURRENT_BINARY_DIR}/generated/zener_core_hash.h)
add_custom_command(
  OUTPUT ${ZENER_VERSION_H}
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DFILES=${ZENER_HASHED_ARG}
          -DOUT=${ZENER_VERSION_H} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/core_hash.cmake
  DEPENDS ${ZENER_HASHED} tools/core_hash.cmake
  COMMENT "Hashing the C core's sources (zener_version)"
  VERBATIM)
add_library(zener_core STATIC ${ZENER_SOURCES} ${ZENER_VERSION_H})
set_target_properties(zener_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(zener_core PUBLIC csrc)
target_include_directories(zener_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(zener_core PRIVATE _GNU_SOURCE)  # M_PI from math.h
target_compile_options(zener_core PRIVATE -Wall -Wextra)
target_link_libraries(zener_core PUBLIC GSL::gsl Threads::Threads m)

# The Python binding: cffi API mode, C source generated from the public header.
if(SKBUILD)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  set(CORE_C ${CMAKE_CURRENT_BINARY_DIR}/_core.c)
  add_custom_command(
    OUTPUT ${CORE_C}
    COMMAND Python::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_cffi.py
            ${CMAKE_CURRENT_SOURCE_DIR}/csrc/zener.h ${CORE_C}
    DEPENDS tools/gen_cffi.py csrc/zener.h
    COMMENT "Generating the cffi extension source from csrc/zener.h")
  python_add_library(_core MODULE WITH_SOABI ${CORE_C})
  target_link_libraries(_core PRIVATE zener_core)
  install(TARGETS _core DESTINATION zener)
  # The wheel bundles GSL (`make wheel`, auditwheel): a notice of its version, license and
  # sources, beside LICENSE in the wheel's .dist-info/licenses/.
  configure_file(tools/gsl_notice.txt.in ${CMAKE_CURRENT_BINARY_DIR}/GSL-NOTICE.txt @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/GSL-NOTICE.txt
          DESTINATION ${SKBUILD_METADATA_DIR}/licenses)
endif()

# C tests (ctest), one executable and one ctest test per family of csrc/tests/, and
# the fuzz harness over zener.h, which runs for a time budget (`make fuzz`, under
# ASan + UBSan) rather than as a ctest test.
include(CTest)
if(BUILD_TESTING)
  foreach(family model steppers kernel rosenbrock integrate sweep shoot hb continue ensemble)
    add_executable(test_${family} csrc/tests/test_${family}.c)
    target_link_libraries(test_${family} PRIVATE zener_core)
    target_compile_options(test_${family} PRIVATE -Wall -Wextra)
    add_test(NAME ${family} COMMAND test_${family})
    # a regression of the bounded-work tests hangs rather than fails: cut it short
    set_tests_properties(${family} PROPERTIES TIMEOUT 300)
  endforeach()
  add_executable(fuzz_zener csrc/tests/fuzz_harness.c csrc/tests/fuzz_draw.c csrc/tests/fuzz_checks.c
                 csrc/tests/fuzz_integrate.c csrc/tests/fuzz_sweep.c csrc/tests/fuzz_shoot.c
                 csrc/tests/fuzz_continue.c csrc/tests/fuzz_hb.c csrc/tests/fuzz_ensemble.c)
  target_link_libraries(fuzz_zener PRIVATE zener_core)
  target_compile_options(fuzz_zener PRIVATE -Wall -Wextra)
endif()

# bench/'s C programs (bench/bench_sweep.py builds the yardstick with
# -DZENER_BENCH=ON; the test builds compile them too, so that they keep building).
option(ZENER_BENCH "build bench/yardstick.c and bench/profile_point.c" OFF)
if(ZENER_BENCH OR BUILD_TESTING)
  foreach(program yardstick profile_point)
    add_executable(${program} bench/${program}.c)
    target_link_libraries(${program} PRIVATE zener_core)
    target_compile_options(${program} PRIVATE -Wall -Wextra)
  endforeach()
endif()
