# Test suite. Two kinds, both picked up automatically:
#  * tests/NAME.cc  : a C++ test against the core library; it asserts its own
#                     tolerances and exits non-zero on failure.
#  * tests/NAME.prm : a scene run by pfem_cut; tests/NAME.output holds the
#                     stored reference (selected columns of statistics.csv and
#                     summary.json), compared with numdiff (tolerances in
#                     tests/NAME.numdiff, "abs rel").
find_program(NUMDIFF_EXECUTABLE numdiff REQUIRED)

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
            ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${_name} ${NUMDIFF_EXECUTABLE})
  set_tests_properties(${_name} PROPERTIES TIMEOUT 900)
endforeach()

add_test(NAME parameter_reference
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parameter_reference.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/parameter_reference)

add_test(NAME assembly_threads
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/assembly_threads.sh $<TARGET_FILE:pfem_cut> ${CMAKE_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/assembly_threads)
