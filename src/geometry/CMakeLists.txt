target_sources(mavr_lib PRIVATE predicates.cpp feature_curves.cpp mls.cpp mls_sampling.cpp mls_projection.cpp self_intersections.cpp)
