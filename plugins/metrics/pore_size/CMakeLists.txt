# Torquato's pore-size distribution by Monte Carlo (METHOD.md s.4.1) as a metric plugin: pore_size.packlab.so.
packlab_add_plugin(pore_size pore_size.cpp)
