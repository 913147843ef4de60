# Coordination numbers and overlaps of one species (issue 4): coordination.packlab.so, a wrapper
# around the core's packlab::coordination() that the VEM stop criterion uses too.
packlab_add_plugin(coordination coordination.cpp)
