# Sanitizer and fuzzing builds of the project's own code (third-party libraries stay as Debian
# ships them). Included by the top-level CMakeLists.txt after eta_warnings exists: every project
# library, test and executable links eta_warnings, so the flags reach exactly our code.
#
#   ETA_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer, any error aborts the test
#                    (scripts/test builds this into build-asan/ and runs the unit tests there).
#   ETA_FUZZ=ON      clang only: libFuzzer targets under tests/fuzz (build-fuzz/, scripts/fuzz),
#                    project code instrumented for coverage + ASan + UBSan.
option(ETA_SANITIZE "Build project code with ASan + UBSan" OFF)
option(ETA_FUZZ "Build the libFuzzer targets (clang only; implies ASan + UBSan)" OFF)

set(ETA_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=undefined)
if(ETA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ETA_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14; got "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  target_compile_options(eta_warnings INTERFACE ${ETA_SANITIZER_FLAGS} -fsanitize=fuzzer-no-link
                                                -gline-tables-only)
  target_link_options(eta_warnings INTERFACE -fsanitize=address,undefined)
elseif(ETA_SANITIZE)
  target_compile_options(eta_warnings INTERFACE ${ETA_SANITIZER_FLAGS})
  target_link_options(eta_warnings INTERFACE -fsanitize=address,undefined)
endif()
