cmake_minimum_required(VERSION 3.20)
project(hmps VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HMPS_NATIVE "Compile with -march=native (benchmarks; tests do not depend on it)" ON)
option(HMPS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (make test-asan)"
       OFF)
# the distributed static solve (distributed/, `mpirun -np N hmps analyze`): PETSc and Open MPI
# from Debian (libpetsc-real-dev, libopenmpi-dev, openmpi-bin); off, so the plain build needs
# neither (`make test` turns it on)
option(HMPS_MPI "Build the MPI / PETSc path (distributed/)" OFF)
option(HMPS_FUZZ "Build the fuzz targets for libFuzzer (clang; implies HMPS_SANITIZE)" OFF)
set(HMPS_FUZZ_CI_RUNS 20000 CACHE STRING "mutated inputs per fuzz target in the ctest replay")
# the Python module (python/, docs/python.md): on by default where pybind11 is installed, for
# Debian's python3 (whose NumPy and pybind11 the set-up installs) unless -DPython_EXECUTABLE=…
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
set(HMPS_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND NOT HMPS_FUZZ)
  set(HMPS_PYTHON_DEFAULT ON)
endif()
option(HMPS_PYTHON "Build the Python module hmps (pybind11, NumPy)" ${HMPS_PYTHON_DEFAULT})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Catch2 2 REQUIRED)

add_compile_options(-Wall -Wextra)
if(HMPS_NATIVE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-march=native)
  # GCC 12's AVX-512 intrinsic headers trip -Wmaybe-uninitialized inside Eigen (GCC PR 105593,
  # fixed in GCC 13): a false positive in the compiler's own headers, silenced only here.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

if(HMPS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HMPS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(HMPS_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HMPS_SANITIZE)
  # every check aborts (no recovery), so that ctest and the fuzzers see each finding; only the
  # alignment check recovers, so that .ci/ubsan.supp can name the one known report in a
  # system header (UBSAN_OPTIONS=halt_on_error=1 still stops at any other)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fsanitize-recover=alignment -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                   -fsanitize-recover=alignment)
endif()

# one folder = one library = one namespace; each includes only the folders above it here
add_subdirectory(solver)
add_subdirectory(io)
add_subdirectory(geometry)
add_subdirectory(analysis)
add_subdirectory(distributed)
add_subdirectory(formfinding)
add_subdirectory(studies)
add_subdirectory(bench)
add_subdirectory(app)
if(HMPS_PYTHON)
  # the module links the static libraries into a shared object
  set_target_properties(hmps_solver hmps_io hmps_geometry hmps_analysis hmps_formfinding
                        PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_subdirectory(python)
endif()

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)
