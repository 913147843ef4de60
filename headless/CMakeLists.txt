# packlab: the headless executable. It links libpacklab_core.so (shared with the plugins it loads);
# installed, it finds it through RUNPATH $ORIGIN/../lib (CMAKE_INSTALL_RPATH, top-level). What draws
# is in libpacklab_render_module.so, loaded on first use (below).
#
# Rendering without a display (docs RENDERING.md): an OSMesa context + vtkGenericOpenGLRenderWindow.
# Debian's VTK loads GL through GLEW's GLX path, so our shim (libpacklab_glx_shim.so) must come
# FIRST among the shared libraries, then libOSMesa, then VTK, with --no-as-needed (this toolchain's
# default --as-needed would drop the shim, which nothing references by name). Check with
#   readelf -d build/headless/libpacklab_render_module.so | grep NEEDED
# Only the rendering module (and the render tests) link OSMesa; the packlab executable and the GUI
# never do.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersSources FiltersCore IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle IOXML)
find_library(PACKLAB_OSMESA_LIBRARY NAMES OSMesa REQUIRED)
find_path(PACKLAB_OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)

# The interposing shim: glXGetProcAddress(ARB) -> OSMesaGetProcAddress while OSMesa is current;
# glewInit's no-GLX-display errors -> GLEW_OK (see glx_shim.c).
add_library(packlab_glx_shim SHARED glx_shim.c)
target_include_directories(packlab_glx_shim PRIVATE ${PACKLAB_OSMESA_INCLUDE_DIR})
target_link_libraries(packlab_glx_shim PRIVATE ${PACKLAB_OSMESA_LIBRARY} ${CMAKE_DL_LIBS})
set_target_properties(packlab_glx_shim PROPERTIES C_VISIBILITY_PRESET hidden)

# The offscreen canvas, shared by the executable and the render tests. Its link interface carries
# the required order: --no-as-needed, shim, OSMesa, then VTK.
add_library(packlab_headless_backend STATIC offscreen.cpp)
target_include_directories(packlab_headless_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PACKLAB_OSMESA_INCLUDE_DIR})
target_link_libraries(packlab_headless_backend PUBLIC
  "-Wl,--no-as-needed" packlab_glx_shim ${PACKLAB_OSMESA_LIBRARY} packlab_render ${VTK_LIBRARIES} packlab_core)
vtk_module_autoinit(TARGETS packlab_headless_backend MODULES ${VTK_LIBRARIES})

# The rendering module (render_module.hpp): everything that draws, with the shim, OSMesa and VTK
# linked into it in the required order, so that the packlab executable links none of them and a
# run that draws nothing never loads them (RSS: ~80 MB less). packlab dlopens it on first use,
# beside itself (build tree) or from <libdir>/packlab (install). Check the order with
#   readelf -d build/headless/libpacklab_render_module.so | grep NEEDED
set(PACKLAB_RENDER_MODULE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/packlab")
file(RELATIVE_PATH _packlab_module_from_bindir "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}"
     "${CMAKE_INSTALL_PREFIX}/${PACKLAB_RENDER_MODULE_INSTALL_DIR}")
if(TARGET packlab_render)
  find_package(nlohmann_json REQUIRED)
  add_library(packlab_render_module MODULE
    render_module_entry.cpp render_command.cpp report.cpp study_figures.cpp study_report.cpp)
  # The shim by file name first: as a target CMake would order it after the static backend.
  target_link_libraries(packlab_render_module PRIVATE
    "-Wl,--no-as-needed" "$<TARGET_FILE:packlab_glx_shim>" ${PACKLAB_OSMESA_LIBRARY}
    packlab_headless_backend packlab_render packlab_core nlohmann_json::nlohmann_json)
  add_dependencies(packlab_render_module packlab_glx_shim)
  target_compile_definitions(packlab_render_module PRIVATE PACKLAB_RENDER_MODULE_VERSION="${PROJECT_VERSION}")
  # Installed, libpacklab_core and the shim are one folder up.
  set_target_properties(packlab_render_module PROPERTIES INSTALL_RPATH "$ORIGIN/..")
  vtk_module_autoinit(TARGETS packlab_render_module MODULES ${VTK_LIBRARIES})
  install(TARGETS packlab_render_module LIBRARY DESTINATION ${PACKLAB_RENDER_MODULE_INSTALL_DIR})
endif()

set(_packlab_sources main.cpp study_command.cpp engine_commands.cpp vtk_output.cpp)
if(TARGET packlab_render)
  list(APPEND _packlab_sources render_cli.cpp render_module_loader.cpp convert_command.cpp)
endif()
add_executable(packlab ${_packlab_sources})
target_link_libraries(packlab PRIVATE packlab_core CLI11::CLI11 ${CMAKE_DL_LIBS})
if(TARGET packlab_render)
  # The module is part of packlab: building packlab builds it (tests depend on packlab alone).
  add_dependencies(packlab packlab_render_module)
  target_compile_definitions(packlab PRIVATE PACKLAB_HAVE_RENDER=1
    PACKLAB_RENDER_MODULE_VERSION="${PROJECT_VERSION}"
    PACKLAB_RENDER_MODULE_FROM_BINDIR="${_packlab_module_from_bindir}")
endif()
install(TARGETS packlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS packlab_glx_shim LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
