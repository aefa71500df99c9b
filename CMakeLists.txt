cmake_minimum_required(VERSION 3.18)
project(lumen_cpp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LUMEN_BUILD_TESTS "Build the C++ unit tests (GoogleTest, ctest)" OFF)
option(LUMEN_BUILD_PYTHON "Build the pybind11 module lumen_cpp._core" ON)
option(LUMEN_NATIVE "Compile the core for this machine's CPU (-march=native: AVX2, FMA, AVX-512 where present)" ON)

# --- required system libraries (Debian package names in the messages) -------------------------
function(lumen_require found pkg what)
  if(NOT ${found})
    message(FATAL_ERROR "lumen_cpp needs ${what}: install the Debian package '${pkg}' "
                        "(apt-get install ${pkg}), or run scripts/setup.sh")
  endif()
endfunction()

# Embree 4 (Debian 13) or Embree 3.13 (Debian 12); every Embree call lives in shadow_rays.cpp.
find_package(embree 4 QUIET)
if(embree_FOUND)
  set(LUMEN_EMBREE_MAJOR 4)
else()
  find_package(embree 3 QUIET)
  if(embree_FOUND)
    set(LUMEN_EMBREE_MAJOR 3)
  endif()
endif()
lumen_require(embree_FOUND libembree-dev "Embree (ray tracing kernels)")
find_package(glm QUIET)
lumen_require(glm_FOUND libglm-dev "GLM (vector math)")
find_package(nlohmann_json 3 QUIET)
lumen_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann/json (scene files)")
find_package(tinyobjloader QUIET)
lumen_require(tinyobjloader_FOUND libtinyobjloader-dev "tinyobjloader (OBJ meshes)")
# Debian builds tinygltf as a shared library (README.Debian), with its JSON and stb_image inside:
# linking it defines no symbol of ours twice, and no TINYGLTF_IMPLEMENTATION is needed.
find_package(TinyGLTF QUIET)
lumen_require(TinyGLTF_FOUND libtinygltf-dev "tinygltf (glTF 2.0 scenes)")
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb)
find_library(STB_LIBRARY stb)
if(STB_INCLUDE_DIR AND STB_LIBRARY)
  set(STB_FOUND TRUE)
endif()
lumen_require(STB_FOUND libstb-dev "stb (PNG output)")
find_package(OpenEXR CONFIG QUIET)  # 3.1 on Debian 12; the C++ API (Imf::OutputFile) is stable
lumen_require(OpenEXR_FOUND libopenexr-dev "OpenEXR (EXR output)")
find_package(Threads REQUIRED)
find_package(TBB CONFIG QUIET)
lumen_require(TBB_FOUND libtbb-dev "oneTBB (the worker threads)")
message(STATUS "lumen_cpp: Embree ${embree_VERSION} (API ${LUMEN_EMBREE_MAJOR}), OpenEXR ${OpenEXR_VERSION}")

# --- the core library: knows nothing of Python -------------------------------------------------
add_library(lumen_core STATIC
  cpp/lumen/ball_shadows.cpp
  cpp/lumen/batched_lighting.cpp
  cpp/lumen/brdf.cpp
  cpp/lumen/camera.cpp
  cpp/lumen/error_budget.cpp
  cpp/lumen/gltf_loader.cpp
  cpp/lumen/hull_faces.cpp
  cpp/lumen/image_io.cpp
  cpp/lumen/json_reader.cpp
  cpp/lumen/light_loader.cpp
  cpp/lumen/lights/area_light.cpp
  cpp/lumen/lights/ies_profile.cpp
  cpp/lumen/material_loader.cpp
  cpp/lumen/mesh.cpp
  cpp/lumen/mesh_topology.cpp
  cpp/lumen/parallel.cpp
  cpp/lumen/pixel_buffer.cpp
  cpp/lumen/planar_occluders.cpp
  cpp/lumen/obj_loader.cpp
  cpp/lumen/own_ball.cpp
  cpp/lumen/primitives.cpp
  cpp/lumen/rasterizer.cpp
  cpp/lumen/renderer.cpp
  cpp/lumen/sample_pattern.cpp
  cpp/lumen/scene_loader.cpp
  cpp/lumen/shading.cpp
  cpp/lumen/shadow_rays.cpp
  cpp/lumen/spectral/sampling.cpp
  cpp/lumen/spectral/tables.cpp
  cpp/lumen/surface_reconstruction.cpp
  cpp/lumen/texture.cpp
  cpp/lumen/tone_map.cpp
  cpp/lumen/transform.cpp
  cpp/lumen/vertex_stage.cpp
)
target_include_directories(lumen_core PUBLIC cpp PRIVATE ${STB_INCLUDE_DIR})
target_compile_definitions(lumen_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL
                           PRIVATE LUMEN_EMBREE_MAJOR=${LUMEN_EMBREE_MAJOR})
target_link_libraries(lumen_core PUBLIC glm::glm Threads::Threads TBB::tbb
                      PRIVATE embree nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader
                              TinyGLTF::TinyGLTF OpenEXR::OpenEXR ${STB_LIBRARY})
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lumen_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
  # The images do not depend on the instruction set: no fused multiply-adds contracted from
  # separate operations. -fno-math-errno and -fno-trapping-math change no value: sqrt becomes
  # one instruction and a division under a condition can be vectorised (nothing reads FP traps).
  target_compile_options(lumen_core PRIVATE -ffp-contract=off -fno-math-errno -fno-trapping-math)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native LUMEN_HAS_MARCH_NATIVE)
  if(LUMEN_NATIVE AND LUMEN_HAS_MARCH_NATIVE)
    target_compile_options(lumen_core PRIVATE -march=native)
  endif()
endif()

# --- the binary --------------------------------------------------------------------------------
find_package(CLI11 QUIET)
lumen_require(CLI11_FOUND libcli11-dev "CLI11 (command line of the lumen binary)")
add_executable(lumen cpp/main.cpp)
target_link_libraries(lumen PRIVATE lumen_core CLI11::CLI11)

# --- the Python module -------------------------------------------------------------------------
if(LUMEN_BUILD_PYTHON AND SKBUILD)
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE cpp/bindings.cpp)
  target_link_libraries(_core PRIVATE lumen_core)
  install(TARGETS _core DESTINATION lumen_cpp)
  install(TARGETS lumen DESTINATION ${SKBUILD_SCRIPTS_DIR})
else()
  install(TARGETS lumen DESTINATION bin)
endif()

# --- tests -------------------------------------------------------------------------------------
if(LUMEN_BUILD_TESTS)
  enable_testing()
  find_package(GTest QUIET)
  lumen_require(GTest_FOUND libgtest-dev "GoogleTest (C++ unit tests)")
  file(GLOB LUMEN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  add_executable(lumen_tests ${LUMEN_TEST_SOURCES})
  target_link_libraries(lumen_tests PRIVATE lumen_core GTest::gtest GTest::gtest_main OpenEXR::OpenEXR ${STB_LIBRARY})
  target_include_directories(lumen_tests PRIVATE ${STB_INCLUDE_DIR})
  target_compile_definitions(lumen_tests PRIVATE
    LUMEN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" LUMEN_BINARY="$<TARGET_FILE:lumen>")
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    # The tests' own references round as the core does, whatever flags the build is given
    # (CXXFLAGS=-march=haswell contracted them into fused multiply-adds: two tests failed).
    target_compile_options(lumen_tests PRIVATE -ffp-contract=off)
  endif()
  include(GoogleTest)
  gtest_discover_tests(lumen_tests DISCOVERY_TIMEOUT 60)
endif()

# --- sanitizers and fuzzing (tests/fuzz/README.md) ----------------------------------------------
# LUMEN_SANITIZE: the core, the binary and the C++ tests with AddressSanitizer (LeakSanitizer
# included) and UndefinedBehaviorSanitizer; any UB report aborts. GCC or Clang. Meant for the
# C++ tests (-DLUMEN_BUILD_TESTS=ON -DLUMEN_BUILD_PYTHON=OFF): a sanitized Python module needs
# the ASan runtime preloaded (LD_PRELOAD=$(g++ -print-file-name=libasan.so)).
# LUMEN_FUZZ: the libFuzzer target fuzz_scene (tests/fuzz/fuzz_scene.cpp), Clang only; the core
# is built with coverage instrumentation and ASan + UBSan.
option(LUMEN_SANITIZE "Build lumen_core and lumen_tests with ASan + UBSan" OFF)
option(LUMEN_FUZZ "Build the libFuzzer target fuzz_scene (Clang only)" OFF)
if(LUMEN_SANITIZE OR LUMEN_FUZZ)
  # float-cast-overflow (a float → int conversion out of range, e.g. int(NaN)) is part of
  # "undefined" in Clang but not in GCC: asked for explicitly.
  set(LUMEN_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                            -fno-sanitize-recover=undefined,float-cast-overflow -g)
  target_compile_options(lumen_core PRIVATE ${LUMEN_SANITIZER_FLAGS})
  target_compile_options(lumen PRIVATE ${LUMEN_SANITIZER_FLAGS})
  # PUBLIC: whatever links the instrumented core (lumen, lumen_tests, _core) links the runtimes.
  target_link_options(lumen_core PUBLIC -fsanitize=address,undefined)
  if(TARGET lumen_tests)
    target_compile_options(lumen_tests PRIVATE ${LUMEN_SANITIZER_FLAGS})
  endif()
  if(TARGET _core)
    message(WARNING "lumen_cpp: the sanitized Python module needs the ASan runtime preloaded "
                    "(LD_PRELOAD); build it with -DLUMEN_BUILD_PYTHON=OFF unless that is meant")
  endif()
endif()
if(LUMEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LUMEN_FUZZ needs Clang (libFuzzer): apt-get install clang libclang-rt-14-dev, "
                        "then CC=clang CXX=clang++ cmake ... -DLUMEN_FUZZ=ON")
  endif()
  # Coverage feedback from the core too, not only from the target.
  target_compile_options(lumen_core PRIVATE -fsanitize=fuzzer-no-link)
  add_executable(fuzz_scene tests/fuzz/fuzz_scene.cpp)
  target_link_libraries(fuzz_scene PRIVATE lumen_core)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined -g)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
