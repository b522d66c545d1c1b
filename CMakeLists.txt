cmake_minimum_required(VERSION 3.22)
project(eta_workbench LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(ETA_BUILD_TESTS "Build the test suite" ON)

# Warning flags apply to project targets only (not to third-party headers, which are SYSTEM).
add_library(eta_warnings INTERFACE)
target_compile_options(eta_warnings INTERFACE -Wall -Wextra)
include(cmake/sanitizers.cmake)  # ETA_SANITIZE (ASan + UBSan), ETA_FUZZ (libFuzzer targets)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo dnn)
find_package(nlohmann_json 3 REQUIRED)
find_package(Torch REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(Bullet REQUIRED)  # module mode: Debian's CONFIG package is broken
find_package(assimp REQUIRED)

# OpenCV and Torch headers are third-party: never warn on them.
add_library(eta_opencv INTERFACE)
target_include_directories(eta_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(eta_opencv INTERFACE ${OpenCV_LIBS})
add_library(eta_torch INTERFACE)
target_include_directories(eta_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
target_link_libraries(eta_torch INTERFACE ${TORCH_LIBRARIES})
add_library(eta_bullet INTERFACE)
target_include_directories(eta_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_libraries(eta_bullet INTERFACE ${BULLET_LIBRARIES})

# Source directory root is the include root: #include "engine/geometry/camera.hpp".
set(ETA_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

# eta_library(NAME SOURCES ... DEPS ...): a static project library rooted at the source tree.
function(eta_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${ETA_SOURCE_ROOT})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE eta_warnings ${ARG_PRIVATE_DEPS})
  set_property(GLOBAL APPEND PROPERTY ETA_LIBRARIES ${name})
endfunction()

# eta_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with CTest.
function(eta_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main eta_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "ETA_SHARED_DIR=${ETA_SOURCE_ROOT}/../shared" LABELS "${ARG_LABELS}")
endfunction()

# Adds every listed sub-directory that has a CMakeLists.txt (components land independently).
# ETA_SKIP_COMPONENTS (a list of directory names) leaves components out, e.g. while one is mid-edit.
set(ETA_SKIP_COMPONENTS "" CACHE STRING "Component directories to leave out of the build")
macro(eta_add_components)
  foreach(component ${ARGN})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt
       AND NOT component IN_LIST ETA_SKIP_COMPONENTS)
      add_subdirectory(${component})
    endif()
  endforeach()
endmacro()

add_subdirectory(engine)
add_subdirectory(sim)
add_subdirectory(ui)
add_subdirectory(app)
if(ETA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
