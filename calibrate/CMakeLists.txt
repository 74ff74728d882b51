# calibrate: fits of ligament, muscle and controller parameters with Ceres and NLopt.
add_library(genu_calibrate
  calibration.cc
  evaluation_journal.cc
  objective.cc
  solvers.cc
  spec.cc
)
target_link_libraries(genu_calibrate PUBLIC genu_results genu_infra Ceres::ceres NLopt::nlopt)
