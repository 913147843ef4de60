# Density fluctuations of centre counts on cubic grids (METHOD.md s.4.2): density_fluctuation.packlab.so.
packlab_add_plugin(density_fluctuation density_fluctuation.cpp)
