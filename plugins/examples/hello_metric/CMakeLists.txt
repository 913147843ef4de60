cmake_minimum_required(VERSION 3.25)
project(hello_metric LANGUAGES CXX)
find_package(packlab 0.1 REQUIRED)
packlab_add_plugin(hello_metric hello_metric.cpp)
