# hmps::analysis: one analysis run from a case (`hmps analyze`): its model, time step, static
# solve, history and ParaView output.
add_library(hmps_analysis STATIC
  analysis.cpp
  case_model.cpp
)
add_library(hmps::analysis ALIAS hmps_analysis)
target_include_directories(hmps_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_analysis PUBLIC hmps::io hmps::solver)
