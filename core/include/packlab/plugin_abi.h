/* The plugin ABI: the one C entry point every *.packlab.so exports. The first fields of
   packlab_plugin_info never move, so a host can read and refuse any plugin safely. */
#ifndef PACKLAB_PLUGIN_ABI_H
#define PACKLAB_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped when the layout of packlab_plugin_info changes. */
#define PACKLAB_PLUGIN_ABI_VERSION 1u
/* The C++ component API: a major change breaks plugins, a minor one adds to it. */
#define PACKLAB_API_MAJOR 2u  /* 1: Protocol::export_to and import_from (new virtuals);
                                 2: ResultSeries::plot (PlotHints: the Result layout changed) */
#define PACKLAB_API_MINOR 2u  /* 2.1: ProtocolContext::progress_log (a field at the end);
                                 2.2: ProtocolContext::kept (a field at the end) */

#define PACKLAB_PLUGIN_QUERY_SYMBOL "packlab_plugin_query"

/* Opaque to C: the host's packlab::Registry. */
typedef struct packlab_registry packlab_registry;

typedef struct packlab_plugin_info {
    uint32_t abi_version;  /* PACKLAB_PLUGIN_ABI_VERSION the plugin was built with */
    uint32_t struct_size;  /* sizeof(packlab_plugin_info) the plugin was built with */
    uint32_t api_major;
    uint32_t api_minor;
    const char* build_tag; /* compiler, C++ standard-library ABI, sizeof(double): see PACKLAB_BUILD_TAG */
    const char* id;        /* unique plugin id, e.g. "packlab.vem" */
    const char* version;   /* the plugin's own version, e.g. "1.0.0" */
    const char* summary;   /* one line */
    /* Registers the plugin's components. Returns 0 on success; otherwise writes a message of at
       most error_size bytes (NUL included) into error and returns non-zero. Never throws. */
    int (*register_components)(packlab_registry* registry, char* error, size_t error_size);
} packlab_plugin_info;

typedef const packlab_plugin_info* (*packlab_plugin_query_fn)(void);

#ifdef __cplusplus
}
#endif

#endif
