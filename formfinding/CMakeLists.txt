add_library(hmps_formfinding STATIC
  checkpoint.cpp
  filter.cpp
  formfind.cpp
  inner.cpp
  report.cpp
  settings.cpp
  sites.cpp
  steps.cpp
  update.cpp
)
add_library(hmps::formfinding ALIAS hmps_formfinding)
target_include_directories(hmps_formfinding PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_formfinding PUBLIC hmps::analysis hmps::geometry hmps::io hmps::solver)
