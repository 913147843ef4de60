# packlab: the headless executable.
add_executable(packlab main.cpp)
target_link_libraries(packlab PRIVATE packlab_core CLI11::CLI11)
install(TARGETS packlab RUNTIME DESTINATION bin)
