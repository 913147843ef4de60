// For plugin authors: PACKLAB_PLUGIN writes the C entry point; register components in a function
// void my_register(packlab::Registry&). See plugins/examples/.
#pragma once
#include <cstdio>
#include <exception>

#include "packlab/plugin_abi.h"
#include "packlab/registry.hpp"

#define PACKLAB_STRINGIFY2(x) #x
#define PACKLAB_STRINGIFY(x) PACKLAB_STRINGIFY2(x)

// What must match between host and plugin for C++ objects to cross: compiler family and major
// version, the standard library's string ABI, and the size of double.
#if defined(__clang__)
#define PACKLAB_COMPILER_TAG "clang-" PACKLAB_STRINGIFY(__clang_major__)
#elif defined(__GNUC__)
#define PACKLAB_COMPILER_TAG "gcc-" PACKLAB_STRINGIFY(__GNUC__)
#else
#define PACKLAB_COMPILER_TAG "unknown"
#endif
#if defined(_GLIBCXX_USE_CXX11_ABI)
#define PACKLAB_STDLIB_TAG "libstdc++-cxx11abi" PACKLAB_STRINGIFY(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define PACKLAB_STDLIB_TAG "libc++"
#else
#define PACKLAB_STDLIB_TAG "unknown-stdlib"
#endif
#ifndef PACKLAB_BUILD_TAG
#define PACKLAB_BUILD_TAG PACKLAB_COMPILER_TAG "/" PACKLAB_STDLIB_TAG "/double" PACKLAB_STRINGIFY(__SIZEOF_DOUBLE__)
#endif

// PACKLAB_PLUGIN("my.id", "1.0.0", "one-line summary", my_register)
#define PACKLAB_PLUGIN(ID, VERSION, SUMMARY, REGISTER)                                                     \
    static int packlab_plugin_register_(packlab_registry* registry, char* error, size_t error_size) {     \
        try {                                                                                              \
            REGISTER(*reinterpret_cast<packlab::Registry*>(registry));                                     \
            return 0;                                                                                      \
        } catch (const std::exception& e) {                                                                \
            std::snprintf(error, error_size, "%s", e.what());                                              \
        } catch (...) {                                                                                    \
            std::snprintf(error, error_size, "unknown exception");                                         \
        }                                                                                                  \
        return 1;                                                                                          \
    }                                                                                                      \
    extern "C" __attribute__((visibility("default"))) const packlab_plugin_info* packlab_plugin_query(void) { \
        static const packlab_plugin_info info = {PACKLAB_PLUGIN_ABI_VERSION, sizeof(packlab_plugin_info),  \
                                                 PACKLAB_API_MAJOR,          PACKLAB_API_MINOR,            \
                                                 PACKLAB_BUILD_TAG,          ID,                           \
                                                 VERSION,                    SUMMARY,                      \
                                                 &packlab_plugin_register_};                               \
        return &info;                                                                                      \
    }
