# Helpers that give every engine module the same shape: one static library
# `semap_<name>` with the alias `semap::<name>`, headers included as
# "<name>/file.h" from engine/, and one test executable for its *_test.cc files.

set(SEMAP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positives inside nlohmann::json and Eigen.
  list(APPEND SEMAP_WARNINGS -Wno-maybe-uninitialized)
else()
  # SEMAP_CHECK's one-pass loop (core/error.h) leaves its loop variable unmodified on purpose.
  list(APPEND SEMAP_WARNINGS -Wno-for-loop-analysis)
endif()

# semap_module(NAME SOURCES a.cc ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...] [TEST_DEPS ...])
function(semap_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;TEST_DEPS" ${ARGN})
  set(lib semap_${name})
  add_library(${lib} STATIC ${ARG_SOURCES})
  add_library(semap::${name} ALIAS ${lib})
  target_include_directories(${lib} PUBLIC ${PROJECT_SOURCE_DIR}/engine)
  target_link_libraries(${lib} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${lib} PRIVATE ${SEMAP_WARNINGS})
  set_property(GLOBAL APPEND PROPERTY SEMAP_MODULES ${lib})

  if(SEMAP_BUILD_TESTS)
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
    if(tests)
      semap_test_executable(semap_${name}_tests SOURCES ${tests} DEPS ${lib} ${ARG_TEST_DEPS})
    endif()
  endif()
endfunction()

# semap_test_executable(NAME SOURCES ... DEPS ... [LABELS ...] [ONE_PROCESS])
# Each test case becomes one ctest test (one process each), unless ONE_PROCESS: then the whole
# executable is one ctest test, for suites whose shared fixture is expensive to set up.
function(semap_test_executable name)
  cmake_parse_arguments(ARG "ONE_PROCESS" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} semap_testing GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SEMAP_WARNINGS})
  set(properties TIMEOUT 600)
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name} PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      DISCOVERY_MODE PRE_TEST
      PROPERTIES ${properties})
  endif()
endfunction()
