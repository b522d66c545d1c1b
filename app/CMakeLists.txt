# The `eta` executable: main, the strict flag reader, and one file per subcommand.
file(GLOB ETA_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(eta ${ETA_APP_SOURCES})
get_property(eta_all_libraries GLOBAL PROPERTY ETA_LIBRARIES)
target_link_libraries(eta PRIVATE ${eta_all_libraries} eta_warnings Threads::Threads)
# The binary lives at build/eta, as the README promises.
set_target_properties(eta PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
