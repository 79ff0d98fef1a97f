# The 2D collapse of a water column against Martin & Moyce (1952): surge-front position.
add_executable(sph-collapse-2d collapse_2d.cpp)
target_link_libraries(sph-collapse-2d PRIVATE sph::sph sph_project_flags sph_examples_common)
target_compile_definitions(sph-collapse-2d PRIVATE
  SPH_COLLAPSE_MEASURED="${PROJECT_SOURCE_DIR}/examples/data/martin_moyce1952_surge_front.csv"
  SPH_COLLAPSE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/collapse_2d.gp")

if(SPH_BUILD_TESTS)
  # A very short run (T up to 0.5, the first measured point at 0.41), then: the CSV exists.
  set(SPH_COLLAPSE_TEST_OUT ${CMAKE_CURRENT_BINARY_DIR}/test_out)
  add_test(NAME example_collapse_2d
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sph-collapse-2d> -DOUT=${SPH_COLLAPSE_TEST_OUT}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_collapse_2d.cmake)
  set_tests_properties(example_collapse_2d PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endif()
