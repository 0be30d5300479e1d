# Test suite. Two kinds, both picked up automatically:
#  * tests/NAME.cc  : a C++ test against the core library; it asserts its own
#                     tolerances and exits non-zero on failure.
#  * tests/NAME.prm : a scene run by pfem_cut; tests/NAME.output holds the
#                     stored reference (selected columns of statistics.csv and
#                     summary.json), compared with numdiff (tolerances in
#                     tests/NAME.numdiff, "abs rel").
find_program(NUMDIFF_EXECUTABLE numdiff REQUIRED)
# The scenes with a NAME.ranks file run on that many MPI ranks.
find_program(MPIEXEC_EXECUTABLE NAMES mpiexec mpirun REQUIRED)

file(GLOB _cc_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(_src ${_cc_tests})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(test_${_name} ${_src})
  target_link_libraries(test_${_name} pfem_cut_core)
  target_compile_definitions(test_${_name} PRIVATE PFEM_CUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  deal_ii_setup_target(test_${_name})
  add_test(NAME ${_name} COMMAND test_${_name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${_name} PROPERTIES TIMEOUT 600)
endforeach()

file(GLOB _prm_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.prm)
foreach(_prm ${_prm_tests})
  get_filename_component(_name ${_prm} NAME_WE)
  add_test(NAME ${_name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_prm_test.sh $<TARGET_FILE:pfem_cut> ${_name}
            ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${_name} ${NUMDIFF_EXECUTABLE}
            ${MPIEXEC_EXECUTABLE})
  set_tests_properties(${_name} PROPERTIES TIMEOUT 900)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.ranks)
    file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.ranks _ranks)
    string(STRIP "${_ranks}" _ranks)
    set_tests_properties(${_name} PROPERTIES PROCESSORS ${_ranks})
  endif()
endforeach()

# The scene tests with Solver/Linear solver = amg, on one rank and on two,
# compare with the direct solver's stored histories; these check that those
# runs did solve with amg, on that many ranks.
foreach(_case "2d;amg;1" "3d;amg;1" "2d;2ranks;2" "3d;2ranks;2")
  list(GET _case 0 _d)
  list(GET _case 1 _kind)
  list(GET _case 2 _ranks)
  set_tests_properties(cut${_d}_short_${_kind} PROPERTIES FIXTURES_SETUP ${_kind}_run_${_d})
  add_test(NAME ${_kind}_used_${_d}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/amg_used.py
            ${CMAKE_CURRENT_BINARY_DIR}/cut${_d}_short_${_kind}/output/summary.json ${_ranks})
  set_tests_properties(${_kind}_used_${_d} PROPERTIES FIXTURES_REQUIRED ${_kind}_run_${_d})
endforeach()

add_test(NAME parameter_reference
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parameter_reference.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/parameter_reference)

add_test(NAME mpi_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_bad_input.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/mpi_bad_input ${MPIEXEC_EXECUTABLE})
add_test(NAME mpi_one_rank_error
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_one_rank_error.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/mpi_one_rank_error ${MPIEXEC_EXECUTABLE})
set_tests_properties(mpi_one_rank_error PROPERTIES TIMEOUT 300)

add_test(NAME assembly_threads
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/assembly_threads.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/assembly_threads)

# The outputs read back by independent readers (tests/readers/): a short
# scene per dimension runs once (fixture readers_run_Nd) with every output
# on; VTK's XML reader, h5py and ParaView's pvbatch then check time steps,
# mesh sizes and fields against the run's own summary.json, statistics.csv
# and CSV snapshots; read_newton_trace.py checks newton_trace.csv against
# statistics.csv and the log. Packages: contrib/install_dependencies.sh.
set(_readers ${CMAKE_CURRENT_SOURCE_DIR}/readers)
find_program(PVBATCH_EXECUTABLE pvbatch)
foreach(_case "2d;cut2d_short;30;7" "3d;cut3d_short;10;4")
  list(GET _case 0 _dim)
  list(GET _case 1 _scene)
  list(GET _case 2 _steps)
  list(GET _case 3 _interval)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/readers_${_dim})
  add_test(NAME readers_run_${_dim}
    COMMAND ${_readers}/run_scene.sh $<TARGET_FILE:pfem_cut> ${CMAKE_CURRENT_SOURCE_DIR} ${_scene}
            ${_work} ${_steps} ${_interval})
  set_tests_properties(readers_run_${_dim} PROPERTIES FIXTURES_SETUP readers_${_dim} TIMEOUT 300)
  add_test(NAME readers_vtk_${_dim} COMMAND /usr/bin/python3 ${_readers}/read_vtk.py ${_work}/output)
  add_test(NAME readers_h5_${_dim} COMMAND /usr/bin/python3 ${_readers}/read_h5.py ${_work}/output)
  add_test(NAME readers_newton_trace_${_dim}
    COMMAND /usr/bin/python3 ${_readers}/read_newton_trace.py ${_work}/output)
  set(_reader_tests readers_vtk_${_dim} readers_h5_${_dim} readers_newton_trace_${_dim})
  if(PVBATCH_EXECUTABLE)
    add_test(NAME readers_paraview_${_dim}
      COMMAND ${_readers}/run_paraview.sh ${_readers} ${_work}/output ${_work}/last_step.png)
    list(APPEND _reader_tests readers_paraview_${_dim})
  endif()
  set_tests_properties(${_reader_tests} PROPERTIES FIXTURES_REQUIRED readers_${_dim} TIMEOUT 120)
endforeach()
if(NOT PVBATCH_EXECUTABLE)
  message(STATUS "pvbatch not found: readers_paraview_* not registered (contrib/install_dependencies.sh)")
endif()

# Checkpoint and restart (doc/user_guide.md): a short cut killed with SIGKILL
# and one stopped with SIGTERM, each continued with --resume, must write the
# forces.csv and statistics.csv of the uninterrupted run byte for byte (and
# the same snapshots). 2D with every output format and the Newton trace, 3D
# shortened to 16 steps.
add_test(NAME checkpoint_resume_2d
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_resume.py $<TARGET_FILE:pfem_cut>
          ${CMAKE_CURRENT_SOURCE_DIR}/cut2d_short.prm ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_resume_2d
          --set "Output/Output interval=5" --set "Output/Write HDF5=true" --set "Output/Write CSV snapshots=true"
          --set "Output/Write Newton trace=true")
add_test(NAME checkpoint_resume_3d
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_resume.py $<TARGET_FILE:pfem_cut>
          ${CMAKE_CURRENT_SOURCE_DIR}/cut3d_short.prm ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_resume_3d
          --set "Output/Output interval=5" --set "Time/Number of steps=16")
# cut2d_short has the increment transfer, whose particles carry their own
# states (ParticleStateHistory) in the checkpoint; the 3D scene and the run
# below have the full transfer.
add_test(NAME checkpoint_resume_full_transfer_2d
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_resume.py $<TARGET_FILE:pfem_cut>
          ${CMAKE_CURRENT_SOURCE_DIR}/cut2d_short.prm ${CMAKE_CURRENT_BINARY_DIR}/checkpoint_resume_full_transfer_2d
          --set "Remeshing/State transfer=full" --set "Output/Output interval=0")
set_tests_properties(checkpoint_resume_2d checkpoint_resume_3d checkpoint_resume_full_transfer_2d PROPERTIES TIMEOUT 600)

# Input fuzzing (contrib/fuzz/): a fixed-seed corpus of mutants of the shipped
# parameter files; 40 cases, one of each category first, must be refused in
# one line with exit code 2 (or, where the mutant may be valid, run cleanly).
# The whole corpus: doc/validation.md, "Input fuzzing".
add_test(NAME input_fuzz
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/contrib/fuzz/run_corpus.py $<TARGET_FILE:pfem_cut>
          ${CMAKE_CURRENT_BINARY_DIR}/input_fuzz --make --subset 40)
set_tests_properties(input_fuzz PROPERTIES TIMEOUT 600)

# output_errors runs the program itself for the one failure (HDF5 on a full
# disk) after which pfem_cut ends the process at once.
target_compile_definitions(test_output_errors PRIVATE PFEM_CUT_BINARY="$<TARGET_FILE:pfem_cut>")
add_dependencies(test_output_errors pfem_cut)

# ---- User plugins (doc/adding_a_constitutive_model.md) ----------------------
# contrib/plugin_example is built against the build tree and against an
# installation into the test's folder (cmake --install), then loaded by
# "Additional shared libraries" in a short cut; broken libraries are refused
# with the one-line input error. tests/plugin_example.py says what is checked.
set(_plugin_launcher "${CMAKE_CXX_COMPILER_LAUNCHER}")
if(NOT _plugin_launcher)
  set(_plugin_launcher "$ENV{CMAKE_CXX_COMPILER_LAUNCHER}")
endif()
add_test(NAME plugin_example
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plugin_example.py $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/plugin_example ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER}
          ${_plugin_launcher})
set_tests_properties(plugin_example PROPERTIES TIMEOUT 300)
# ---- end of user plugins ------------------------------------------------------

# ---- Oxley's machining theory (contrib/oxley.py, doc/oxley.md) -------------
# The published extended-Oxley predictions for AISI 1045 (Lalwani et al. 2009,
# as tabulated by Ning & Liang 2019, Table 2) within 2%, the solution's
# conditions, the command line, and the defaults against --print-parameters.
add_test(NAME oxley_example
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/oxley_example.py --pfem-cut $<TARGET_FILE:pfem_cut>)
set_tests_properties(oxley_example PROPERTIES TIMEOUT 300)
# ---- end of Oxley's machining theory ---------------------------------------

# The Newton trace of a run with Δt cut-backs: prm/cut2d.prm at four times
# its Δt for 60 steps (4 cut-backs), checked like the readers' runs, the
# rows of the failed attempts included.
add_test(NAME newton_trace_cutbacks
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/newton_trace_cutbacks.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/newton_trace_cutbacks)
