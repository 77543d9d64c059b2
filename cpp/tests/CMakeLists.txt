# Test harness of the C++ kernel core (not shipped): a nanobind module
# `kernel_harness` that runs hic::kernel::step_core on numpy arrays, for
# tests/test_kernel_cpp.py. Configure with
#   cmake -S cpp/tests -B build -DCMAKE_BUILD_TYPE=Release \
#         -DPython_EXECUTABLE=$(which python) -DEIGEN_INCLUDE_DIR=<.../include/eigen3>
cmake_minimum_required(VERSION 3.18)
project(hic_kernel_harness LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

set(EIGEN_INCLUDE_DIR "" CACHE PATH "Directory that holds Eigen/ (e.g. cmeel.prefix/include/eigen3)")
if(NOT EXISTS "${EIGEN_INCLUDE_DIR}/Eigen/Eigenvalues")
  message(FATAL_ERROR "EIGEN_INCLUDE_DIR='${EIGEN_INCLUDE_DIR}' has no Eigen/Eigenvalues")
endif()

find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

set(KERNEL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/..")

# The kernel core: plain IEEE arithmetic in source order (no FMA contraction,
# no fast-math), so that it agrees with the numba kernel to rounding.
add_library(hic_kernel_core STATIC "${KERNEL_DIR}/kernel.cpp")
target_include_directories(hic_kernel_core PUBLIC "${KERNEL_DIR}")
target_include_directories(hic_kernel_core SYSTEM PRIVATE "${EIGEN_INCLUDE_DIR}")
target_compile_options(hic_kernel_core PRIVATE -O2 -ffp-contract=off -fno-fast-math -Wall -Wextra)

nanobind_add_module(kernel_harness NOMINSIZE kernel_harness.cpp)
target_link_libraries(kernel_harness PRIVATE hic_kernel_core)
target_compile_options(kernel_harness PRIVATE -O2 -ffp-contract=off)
