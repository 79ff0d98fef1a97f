# A tiny downstream project, to check that sph can be used the two ways README describes.
#   installed:      cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
#   add_subdirectory: cmake -S tests/consumer -B build-consumer -DSPH_CONSUMER_ADD_SUBDIRECTORY=ON
cmake_minimum_required(VERSION 3.20)
project(sph_consumer LANGUAGES CXX)

option(SPH_CONSUMER_ADD_SUBDIRECTORY "Use sph through add_subdirectory instead of find_package" OFF)
set(SPH_CONSUMER_SPH_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.."
  CACHE PATH "sph source tree for the add_subdirectory mode")

if(SPH_CONSUMER_ADD_SUBDIRECTORY)
  add_subdirectory(${SPH_CONSUMER_SPH_SOURCE_DIR} sph EXCLUDE_FROM_ALL)
else()
  find_package(sph 0.1 REQUIRED)
endif()

add_executable(app main.cpp)
target_link_libraries(app PRIVATE sph::sph)

enable_testing()
add_test(NAME app COMMAND app)
