list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(CGAL REQUIRED)

add_library(hmps_geometry STATIC
  mesh_check.cpp
  stl.cpp
  surface_export.cpp
  surface_extract.cpp
  voxel_topology.cpp
  voxelize.cpp
)
add_library(hmps::geometry ALIAS hmps_geometry)
target_include_directories(hmps_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_geometry PUBLIC hmps::io PRIVATE OpenVDB::openvdb CGAL::CGAL)
