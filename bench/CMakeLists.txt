# Benchmark harness: the copy-bandwidth roofline probe and a `bench` target running the
# fluid benchmark (bench/run_fluid.py) against the freshly built lmp.
find_package(MPI REQUIRED COMPONENTS CXX)

# Same architecture flags as the package's hot loops, so the roofline is measured with the
# instruction set the kernel gets.
if(NOT DEFINED BLOODLB_ARCH_FLAGS)
  set(BLOODLB_ARCH_FLAGS "-march=native")
endif()

add_executable(copy_bandwidth copy_bandwidth.cpp)
target_link_libraries(copy_bandwidth PRIVATE MPI::MPI_CXX)
target_compile_options(copy_bandwidth PRIVATE -O3 ${BLOODLB_ARCH_FLAGS}
  # Keep the copy a vectorised load/store loop instead of a memcpy call (see the source).
  $<$<CXX_COMPILER_ID:GNU>:-fno-tree-loop-distribute-patterns>)
set_target_properties(copy_bandwidth PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND AND TARGET lmp)
  add_custom_target(bench
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_fluid.py
            --build-dir ${CMAKE_BINARY_DIR} --lmp $<TARGET_FILE:lmp>
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    USES_TERMINAL
    COMMENT "Fluid benchmark: bloodlb/fluid vs lb/fluid vs copy bandwidth")
  add_dependencies(bench copy_bandwidth lmp)
endif()

# Cost of the inside/outside indicator (core/indicator.h) per cell and for the paper's box; run
# by hand (build/indicator_bench), numbers in doc/viscosity_contrast.rst.
add_executable(indicator_bench indicator_bench.cpp)
target_link_libraries(indicator_bench PRIVATE bloodlb_core)
target_compile_options(indicator_bench PRIVATE -O3 ${BLOODLB_ARCH_FLAGS})
set_target_properties(indicator_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The fluid kernel alone, FP64, FP32 and FP32X in thread CPU time (doc/benchmarks.rst);
# by hand (build/kernel_bench).
add_executable(kernel_bench kernel_bench.cpp)
target_link_libraries(kernel_bench PRIVATE bloodlb_core)
target_compile_options(kernel_bench PRIVATE -O3 ${BLOODLB_ARCH_FLAGS})
set_target_properties(kernel_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# What coupled particles cost the fluid sweep: velocity output and spread force, dense against
# chunks, in thread CPU time (doc/benchmarks.rst); by hand (build/coupling_bench).
add_executable(coupling_bench coupling_bench.cpp)
target_link_libraries(coupling_bench PRIVATE bloodlb_core)
target_compile_options(coupling_bench PRIVATE -O3 ${BLOODLB_ARCH_FLAGS})
set_target_properties(coupling_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The fluid step on MPI processor grids without LAMMPS (DistributedLattice: halo and
# Lees-Edwards exchange, sweep), grids alternating in one run, the step split into its parts
# (doc/benchmarks.rst); by hand (mpirun -np 2 build/grid_bench ...).
add_executable(grid_bench grid_bench.cpp ${CMAKE_SOURCE_DIR}/src/USER-BLOODLB/bloodlb_grid.cpp)
target_include_directories(grid_bench PRIVATE ${CMAKE_SOURCE_DIR}/src/USER-BLOODLB)
target_link_libraries(grid_bench PRIVATE bloodlb_core MPI::MPI_CXX)
target_compile_options(grid_bench PRIVATE -O3 ${BLOODLB_ARCH_FLAGS})
set_target_properties(grid_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
