# LAMMPS's own force-style test drivers (unittest/force-styles of the LAMMPS tree), built
# against our `lammps` library (with USER-BLOODLB) and run over YAML reference files.
# LAMMPS's ENABLE_TESTING stays off: its test set-up downloads googletest (and libyaml when it
# is missing). Here the drivers use Debian's googletest/gmock and libyaml, so nothing downloads.
find_package(GTest REQUIRED)
if(NOT TARGET GTest::gmock)
  message(FATAL_ERROR "GoogleMock not found: install Debian's libgmock-dev (scripts/setup-deps.sh)")
endif()
# LAMMPS's FindYAML (its cmake/Modules is on CMAKE_MODULE_PATH); never include(YAML): it downloads
find_package(YAML REQUIRED)

set(LMP_FS_DIR ${LAMMPS_SOURCE_TREE}/unittest/force-styles)
set(LMP_FS_TESTS ${LMP_FS_DIR}/tests)
set(BLOODLB_FS_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/tests)

# The drivers look for input_file (in.*) and its data files in one folder. Assemble it in the
# build tree from the LAMMPS test inputs our YAML files use plus our own in.*/data.* files,
# so neither tree needs a copy of the other's files.
set(FS_INPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/inputs)
file(MAKE_DIRECTORY ${FS_INPUT_DIR})
foreach(f in.fourmol data.fourmol)
  configure_file(${LMP_FS_TESTS}/${f} ${FS_INPUT_DIR}/${f} COPYONLY)
endforeach()
file(GLOB BLOODLB_FS_INPUTS CONFIGURE_DEPENDS ${BLOODLB_FS_TESTS}/in.* ${BLOODLB_FS_TESTS}/data.*)
foreach(f ${BLOODLB_FS_INPUTS})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${FS_INPUT_DIR}/${n} COPYONLY)
endforeach()

# the common part of the drivers (yaml reader/writer, config, main with -g/-u/-d options)
add_library(style_tests STATIC ${LMP_FS_DIR}/yaml_writer.cpp ${LMP_FS_DIR}/error_stats.cpp
                               ${LMP_FS_DIR}/test_config_reader.cpp ${LMP_FS_DIR}/test_main.cpp)
# default input folder: LAMMPS's own tests; our tests pass -d ${FS_INPUT_DIR}
target_compile_definitions(style_tests PRIVATE -DTEST_INPUT_FOLDER=${LMP_FS_TESTS})
target_include_directories(style_tests PUBLIC ${LMP_FS_DIR})
target_link_libraries(style_tests PUBLIC GTest::gmock GTest::gtest Yaml::Yaml lammps)  # lammps brings MPI
# the drivers are LAMMPS's code, not ours: don't drown our build log in their warnings
target_compile_options(style_tests PRIVATE -w)

set(FS_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HWLOC_HIDE_ERRORS=1")
foreach(kind bond angle dihedral improper pair)
  add_executable(test_${kind}_style ${LMP_FS_DIR}/test_${kind}_style.cpp)
  target_link_libraries(test_${kind}_style PRIVATE style_tests)
  target_compile_options(test_${kind}_style PRIVATE -w)
  set_target_properties(test_${kind}_style PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# add_force_style_test(<ctest name> <yaml> [input folder]): runs the driver that matches the
# YAML's prefix (bond-, angle-, dihedral-, improper-, mol-pair-). A driver whose prerequisite
# styles are missing only skips (and exits 0), so that message is turned into a failure:
# a test of a style that is not compiled in must not pass.
function(add_force_style_test name yaml)
  get_filename_component(base ${yaml} NAME)
  if(base MATCHES "^mol-pair-")
    set(kind pair)
  else()
    string(REGEX REPLACE "^([a-z]+)-.*" "\\1" kind ${base})
  endif()
  set(extra)
  if(ARGC GREATER 2)
    set(extra -d ${ARGV2})
  endif()
  add_test(NAME ${name} COMMAND test_${kind}_style ${yaml} ${extra}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${FS_ENV}" TIMEOUT 120
    FAIL_REGULAR_EXPRESSION "prerequisite styles are not available;Only simple molecular atom styles")
endfunction()

# 1. LAMMPS's own YAML files for styles we compile (MOLECULE): the machinery works here.
foreach(y bond-harmonic bond-morse bond-fene angle-harmonic angle-cosine
          dihedral-harmonic dihedral-opls improper-harmonic mol-pair-lj_cut)
  add_force_style_test(lammps.${y} ${LMP_FS_TESTS}/${y}.yaml)
endforeach()

# 2. Ours: every YAML file in tests/ is a test (input files from ${FS_INPUT_DIR}).
file(GLOB BLOODLB_FS_YAML CONFIGURE_DEPENDS ${BLOODLB_FS_TESTS}/*.yaml)
foreach(y ${BLOODLB_FS_YAML})
  get_filename_component(n ${y} NAME_WE)
  add_force_style_test(force_style.${n} ${y} ${FS_INPUT_DIR})
endforeach()

# 3. single() with x0 references, which the drivers cannot reach (their single test builds an
#    atom_style molecular system): compute bond/local and angle/local sum single() over the cell.
add_test(NAME force_style.single_x0
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_single_x0.py --lmp $<TARGET_FILE:lmp>
                 --inputs ${FS_INPUT_DIR} --workdir ${CMAKE_CURRENT_BINARY_DIR}/single_x0)
set_tests_properties(force_style.single_x0 PROPERTIES ENVIRONMENT "${PY_ENV}" TIMEOUT 120)

# 4. Our YAML references against the doc pages' formulas, evaluated with numpy (the references
#    are written by the code itself; this is the independent check of their numbers)
add_test(NAME force_style.formulas
         COMMAND ${BLOODLB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_formulas.py --tests ${BLOODLB_FS_TESTS}
                 --inputs ${FS_INPUT_DIR})
