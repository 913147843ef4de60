# packlab: the headless executable. It links libpacklab_core.so (shared with the plugins it loads);
# installed, it finds it through RUNPATH $ORIGIN/../lib (CMAKE_INSTALL_RPATH, top-level).
#
# Rendering without a display (docs RENDERING.md): an OSMesa context + vtkGenericOpenGLRenderWindow.
# Debian's VTK loads GL through GLEW's GLX path, so our shim (libpacklab_glx_shim.so) must come
# FIRST among the shared libraries, then libOSMesa, then VTK, with --no-as-needed (this toolchain's
# default --as-needed would drop the shim, which nothing references by name). Check with
#   readelf -d build/headless/packlab | grep NEEDED
# Only this executable (and its tests) link OSMesa; the GUI never does.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersSources FiltersCore IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle)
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
  "-Wl,--no-as-needed" packlab_glx_shim ${PACKLAB_OSMESA_LIBRARY} ${VTK_LIBRARIES} packlab_core)
vtk_module_autoinit(TARGETS packlab_headless_backend MODULES ${VTK_LIBRARIES})

set(_packlab_sources main.cpp study_command.cpp engine_commands.cpp)
if(TARGET packlab_render)
  # The render subcommands and the run report use the shared pipelines of core/render.
  list(APPEND _packlab_sources render_command.cpp report.cpp study_figures.cpp study_report.cpp)
endif()
add_executable(packlab ${_packlab_sources})
# The shim by file name first: as a target CMake would order it after the static backend.
target_link_libraries(packlab PRIVATE
  "-Wl,--no-as-needed" "$<TARGET_FILE:packlab_glx_shim>" ${PACKLAB_OSMESA_LIBRARY}
  packlab_headless_backend packlab_core CLI11::CLI11)
add_dependencies(packlab packlab_glx_shim)
if(TARGET packlab_render)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(packlab PRIVATE packlab_render nlohmann_json::nlohmann_json)
  target_compile_definitions(packlab PRIVATE PACKLAB_HAVE_RENDER=1)
endif()
vtk_module_autoinit(TARGETS packlab MODULES ${VTK_LIBRARIES})
install(TARGETS packlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS packlab_glx_shim LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
