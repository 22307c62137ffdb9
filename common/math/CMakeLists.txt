# pam_math: the control law, the plant model and the metrics. Eigen only: no DDS, no logging, no I/O.
add_library(pam_math
  adaptive_ilc_law.cpp
  fuzzy_system.cpp
  law_factory.cpp
  metrics.cpp
  pam_plant.cpp
  pd_ilc_law.cpp
  profile_layout.cpp
  reference.cpp
  velocity_estimator.cpp)
add_library(pam::math ALIAS pam_math)
target_include_directories(pam_math PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(pam_math PUBLIC Eigen3::Eigen PRIVATE pam_warnings)
