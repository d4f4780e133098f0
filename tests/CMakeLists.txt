add_executable(hmps_tests
  main.cpp
  formfinding/test_formfind.cpp
  geometry/test_schema.cpp
  geometry/test_surface.cpp
  geometry/test_voxelize.cpp
  solver/test_beams.cpp
  solver/test_buckling.cpp
  solver/test_case_input.cpp
  solver/test_dynamics.cpp
  solver/test_forces.cpp
  solver/test_mirror.cpp
  solver/test_modes.cpp
  solver/test_multigrid.cpp
  solver/test_neighbors.cpp
  solver/test_newton.cpp
  solver/test_picture.cpp
  solver/test_seed_cases.cpp
  solver/test_stress.cpp
)
target_include_directories(hmps_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hmps_tests PRIVATE HMPS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                              HMPS_CASES_DIR="${PROJECT_SOURCE_DIR}/cases"
                                              HMPS_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
target_link_libraries(hmps_tests PRIVATE hmps::solver hmps::geometry hmps::formfinding Catch2::Catch2)
include(Catch)
catch_discover_tests(hmps_tests)

add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:hmps>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
