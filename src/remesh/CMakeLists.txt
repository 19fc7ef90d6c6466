# src/remesh: the remeshing pre-process (imaginary layer).
target_sources(mavr_lib PRIVATE imaginary_layer.cpp)
# the feature complex and the remeshing driver
target_sources(mavr_lib PRIVATE feature_complex.cpp interface_fit.cpp remesher.cpp sliver_removal.cpp)
