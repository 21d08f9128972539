cmake_minimum_required(VERSION 3.22)
project(youbot LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(mujoco CONFIG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian ships OpenCVConfig.cmake only with the libopencv-dev meta package (every
# module); we install just core, imgproc and imgcodecs and import them by hand.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  find_path(OpenCV_INCLUDE_DIRS opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_LIBS)
  foreach(module core imgproc imgcodecs)
    find_library(OpenCV_${module}_LIBRARY opencv_${module} REQUIRED)
    add_library(opencv_${module} SHARED IMPORTED)
    set_target_properties(opencv_${module} PROPERTIES
      IMPORTED_LOCATION ${OpenCV_${module}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIRS})
    list(APPEND OpenCV_LIBS opencv_${module})
  endforeach()
  message(STATUS "OpenCV: core, imgproc, imgcodecs from ${OpenCV_INCLUDE_DIRS}")
endif()
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(GTest REQUIRED)

enable_testing()

add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(sim)
add_subdirectory(clients)
add_subdirectory(tests)
