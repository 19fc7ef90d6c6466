# src/features: boundary creases (angle, VSA), imaginary-tet labelling, user
# feature polylines (issue 5).
target_sources(mavr_lib PRIVATE boundary.cpp angle_features.cpp vsa.cpp imaginary_labels.cpp prepare.cpp embed_curves.cpp feature_io.cpp)
