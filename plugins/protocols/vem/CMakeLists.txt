# The void expansion method (METHOD.md s.3) as a protocol plugin: vem.packlab.so.
packlab_add_plugin(vem vem.cpp vem_checkpoint.cpp)
