eta_test(eta_session_tests SOURCES session_test.cpp DEPS eta_session eta_dataset)

# The crash test forks and execs a separate writer process (a forked copy of a process whose
# OpenCV/TBB thread pool already ran is not safe to keep using), then SIGKILLs it.
add_executable(eta_session_crash_writer crash_writer.cpp)
target_link_libraries(eta_session_crash_writer PRIVATE eta_session eta_warnings)
eta_test(eta_session_crash_tests SOURCES crash_test.cpp DEPS eta_session)
add_dependencies(eta_session_crash_tests eta_session_crash_writer)
target_compile_definitions(eta_session_crash_tests PRIVATE
  ETA_SESSION_CRASH_WRITER="$<TARGET_FILE:eta_session_crash_writer>")
