# Remesh scaling benchmark (not a test). Build against an existing build of
# the core library:
#   cmake -S contrib/bench -B build-bench -DPFEM_CUT_BUILD=$PWD/build
#   make -C build-bench && build-bench/remesh_scaling > doc/figures/remesh_scaling.csv
#   /usr/bin/python3 contrib/bench/plot_scaling.py doc/figures/remesh_scaling.csv doc/figures/remesh_scaling.png
cmake_minimum_required(VERSION 3.13.4)
find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
deal_ii_initialize_cached_variables()
project(pfem_bench CXX)
set(PFEM_CUT_BUILD "${CMAKE_CURRENT_SOURCE_DIR}/../../build-pfem" CACHE PATH "build dir with libpfem_cut_core.so")
add_executable(remesh_scaling remesh_scaling.cc)
target_include_directories(remesh_scaling PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_link_libraries(remesh_scaling ${PFEM_CUT_BUILD}/libpfem_cut_core.so)
set_target_properties(remesh_scaling PROPERTIES BUILD_RPATH ${PFEM_CUT_BUILD})
deal_ii_setup_target(remesh_scaling)

# Least-squares solve of the Gauss -> node smoothing: hand-written vs Eigen
# (needs only Eigen): build-bench/transfer_fit
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(transfer_fit transfer_fit.cc)
target_include_directories(transfer_fit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
target_link_libraries(transfer_fit Eigen3::Eigen)
