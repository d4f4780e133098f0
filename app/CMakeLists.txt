add_executable(hmps main.cpp analyze.cpp beams.cpp buckle.cpp buckling_study.cpp elastica.cpp formfind.cpp mesh.cpp modes_study.cpp picture.cpp sensitivity_study.cpp stabilisation_study.cpp verify.cpp voxelize.cpp)
target_include_directories(hmps PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hmps PRIVATE HMPS_CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
target_link_libraries(hmps PRIVATE hmps::solver hmps::geometry hmps::formfinding hmps_bench CLI11::CLI11)
