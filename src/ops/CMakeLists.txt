target_sources(mavr_lib PRIVATE cavity.cpp insert_point.cpp split.cpp collapse.cpp flip.cpp boundary_flip.cpp smooth.cpp)
