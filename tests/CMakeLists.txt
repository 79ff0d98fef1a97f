find_path(DOCTEST_INCLUDE_DIR doctest/doctest.h REQUIRED)
# Every tests/test_*.cpp is part of one doctest executable; compile-only concept tests are test_concepts_*.cpp.
file(GLOB SPH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(sph_tests main.cpp ${SPH_TEST_SOURCES})
target_include_directories(sph_tests PRIVATE ${DOCTEST_INCLUDE_DIR})
target_link_libraries(sph_tests PRIVATE sph::sph sph_project_flags)
target_compile_definitions(sph_tests PRIVATE SPH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/data")
add_test(NAME sph_tests COMMAND sph_tests)

if(SPH_WITH_MPI)
  add_subdirectory(mpi)
endif()
