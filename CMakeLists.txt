cmake_minimum_required(VERSION 3.22)
project(quietstep VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(QUIETSTEP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(QUIETSTEP_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Visualisation (src/quietstep/viz): headless EGL rendering, GLFW window.
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(glfw3 3.3 REQUIRED)

# Where the model and config files live; compiled in as defaults so the binary
# runs from any working directory of a checkout.
set(QUIETSTEP_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# Warnings for our own targets only.
add_library(quietstep_warnings INTERFACE)
target_compile_options(quietstep_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)

# One library per folder of src/quietstep; each declares what it depends on.
add_subdirectory(src/quietstep/common)
add_subdirectory(src/quietstep/qp)
add_subdirectory(src/quietstep/model)
add_subdirectory(src/quietstep/gait)
add_subdirectory(src/quietstep/planning)
add_subdirectory(src/quietstep/perception)
add_subdirectory(src/quietstep/estimation)
add_subdirectory(src/quietstep/safety)
add_subdirectory(src/quietstep/mpc)
add_subdirectory(src/quietstep/wbc)
add_subdirectory(src/quietstep/robot)
add_subdirectory(src/quietstep/robot/go1)
add_subdirectory(src/quietstep/behavior)
add_subdirectory(src/quietstep/control)
add_subdirectory(src/quietstep/viz)
add_subdirectory(src/quietstep/sim)
add_subdirectory(src/quietstep/experiments)
add_subdirectory(src/quietstep/hardware)
add_subdirectory(apps)

if(QUIETSTEP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(QUIETSTEP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
