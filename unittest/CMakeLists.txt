# BloodLB tests: GoogleTest for the LAMMPS-free core, python drivers for the LAMMPS styles.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/test_*.cpp)
add_executable(test_core ${CORE_TESTS})
target_link_libraries(test_core PRIVATE bloodlb_core GTest::gtest_main)
target_compile_options(test_core PRIVATE -O2 -Wall -Wextra)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60)

# Debian's python3 (with python3-numpy), not whatever python3 comes first on PATH
set(BLOODLB_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with numpy for the test drivers")
# The drivers' helpers are python/bloodlb.py (launcher with the MPI environment, output readers,
# Checks), with tools/ behind it, and the test groups' helpers (lbtest, mbtest, morsetest,
# celltest); PY_ENV is every python test's environment.
set(MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
set(PY_ENV "${MPI_ENV};PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/fluid:${CMAKE_CURRENT_SOURCE_DIR}/membrane:${CMAKE_CURRENT_SOURCE_DIR}/np:${CMAKE_CURRENT_SOURCE_DIR}/cells")
file(GLOB FLUID_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fluid/test_*.py)
foreach(t ${FLUID_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME fluid.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --workdir ${CMAKE_CURRENT_BINARY_DIR}/fluid_${name})
  set_tests_properties(fluid.${name} PROPERTIES ENVIRONMENT "${PY_ENV}")
endforeach()
add_subdirectory(force-styles)

# nanoparticles: fix bloodlb/np, compute msd/nonaffine
file(GLOB NP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/np/test_*.py)
foreach(t ${NP_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME np.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --workdir ${CMAKE_CURRENT_BINARY_DIR}/np_${name})
  set_tests_properties(np.${name} PROPERTIES ENVIRONMENT "${PY_ENV}")
endforeach()

# tools: python NP-correlation tool against the C++ library (through np_correlation_cli)
add_test(NAME tools.np_correlation
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_np_correlation.py
                 --cli $<TARGET_FILE:np_correlation_cli>)

# tools: the mesh tool's command line
add_test(NAME tools.rbc_mesh_cli
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_rbc_mesh_cli.py
                 --tool $<TARGET_FILE:rbc_mesh> --workdir ${CMAKE_CURRENT_BINARY_DIR}/tools_rbc_mesh)
# tools: the fluid's scaling model (its grid against LAMMPS's own choice)
add_test(NAME tools.scaling_model
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_scaling_model.py
                 --lmp $<TARGET_FILE:lmp> --workdir ${CMAKE_CURRENT_BINARY_DIR}/tools_scaling_model)
set_tests_properties(tools.np_correlation tools.rbc_mesh_cli tools.scaling_model PROPERTIES ENVIRONMENT "${PY_ENV}")

# membrane styles (bond wlc/pow, angle bloodlb/area, dihedral bloodlb/bending, fix bloodlb/cell,
# atom_style bloodlb/membrane): each driver builds its cell with the mesh tool at test time
file(GLOB MEMBRANE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/membrane/test_*.py)
foreach(t ${MEMBRANE_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME membrane.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --rbc-mesh $<TARGET_FILE:rbc_mesh>
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/membrane_${name})
  set_tests_properties(membrane.${name} PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 900)
endforeach()

# documentation: every LAMMPS example block of README.md and doc/*.rst runs
add_test(NAME docs.examples
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_doc_examples.py --lmp $<TARGET_FILE:lmp>
                 --rbc-mesh $<TARGET_FILE:rbc_mesh> --workdir ${CMAKE_CURRENT_BINARY_DIR}/docs_examples)
set_tests_properties(docs.examples PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 600)

# robustness: generated bad argument lists for every style and the mesh tool (unittest/fuzz)
file(GLOB FUZZ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/test_*.py)
foreach(t ${FUZZ_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME fuzz.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --rbc-mesh $<TARGET_FILE:rbc_mesh>
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name})
  set_tests_properties(fuzz.${name} PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 600)
endforeach()

# cells: fix bloodlb/ibm (cells in flow), fix bloodlb/contact, compute bloodlb/cell, dump
# bloodlb/vtp (cells written by the drivers or made with the mesh tool at test time)
file(GLOB CELLS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cells/test_*.py)
foreach(t ${CELLS_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME cells.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --rbc-mesh $<TARGET_FILE:rbc_mesh>
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/cells_${name})
  set_tests_properties(cells.${name} PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 900)
endforeach()

# paper: the experiment tooling (scene planner, packer, D-tensor and g21 analysis; python/bloodlb_*.py)
file(GLOB PAPER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/paper/test_*.py)
foreach(t ${PAPER_TESTS})
  get_filename_component(name ${t} NAME_WE)
  string(REPLACE "test_" "" name ${name})
  add_test(NAME paper.${name}
           COMMAND ${BLOODLB_PYTHON} ${t} --lmp $<TARGET_FILE:lmp> --rbc-mesh $<TARGET_FILE:rbc_mesh>
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/paper_${name})
  set_tests_properties(paper.${name} PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 600)
endforeach()
