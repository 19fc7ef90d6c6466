find_package(GTest REQUIRED)
include(GoogleTest)

# The shared data and tools: wherever the MAVR_SHARED_DIR environment
# variable points, else the folder next to the checkout, else the project's
# machines' /work/shared (a clone in a temporary folder). Tests that need them
# skip, with a reason, when they are missing.
if(DEFINED ENV{MAVR_SHARED_DIR})
  set(_mavr_shared_default "$ENV{MAVR_SHARED_DIR}")
elseif(EXISTS "${CMAKE_SOURCE_DIR}/../shared/data" OR NOT EXISTS "/work/shared/data")
  set(_mavr_shared_default "${CMAKE_SOURCE_DIR}/../shared")
else()
  set(_mavr_shared_default "/work/shared")
endif()
set(MAVR_SHARED_DIR "${_mavr_shared_default}" CACHE PATH "the project's shared/ folder (data, tools)")
if(EXISTS "${MAVR_SHARED_DIR}/data/MANIFEST" OR EXISTS "${MAVR_SHARED_DIR}/data")
  message(STATUS "mavr tests: shared data in ${MAVR_SHARED_DIR}")
else()
  message(WARNING "mavr tests: no shared data in ${MAVR_SHARED_DIR}: the tests on real inputs will be skipped "
                  "(set MAVR_SHARED_DIR to the shared/ folder)")
endif()
set(MAVR_FIXTURES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
set(MAVR_TESTS_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# mavr_add_test(NAME src...): one GoogleTest executable per area.
function(mavr_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mavr_lib GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${MAVR_TESTS_DIR})
  target_compile_definitions(${name} PRIVATE
    MAVR_SHARED_DIR="${MAVR_SHARED_DIR}" MAVR_FIXTURES_DIR="${MAVR_FIXTURES_DIR}"
    MAVR_BINARY="$<TARGET_FILE:mavr>")
  add_dependencies(${name} mavr)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)
