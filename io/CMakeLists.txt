# hmps::io: the file formats (analysis case, design domain, JSON reading) and the writers (VTU,
# PVD, SVG, PNG, shaded surface pictures, atomic writes).
add_library(hmps_io STATIC
  benchmark_domains.cpp
  case_format.cpp
  domain_format.cpp
  json.cpp
  mesh_formats.cpp
  output.cpp
  picture.cpp
  render.cpp
)
add_library(hmps::io ALIAS hmps_io)
target_include_directories(hmps_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
find_package(ZLIB REQUIRED)  # PNG compression
target_link_libraries(hmps_io PUBLIC hmps::solver nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
