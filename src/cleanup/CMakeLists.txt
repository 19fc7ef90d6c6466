# src/cleanup: opt-in clean-up before remeshing (small components, voxel diagonal contacts).
target_sources(mavr_lib PRIVATE mesh_cleanup.cpp image_cleanup.cpp cleanup_report.cpp)
