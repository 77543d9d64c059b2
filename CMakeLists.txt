# The compiled control step, hic._core (cpp/): built by scikit-build-core.
#
# Pinocchio is used header-only: the headers come from the `libpinocchio`
# wheel in the build environment (with Eigen from `cmeel-eigen` and Boost
# from `cmeel-boost`); the module rebuilds the robot's model itself, so it
# links no Pinocchio library and does not depend on the installed pin's ABI.
cmake_minimum_required(VERSION 3.18...3.31)
project(hic LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)

# Where pip installed the header-only dependencies of the build.
function(hic_locate out distribution relative)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
            "from importlib.metadata import distribution; print(distribution('${distribution}').locate_file('${relative}'))"
    OUTPUT_VARIABLE located OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  if(NOT EXISTS "${located}")
    message(FATAL_ERROR "hic: ${distribution} does not provide ${relative} (looked at ${located})")
  endif()
  set(${out} "${located}" PARENT_SCOPE)
endfunction()
hic_locate(HIC_PINOCCHIO_INCLUDE libpinocchio cmeel.prefix/include/pinocchio/multibody.hpp)
get_filename_component(HIC_PINOCCHIO_INCLUDE "${HIC_PINOCCHIO_INCLUDE}" DIRECTORY)
get_filename_component(HIC_PINOCCHIO_INCLUDE "${HIC_PINOCCHIO_INCLUDE}" DIRECTORY)
hic_locate(HIC_EIGEN_INCLUDE cmeel-eigen cmeel.prefix/include/eigen3)
hic_locate(HIC_BOOST_INCLUDE cmeel-boost cmeel.prefix/include/boost)
get_filename_component(HIC_BOOST_INCLUDE "${HIC_BOOST_INCLUDE}" DIRECTORY)

nanobind_add_module(_core NOMINSIZE cpp/module.cpp cpp/model.cpp cpp/kernel.cpp
  cpp/plant.cpp cpp/plant_bindings.cpp)
target_include_directories(_core SYSTEM PRIVATE
  "${HIC_PINOCCHIO_INCLUDE}" "${HIC_EIGEN_INCLUDE}" "${HIC_BOOST_INCLUDE}")
# Pinocchio's joint variant needs Boost.MPL's larger lists (as its CMake config sets).
target_compile_definitions(_core PRIVATE
  BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30
  BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS BOOST_FUSION_INVOKE_MAX_ARITY=12)
# The same arithmetic as the Python reference, in the same order: no fused
# multiply-adds, no fast-math.
set(HIC_OPTIMIZATION -O3 -ffp-contract=off -fno-math-errno)
target_compile_options(_core PRIVATE ${HIC_OPTIMIZATION} -Wno-deprecated-declarations)
list(JOIN HIC_OPTIMIZATION " " HIC_OPTIMIZATION_TEXT)
target_compile_definitions(_core PRIVATE HIC_OPTIMIZATION="${HIC_OPTIMIZATION_TEXT}")

install(TARGETS _core LIBRARY DESTINATION hic)
# The shipped robots (robots/) are the package hic.robot_files.
install(DIRECTORY robots/ DESTINATION hic/robot_files
  FILES_MATCHING PATTERN "__init__.py" PATTERN "*.urdf" PATTERN "*.md")
