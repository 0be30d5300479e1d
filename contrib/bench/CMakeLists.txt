# Benchmarks (not tests), built against an existing build of the core
# library (configure it with -DCMAKE_BUILD_TYPE=Release, as that build):
#   cmake -S contrib/bench -B build/contrib/bench -DCMAKE_BUILD_TYPE=Release -DPFEM_CUT_BUILD=$PWD/build
#   cmake --build build/contrib/bench -j1
#
# Remesh scaling (doc/pfem.md):
#   build/contrib/bench/remesh_scaling > doc/figures/remesh_scaling.csv
#   /usr/bin/python3 contrib/bench/plot_scaling.py doc/figures/remesh_scaling.csv doc/figures/remesh_scaling.png
# Hand-written kernels against the library (doc/performance.md), single thread:
#   export OMP_NUM_THREADS=1 DEAL_II_NUM_THREADS=1
#   taskset -c 1 build/contrib/bench/bench_shape_tables
#   taskset -c 1 build/contrib/bench/bench_csr_layout
#   taskset -c 1 build/contrib/bench/bench_linear_solve
#   taskset -c 1 build/contrib/bench/transfer_fit
cmake_minimum_required(VERSION 3.13.4)
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
deal_ii_initialize_cached_variables()
project(pfem_bench CXX)
set(PFEM_CUT_BUILD "${CMAKE_CURRENT_SOURCE_DIR}/../../build" CACHE PATH "build dir with libpfem_cut_core.so")
find_library(UMFPACK_LIBRARY umfpack REQUIRED)

# A benchmark on the core library and deal.II.
function(pfem_bench name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
  target_link_libraries(${name} ${PFEM_CUT_BUILD}/libpfem_cut_core.so ${ARGN})
  set_target_properties(${name} PROPERTIES BUILD_RPATH ${PFEM_CUT_BUILD})
  deal_ii_setup_target(${name})
endfunction()

pfem_bench(remesh_scaling remesh_scaling.cc)
pfem_bench(bench_shape_tables bench_shape_tables.cc)
pfem_bench(bench_csr_layout bench_csr_layout.cc)
pfem_bench(bench_linear_solve bench_linear_solve.cc ${UMFPACK_LIBRARY})

# Least-squares solve of the Gauss -> node smoothing: hand-written vs Eigen
# (needs only Eigen; compiled with deal.II's flags, as transfer.cc is: the
# project's own flags are empty here, and an unoptimized Eigen is 20x slower).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(transfer_fit transfer_fit.cc)
target_include_directories(transfer_fit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_link_libraries(transfer_fit Eigen3::Eigen)
deal_ii_setup_target(transfer_fit)
