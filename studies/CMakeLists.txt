# hmps::studies: the verification studies behind `hmps verify`.
add_library(hmps_studies STATIC
  beams.cpp
  buckling_study.cpp
  elastica.cpp
  fe_reference.cpp
  modes_study.cpp
  sensitivity_study.cpp
  stabilisation_study.cpp
  stated_suite.cpp
  thin_members.cpp
  verify.cpp
)
add_library(hmps::studies ALIAS hmps_studies)
target_include_directories(hmps_studies PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(hmps_studies PUBLIC HMPS_CASES_DIR="${PROJECT_SOURCE_DIR}/cases")
target_link_libraries(hmps_studies PUBLIC hmps::analysis hmps::formfinding hmps::geometry)
