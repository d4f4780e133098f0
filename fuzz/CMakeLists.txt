# hmps fuzz targets: one per reader (analysis case, design domain, STL, VTU, checkpoint).
# With -DHMPS_FUZZ=ON (clang) they are libFuzzer binaries with AddressSanitizer and
# UndefinedBehaviorSanitizer (`make fuzz`); otherwise each links a replay driver that runs the
# committed seeds and a fixed set of mutations of them, as a ctest entry.
set(HMPS_FUZZ_TARGETS case domain stl vtu checkpoint)
add_library(hmps_fuzz_input STATIC fuzz_input.cpp)
target_include_directories(hmps_fuzz_input PUBLIC ${PROJECT_SOURCE_DIR})
foreach(t ${HMPS_FUZZ_TARGETS})
  if(HMPS_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
  endif()
  target_link_libraries(fuzz_${t} PRIVATE hmps_fuzz_input hmps::formfinding hmps::analysis
                                          hmps::geometry hmps::io hmps::solver)
  # libFuzzer adds what it finds to the first folder: a scratch one, never the committed seeds
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/grown/${t})
  add_test(NAME fuzz_replay_${t}
           COMMAND fuzz_${t} -runs=${HMPS_FUZZ_CI_RUNS} -seed=1
                   ${CMAKE_CURRENT_BINARY_DIR}/grown/${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES LABELS quick)
endforeach()
