# src/sizing: sizing fields (distance field, user fields, gradation) and their inputs.
target_sources(mavr_lib PRIVATE sizing_field.cpp sizing_inputs.cpp)
