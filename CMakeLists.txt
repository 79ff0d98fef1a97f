cmake_minimum_required(VERSION 3.20)
project(sph VERSION 0.1.0 LANGUAGES CXX DESCRIPTION "Header-only C++20 smoothed particle hydrodynamics")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SPH_TOP_LEVEL ON)
else()
  set(SPH_TOP_LEVEL OFF)
endif()

option(SPH_BUILD_TESTS "Build the test suite" ${SPH_TOP_LEVEL})
option(SPH_BUILD_EXAMPLES "Build the examples" ${SPH_TOP_LEVEL})
option(SPH_BUILD_BENCH "Build the microbenchmarks" ${SPH_TOP_LEVEL})
option(SPH_BUILD_DOCS "Add the sph_doc target (API reference, needs Doxygen)" ${SPH_TOP_LEVEL})
option(SPH_INSTALL "Generate the install rules and the CMake package" ${SPH_TOP_LEVEL})
option(SPH_NATIVE "Compile tests, examples and benchmarks for this machine's processor (-march=native)" ON)
option(SPH_WARNINGS_AS_ERRORS "Treat warnings as errors in tests, examples and benchmarks" OFF)
option(SPH_SANITIZE "Build tests and examples with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPH_SANITIZE_THREAD "Build tests and examples with ThreadSanitizer (needs clang++ and LLVM's libomp; see scripts/tsan.sh)" OFF)
option(SPH_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang++; see scripts/fuzz.sh)" OFF)
option(SPH_WITH_MPI "Add the distributed layer's target sph::mpi (needs MPI) and its multi-rank tests" OFF)

if(SPH_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Included with add_subdirectory by a project without a build type: the solver's loops would
# compile at -O0 (about 9 times slower) without a word.
if(NOT SPH_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(WARNING "sph: CMAKE_BUILD_TYPE is empty, so the solver compiles without optimisation "
                  "(about 9x slower); configure with -DCMAKE_BUILD_TYPE=Release")
endif()

# Must come before the target uses CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP)

add_library(sph INTERFACE)
add_library(sph::sph ALIAS sph)
target_compile_features(sph INTERFACE cxx_std_20)
target_include_directories(sph INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sph INTERFACE Eigen3::Eigen)
# The particle loops take square roots inside `omp simd` loops; with errno semantics GCC and
# Clang must branch around every sqrt and the loops stay scalar. Math functions then no longer
# set errno, which C++ code does not rely on.
target_compile_options(sph INTERFACE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-fno-math-errno>)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sph INTERFACE OpenMP::OpenMP_CXX)
  set(SPH_WITH_OPENMP ON)
else()
  set(SPH_WITH_OPENMP OFF)
endif()

# The distributed layer (include/sph/distributed/mpi.hpp, exchange.hpp): sph::sph plus MPI. The
# default build has no MPI anywhere; <sph/sph.hpp> never includes those headers.
if(SPH_WITH_MPI)
  find_package(MPI 3.1 REQUIRED COMPONENTS CXX)
  add_library(sph_mpi INTERFACE)
  add_library(sph::mpi ALIAS sph_mpi)
  set_target_properties(sph_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(sph_mpi INTERFACE sph MPI::MPI_CXX)
  # Bit for bit on any number of ranks: a distributed solver is another instantiation than the
  # single-process one, and with contraction on, the compiler may fuse a * b + c into one FMA in
  # one instantiation and not in the other (measured: a test differed from step 11 on). With it
  # off, every operation rounds as written, whatever the inlining.
  target_compile_options(sph_mpi INTERFACE
    $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-ffp-contract=off>)
endif()

# Flags for the project's own executables only; the interface target stays flag-free.
add_library(sph_project_flags INTERFACE)
target_compile_options(sph_project_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${SPH_WARNINGS_AS_ERRORS}>:-Werror>
  $<$<BOOL:${SPH_NATIVE}>:-march=native -mprefer-vector-width=512>)
if(SPH_SANITIZE)
  # float-cast-overflow is not part of "undefined": a NaN or far-away position converted to a
  # cell index is exactly the undefined behaviour the solver must not have.
  set(SPH_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  # GCC 12 reports false maybe-uninitialized warnings inside Eigen's AVX-512 code when the
  # sanitizers instrument it.
  # -O1, after the build type's -O3: the sanitizers' checks dominate the run time either way, and
  # at -O3 the instrumented example took 5 times as long to compile as without them (523 s for
  # one of its files, 203 s at -O1), which made this build most of CI's 90 minutes.
  target_compile_options(sph_project_flags INTERFACE ${SPH_SANITIZER_FLAGS} -O1
    -Wno-maybe-uninitialized)
  target_link_options(sph_project_flags INTERFACE ${SPH_SANITIZER_FLAGS})
endif()
if(SPH_SANITIZE_THREAD)
  # GCC's libgomp is not instrumented and has no OMPT interface, so ThreadSanitizer would see
  # its barriers as races; LLVM's libomp with its Archer tool (libarcher.so) tells TSan about
  # OpenMP's synchronisation.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPH_SANITIZE_THREAD needs clang++ (ThreadSanitizer with LLVM's libomp "
                        "and Archer), this is ${CMAKE_CXX_COMPILER_ID}: configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (scripts/tsan.sh does)")
  endif()
  if(NOT OpenMP_CXX_FOUND)
    message(FATAL_ERROR "SPH_SANITIZE_THREAD needs OpenMP, which clang++ did not find: install "
                        "libomp-14-dev")
  endif()
  if(SPH_SANITIZE)
    message(FATAL_ERROR "SPH_SANITIZE and SPH_SANITIZE_THREAD cannot be combined (AddressSanitizer "
                        "and ThreadSanitizer exclude each other): use two build folders")
  endif()
  target_compile_options(sph_project_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(sph_project_flags INTERFACE -fsanitize=thread)
endif()

if(SPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SPH_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPH_BUILD_FUZZ needs clang++ (libFuzzer), this is ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
  endif()
  add_subdirectory(fuzz)
endif()

# ---- install and package: find_package(sph) gives sph::sph -----------------------------------
if(SPH_INSTALL)
  include(CMakePackageConfigHelpers)
  set(SPH_INSTALL_CMAKEDIR ${CMAKE_INSTALL_DATADIR}/cmake/sph
    CACHE STRING "Where sphConfig.cmake is installed, relative to the prefix")

  install(DIRECTORY include/sph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS sph EXPORT sphTargets)
  if(SPH_WITH_MPI)
    install(TARGETS sph_mpi EXPORT sphTargets)
  endif()
  install(EXPORT sphTargets NAMESPACE sph:: DESTINATION ${SPH_INSTALL_CMAKEDIR})

  configure_package_config_file(cmake/sphConfig.cmake.in
    ${PROJECT_BINARY_DIR}/sphConfig.cmake
    INSTALL_DESTINATION ${SPH_INSTALL_CMAKEDIR})
  # Header-only: any architecture may use the installed package.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sphConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/sphConfig.cmake ${PROJECT_BINARY_DIR}/sphConfigVersion.cmake
    DESTINATION ${SPH_INSTALL_CMAKEDIR})
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()

# ---- API reference: cmake --build build --target sph_doc -> build/docs/api/index.html ---------
if(SPH_BUILD_DOCS)
  find_package(Doxygen QUIET)
  if(DOXYGEN_FOUND)
    option(SPH_DOC_WARN_AS_ERROR "Fail sph_doc on any Doxygen warning (undocumented entities included)" ON)
    if(NOT SPH_DOC_WARN_AS_ERROR)
      set(SPH_DOXYGEN_WARN_AS_ERROR NO)
    elseif(DOXYGEN_VERSION VERSION_GREATER_EQUAL 1.9.0)
      set(SPH_DOXYGEN_WARN_AS_ERROR FAIL_ON_WARNINGS)  # report every warning, then fail
    else()
      set(SPH_DOXYGEN_WARN_AS_ERROR YES)
    endif()
    configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/docs/Doxyfile @ONLY)
    add_custom_target(sph_doc
      COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/docs/Doxyfile
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      COMMENT "Generating the API reference in ${PROJECT_BINARY_DIR}/docs/api"
      VERBATIM)
  endif()
endif()
