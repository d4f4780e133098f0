find_package(ZLIB REQUIRED)  # the PNG test decodes the image
add_executable(hmps_tests
  main.cpp
  analysis/test_case_model.cpp
  distributed/test_partition.cpp
  formfinding/test_filter.cpp
  formfinding/test_formfind.cpp
  formfinding/test_inner.cpp
  formfinding/test_simp.cpp
  formfinding/test_sites.cpp
  formfinding/test_steps.cpp
  formfinding/test_update.cpp
  geometry/test_surface.cpp
  geometry/test_voxel_topology.cpp
  geometry/test_voxelize.cpp
  io/test_case_format.cpp
  io/test_output.cpp
  io/test_picture.cpp
  io/test_render.cpp
  io/test_schema.cpp
  io/test_schema_defaults.cpp
  solver/test_beams.cpp
  solver/test_buckling.cpp
  solver/test_dynamics.cpp
  solver/test_forces.cpp
  solver/test_lattice.cpp
  solver/test_mirror.cpp
  solver/test_modes.cpp
  solver/test_multigrid.cpp
  solver/test_neighbors.cpp
  solver/test_quadratic.cpp
  solver/test_quads.cpp
  solver/test_newton.cpp
  solver/test_robustness.cpp
  solver/test_seed_cases.cpp
  solver/test_tangent.cpp
  studies/test_fe_reference.cpp
  studies/test_stated_suite.cpp
)
target_include_directories(hmps_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(hmps_tests PRIVATE HMPS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                              HMPS_CASES_DIR="${PROJECT_SOURCE_DIR}/cases"
                                              HMPS_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
target_link_libraries(hmps_tests PRIVATE hmps::studies hmps::formfinding hmps::distributed hmps::analysis hmps::geometry hmps::io
                                         hmps::solver Catch2::Catch2 ZLIB::ZLIB)
include(Catch)
# The runner (main.cpp) fails a test case without assertions and a filter that matches no test
# case, so a ctest entry cannot pass empty. Labels: `ctest -L quick` runs the fast subset (about
# a minute), `-L slow` the physics runs tagged [slow].
catch_discover_tests(hmps_tests TEST_SPEC "~[slow]" PROPERTIES LABELS quick)
catch_discover_tests(hmps_tests TEST_SPEC "[slow]" PROPERTIES LABELS slow)

add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:hmps>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_bad_input PROPERTIES LABELS quick)

# the distributed static solve on 1, 2 and 4 ranks and a form finding on 2 against the serial
# runs (HMPS_MPI builds)
if(HMPS_MPI)
  add_test(NAME mpi_static
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_static.sh $<TARGET_FILE:hmps>
                   ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(mpi_static PROPERTIES LABELS quick)
  add_test(NAME mpi_formfind
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_formfind.sh $<TARGET_FILE:hmps>
                   ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(mpi_formfind PROPERTIES LABELS quick)
endif()

add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS quick)

# the exports (STL, OBJ, PLY, GLB, CSV, VTU) read back by independent readers (Debian's
# python3-meshio, so Debian's python3 rather than whatever python3 comes first on the PATH)
find_program(HMPS_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HMPS_DEBIAN_PYTHON)
  set(HMPS_DEBIAN_PYTHON python3)
endif()
add_test(NAME cli_exports
         COMMAND ${HMPS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/exports_check.py
                 $<TARGET_FILE:hmps> ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_exports PROPERTIES LABELS quick)

# three domains a new user writes (a footbridge in mm with a deck and a duct, a table under
# self-weight, an L-bracket from an STL with bolt holes), end to end: preview, smooth STL in their
# units, exports, pictures, report.html in headless Chromium
add_test(NAME cli_user_domains
         COMMAND ${HMPS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/user_domains.py
                 $<TARGET_FILE:hmps> ${PROJECT_SOURCE_DIR}/cases)
set_tests_properties(cli_user_domains PROPERTIES LABELS slow TIMEOUT 1200)

# the FE judge's refinement (scripts/fe_judge.py --refine) against the exact solution of a bar
add_test(NAME fe_judge_refine
         COMMAND ${HMPS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/fe_judge_check.py)
set_tests_properties(fe_judge_refine PROPERTIES LABELS quick TIMEOUT 300)

# TopOpt_in_PETSc's designs read for the FE judge (scripts/topopt_petsc_form.py) on a synthetic
# output file
add_test(NAME topopt_form
         COMMAND ${HMPS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/topopt_form_check.py)
set_tests_properties(topopt_form PROPERTIES LABELS quick TIMEOUT 60)

# the FE judge of an exported surface (scripts/fe_surface.py: Gmsh tetrahedra, CalculiX C3D10)
# against the exact solution of a bar, in metres and in millimetres
add_test(NAME fe_surface_bar
         COMMAND ${HMPS_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/fe_surface_check.py)
set_tests_properties(fe_surface_bar PROPERTIES LABELS quick TIMEOUT 300)

# the inner model against CalculiX FE of the same voxels beyond the cantilevers (the L-bracket
# and the three-particle strip of scripts/verify_suite.py, within their measured bounds)
add_test(NAME verify_suite_quick
         COMMAND ${HMPS_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/verify_suite.py
                 --hmps $<TARGET_FILE:hmps> --out ${CMAKE_CURRENT_BINARY_DIR}/verify_suite
                 --only l_bracket,strip_t3 --check)
set_tests_properties(verify_suite_quick PROPERTIES LABELS quick TIMEOUT 900)

# the L-bracket and the torsion bar as stated (clamped and loaded on faces) at 5 and 10 particles
# across, both fits, against CalculiX of the stated problem (scripts/stated_suite.py --coarse)
add_test(NAME stated_suite_quick
         COMMAND ${HMPS_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/stated_suite.py
                 --hmps $<TARGET_FILE:hmps> --out ${CMAKE_CURRENT_BINARY_DIR}/stated_suite
                 --only l_bracket,torsion,deep --coarse --check)
set_tests_properties(stated_suite_quick PROPERTIES LABELS quick TIMEOUT 900)

# the bad-input corpus (tests/cli/hostile_corpus.py): hundreds of hostile inputs to every
# command that reads a file, each with its expected exit code, message and "nothing written"
add_test(NAME cli_hostile_corpus
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_corpus.py $<TARGET_FILE:hmps>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_hostile_corpus PROPERTIES LABELS corpus TIMEOUT 1200)

# kill -9 at many points of a form-finding run (every phase), resume, compare with the
# uninterrupted run
add_test(NAME cli_resume_kill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume_kill.sh $<TARGET_FILE:hmps>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(cli_resume_kill PROPERTIES LABELS corpus TIMEOUT 1200)
# under ASan (10-20 times slower) the corpus and the kill-and-resume test get hours, not minutes
if(HMPS_SANITIZE)
  set_tests_properties(cli_hostile_corpus PROPERTIES ENVIRONMENT HMPS_SANITIZED=1 TIMEOUT 14400)
  set_tests_properties(cli_resume_kill PROPERTIES TIMEOUT 7200)
  set_tests_properties(cli_user_domains PROPERTIES TIMEOUT 7200)  # 1200 s ran out at stop 29
  set_tests_properties(verify_suite_quick PROPERTIES TIMEOUT 7200)  # 900 s ran out at stop 30
  set_tests_properties(stated_suite_quick PROPERTIES TIMEOUT 7200)
endif()

# the Python module (tests/python, pytest): its contract and the same form as the command line;
# the examples run as a user runs them
if(HMPS_PYTHON)
  set(HMPS_PY_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "HMPS_CLI=${PROJECT_BINARY_DIR}/app/hmps"
                  "HMPS_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data" "MPLBACKEND=Agg")
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES LABELS quick ENVIRONMENT "${HMPS_PY_ENV}")
  add_test(NAME python_examples
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/run_examples.sh ${Python_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/examples)
  set_tests_properties(python_examples PROPERTIES LABELS quick ENVIRONMENT "${HMPS_PY_ENV}")
endif()
