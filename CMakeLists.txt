cmake_minimum_required(VERSION 3.18)
project(zener LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(GSL REQUIRED)
find_package(Threads REQUIRED)

# The C core: eq. 18, the window analysis, the threaded sweep, the period map,
# shooting, harmonic balance and its fold curves, the continuation driver and the DOP853
# step type.
add_library(zener_core STATIC csrc/model.c csrc/integrate.c csrc/sweep.c csrc/flow.c csrc/shoot.c csrc/hb.c
            csrc/continue.c csrc/dop853.c csrc/fold.c)
set_target_properties(zener_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(zener_core PUBLIC csrc)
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
endif()

# C tests of the public surface (ctest), and the fuzz harness over it, which runs for
# a time budget (`make fuzz`, under ASan + UBSan) rather than as a ctest test.
include(CTest)
if(BUILD_TESTING)
  add_executable(test_zener csrc/test_zener.c)
  target_link_libraries(test_zener PRIVATE zener_core)
  add_test(NAME test_zener COMMAND test_zener)
  # a regression of the bounded-work tests hangs rather than fails: cut it short
  set_tests_properties(test_zener PROPERTIES TIMEOUT 300)
  add_executable(fuzz_zener csrc/fuzz_zener.c)
  target_link_libraries(fuzz_zener PRIVATE zener_core)
  target_compile_options(fuzz_zener PRIVATE -Wall -Wextra)
endif()
