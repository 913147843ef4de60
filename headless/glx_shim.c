/* glx_shim: makes Debian's GLX-only VTK (through GLEW) load its GL entry points from OSMesa.
 *
 * VTK 9.1 on Debian loads GL through the system GLEW (GLX build), which asks glXGetProcAddressARB;
 * under glvnd that hands out dispatch stubs that know nothing of an OSMesa context, so GLEW fails
 * ("Missing GL version") and VTK crashes or draws nothing. This library is linked FIRST into the
 * packlab executable (see headless/CMakeLists.txt and docs RENDERING.md), so its definitions win:
 *  - glXGetProcAddressARB / glXGetProcAddress return OSMesaGetProcAddress(name) while an OSMesa
 *    context is current, and forward to the next definition (libGLX) otherwise;
 *  - glewInit calls the real one and, while OSMesa is current, maps GLEW's "no GLX display" errors
 *    (3 and 4) to GLEW_OK: the GL function pointers are loaded by the time GLEW looks for GLX.
 * Outside an OSMesa context everything behaves exactly as without the shim. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <stddef.h>
#include <string.h>

typedef void (*packlab_gl_proc)(void);
typedef packlab_gl_proc (*packlab_get_proc_fn)(const unsigned char*);
typedef unsigned int (*packlab_glew_init_fn)(void);

/* GLEW's codes (GL/glew.h): GLEW_OK 0, GLEW_ERROR_NO_GLX_DISPLAY 4; 3 is GLX 1.2-only. */
enum { packlab_glew_ok = 0, packlab_glew_glx_version_11_only = 3, packlab_glew_no_glx_display = 4 };

#define PACKLAB_SHIM_EXPORT __attribute__((visibility("default")))

/* dlsym returns an object pointer; ISO C has no cast from it to a function pointer. */
static void* next_symbol(const char* name) { return dlsym(RTLD_NEXT, name); }

static packlab_gl_proc lookup(const char* which, const unsigned char* name) {
    if (OSMesaGetCurrentContext() != NULL) return (packlab_gl_proc)OSMesaGetProcAddress((const char*)name);
    void* sym = next_symbol(which);
    packlab_get_proc_fn next = NULL;
    memcpy(&next, &sym, sizeof next);
    return next != NULL ? next(name) : NULL;
}

PACKLAB_SHIM_EXPORT packlab_gl_proc glXGetProcAddressARB(const unsigned char* name) {
    return lookup("glXGetProcAddressARB", name);
}

PACKLAB_SHIM_EXPORT packlab_gl_proc glXGetProcAddress(const unsigned char* name) {
    return lookup("glXGetProcAddress", name);
}

PACKLAB_SHIM_EXPORT unsigned int glewInit(void) {
    void* sym = next_symbol("glewInit");
    packlab_glew_init_fn real = NULL;
    memcpy(&real, &sym, sizeof real);
    if (real == NULL) return packlab_glew_no_glx_display;
    const unsigned int rc = real();
    if (OSMesaGetCurrentContext() != NULL &&
        (rc == packlab_glew_glx_version_11_only || rc == packlab_glew_no_glx_display))
        return packlab_glew_ok;
    return rc;
}

/* A symbol the executable references, so that no linker drops the shim. */
PACKLAB_SHIM_EXPORT int packlab_glx_shim_present(void) { return 1; }
