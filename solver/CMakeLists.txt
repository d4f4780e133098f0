# hmps::solver: the numerics (Model, State, kernels, static and dynamic solves, multigrid,
# buckling, modes). No JSON and no files: those are io/.
add_library(hmps_solver STATIC
  block_jacobi.cpp
  buckling.cpp
  cg.cpp
  dynamics.cpp
  fields.cpp
  forces.cpp
  lanczos.cpp
  lattice.cpp
  model.cpp
  modes.cpp
  multigrid.cpp
  neighbors.cpp
  newton.cpp
  quadratic.cpp
  stress.cpp
  tangent.cpp
  time_step.cpp
)
add_library(hmps::solver ALIAS hmps_solver)
target_include_directories(hmps_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_solver PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
