# src/remesh: the remeshing pre-process (imaginary layer).
target_sources(mavr_lib PRIVATE imaginary_layer.cpp tetgen_launch.cpp tetgen_process.cpp)
# mavr-tetgen: the process TetGen runs in (tetgen_process.hpp); the library
# finds it next to the running program, else here in the build.
add_executable(mavr-tetgen tetgen_worker.cpp tetgen_process.cpp)
target_include_directories(mavr-tetgen PRIVATE ${PROJECT_SOURCE_DIR}/src ${TETGEN_INCLUDE_DIR})
target_include_directories(mavr-tetgen PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(mavr-tetgen PRIVATE ${TETGEN_LIBRARY} Eigen3::Eigen)
target_compile_options(mavr-tetgen PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(mavr-tetgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(mavr_lib PRIVATE MAVR_TETGEN_WORKER="$<TARGET_FILE:mavr-tetgen>")
add_dependencies(mavr_lib mavr-tetgen)
# the feature complex, the models (curves, MLS; a session's reference) and the remeshing driver
target_sources(mavr_lib PRIVATE feature_complex.cpp interface_fit.cpp low_quality.cpp models.cpp remesher.cpp sliver_removal.cpp)
