# The hmps command line: parsing and printing only; the work is in the libraries.
add_executable(hmps main.cpp analyze.cpp buckle.cpp formfind.cpp mesh.cpp picture.cpp voxelize.cpp)
target_include_directories(hmps PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hmps PRIVATE hmps::studies hmps::bench hmps::formfinding hmps::distributed
                                   hmps::geometry hmps::analysis CLI11::CLI11)
target_compile_definitions(hmps PRIVATE HMPS_VERSION="${PROJECT_VERSION}")
install(TARGETS hmps RUNTIME DESTINATION bin)
