# hmps::distributed: the particles split over MPI ranks. partition.cpp (the slabs and their
# local models) is plain C++ and always built; with HMPS_MPI the static Newton solve on PETSc
# (petsc_newton.cpp, the only translation unit with PETSc's headers) joins it; without it
# world_serial.cpp is the world of one rank (world.hpp).
add_library(hmps_distributed STATIC partition.cpp)
add_library(hmps::distributed ALIAS hmps_distributed)
target_include_directories(hmps_distributed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hmps_distributed PUBLIC hmps::solver)
if(HMPS_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_package(PkgConfig REQUIRED)
  # Debian's libpetsc-real-dev (PETSc 3.18) installs PETSc.pc
  pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
  target_sources(hmps_distributed PRIVATE petsc_newton.cpp)
  target_link_libraries(hmps_distributed PUBLIC PkgConfig::PETSC MPI::MPI_CXX)
  target_compile_definitions(hmps_distributed PUBLIC HMPS_MPI=1)
else()
  target_sources(hmps_distributed PRIVATE world_serial.cpp)
endif()
