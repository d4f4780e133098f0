# hmps::bench: the benchmarks behind `hmps bench`.
add_library(hmps_bench STATIC
  child.cpp
  formfind_bench.cpp
  kernel_bench.cpp
  memory_bench.cpp
  multigrid_bench.cpp
  quality_bench.cpp
  rows.cpp
  speed_bench.cpp
  static_bench.cpp
  voxel_bench.cpp
)
add_library(hmps::bench ALIAS hmps_bench)
target_include_directories(hmps_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hmps_bench PUBLIC hmps::analysis hmps::formfinding hmps::geometry hmps::studies)
target_compile_definitions(hmps_bench PRIVATE HMPS_CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
