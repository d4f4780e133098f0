add_library(hmps_solver STATIC
  analysis.cpp
  analysis_case.cpp
  buckling.cpp
  json_reader.cpp
  multigrid.cpp
  newton.cpp
  kernels.cpp
  lanczos.cpp
  lattice.cpp
  model.cpp
  modes.cpp
  neighbors.cpp
  output.cpp
  picture.cpp
  stability.cpp
  static_solve.cpp
)
add_library(hmps::solver ALIAS hmps_solver)
target_include_directories(hmps_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_solver PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
