# Fuzz entry points for every parser of outside input (entry_points.hpp). The normal build replays
# the seed corpora and regression inputs (eta_fuzz_regression_tests); ETA_FUZZ=ON (clang, see
# cmake/sanitizers.cmake and scripts/fuzz) adds one libFuzzer executable fuzz_<target> each.
add_library(eta_fuzz_entry STATIC entry_points.cpp)
target_include_directories(eta_fuzz_entry PUBLIC ${ETA_SOURCE_ROOT})
target_link_libraries(eta_fuzz_entry PUBLIC eta_dataset eta_session eta_assets eta_assess
                      eta_explore PRIVATE eta_warnings nlohmann_json::nlohmann_json)
if(ETA_FUZZ)
  # clang 14 cannot compile the full libtorch headers in C++20 mode (c10::IValue in a constexpr
  # std::vector), so the fuzz build takes only the state-dict reader, which needs just libtorch's
  # zip container, and leaves out eta_gnet/eta_loop: the loop_settings target then fuzzes the
  # assess and viewpoint sections; LoopSettingsFromJson itself runs in the regression replay.
  add_library(eta_fuzz_state_dict STATIC ${ETA_SOURCE_ROOT}/engine/gnet/state_dict.cpp)
  target_include_directories(eta_fuzz_state_dict PUBLIC ${ETA_SOURCE_ROOT})
  target_link_libraries(eta_fuzz_state_dict PUBLIC eta_core PRIVATE eta_torch eta_warnings)
  target_link_libraries(eta_fuzz_entry PUBLIC eta_fuzz_state_dict)
else()
  target_link_libraries(eta_fuzz_entry PUBLIC eta_gnet eta_loop)
  target_compile_definitions(eta_fuzz_entry PRIVATE ETA_FUZZ_WITH_LOOP=1)
endif()

eta_test(eta_fuzz_regression_tests SOURCES regression_test.cpp DEPS eta_fuzz_entry)
target_compile_definitions(eta_fuzz_regression_tests PRIVATE
  ETA_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

set(ETA_FUZZ_TARGETS cornell_rectangles jacquard_grasps depth_image session_manifest session_step
    session_candidates catalogue mesh state_dict loop_settings)
if(ETA_FUZZ)
  foreach(target ${ETA_FUZZ_TARGETS})
    add_executable(fuzz_${target} fuzz_main.cpp)
    target_link_libraries(fuzz_${target} PRIVATE eta_fuzz_entry eta_warnings)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${target} PRIVATE ETA_FUZZ_TARGET="${target}")
  endforeach()
  add_custom_target(eta_fuzzers)
  list(TRANSFORM ETA_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE fuzz_executables)
  add_dependencies(eta_fuzzers ${fuzz_executables})
endif()

# Writes the binary seeds (not run by the tests; see make_seeds.cpp).
if(NOT ETA_FUZZ)
  add_executable(eta_fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(eta_fuzz_make_seeds PRIVATE eta_fuzz_entry eta_gnet eta_loop eta_warnings)
endif()
