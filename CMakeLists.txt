cmake_minimum_required(VERSION 3.25)
project(mavr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(MAVR_BUILD_TESTS "Build the test suite" ON)
option(MAVR_BUILD_BENCH "Build the benchmarks and the CGAL baseline" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(fmt REQUIRED)
find_package(CGAL REQUIRED)   # exact predicates (Epick filtered orientation)

add_library(mavr_lib)
target_include_directories(mavr_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mavr_lib PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
                               PRIVATE ZLIB::ZLIB CGAL::CGAL)
target_compile_options(mavr_lib PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(mavr_lib PROPERTIES OUTPUT_NAME mavr)

# TetGen (Debian libtet1.5-dev, built with TETLIBRARY): the imaginary layer.
find_library(TETGEN_LIBRARY tet REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)

add_subdirectory(src/core)
add_subdirectory(src/geometry)
add_subdirectory(src/io)
add_subdirectory(src/image)
add_subdirectory(src/report)
add_subdirectory(src/ops)
add_subdirectory(src/remesh)
add_subdirectory(src/features)
add_subdirectory(src/sizing)
add_subdirectory(src/cleanup)

target_include_directories(mavr_lib PRIVATE ${TETGEN_INCLUDE_DIR})
target_link_libraries(mavr_lib PRIVATE ${TETGEN_LIBRARY})

add_executable(mavr src/cli/main.cpp src/cli/input.cpp src/cli/cleanup_options.cpp)
target_link_libraries(mavr PRIVATE mavr_lib CLI11::CLI11)
target_include_directories(mavr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(mavr PRIVATE -Wall -Wextra -Wpedantic)

if(MAVR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAVR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
