# packlab: the headless executable. It links libpacklab_core.so (shared with the plugins it loads);
# installed, it finds it through RUNPATH $ORIGIN/../lib (CMAKE_INSTALL_RPATH, top-level).
add_executable(packlab main.cpp)
target_link_libraries(packlab PRIVATE packlab_core CLI11::CLI11)
install(TARGETS packlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
