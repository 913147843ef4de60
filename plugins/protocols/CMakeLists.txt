# Protocol plugins.
add_subdirectory(vem)
