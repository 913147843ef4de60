# packlab_render: the VTK pipelines shared by both front ends (slice view, panels, 3D view, charts)
# and the results reader. No OSMesa, no Qt, no window system: callers supply the render window
# (headless/: OSMesa + vtkGenericOpenGLRenderWindow; gui/: QVTKOpenGLNativeWidget).
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersSources IOImage IOXML
  RenderingCore RenderingOpenGL2 RenderingAnnotation RenderingFreeType
  RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D)
find_package(nlohmann_json REQUIRED)

add_library(packlab_render STATIC
  src/style.cpp
  src/image_file.cpp
  src/slice_view.cpp
  src/slice_figure.cpp
  src/vector_figure.cpp
  src/view3d.cpp
  src/chart.cpp
  src/study_charts.cpp
  src/results_reader.cpp
  src/particle_values.cpp
  src/vtp_file.cpp
)
set_target_properties(packlab_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(packlab_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(packlab_render
  PUBLIC packlab_core
    VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
    VTK::RenderingAnnotation VTK::RenderingFreeType VTK::RenderingContext2D
    VTK::RenderingContextOpenGL2 VTK::ChartsCore VTK::ViewsContext2D
  PRIVATE VTK::CommonColor VTK::FiltersSources VTK::IOImage VTK::IOXML nlohmann_json::nlohmann_json ZLIB::ZLIB)
# Object factories (OpenGL2 overrides of vtkRenderer, vtkActor, ...; FreeType text; context 2D)
# are registered by every translation unit here that includes a module header.
vtk_module_autoinit(TARGETS packlab_render MODULES
  VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingContextOpenGL2
  VTK::RenderingContext2D VTK::ChartsCore VTK::ViewsContext2D)
add_library(packlab::render ALIAS packlab_render)

# Tests of the pipelines that need no GL context (label render). Registered here, in this
# directory, so that tests/CMakeLists.txt stays untouched.
if(PACKLAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(test_render_pipelines ${PROJECT_SOURCE_DIR}/tests/render/test_render_pipelines.cpp)
  target_link_libraries(test_render_pipelines PRIVATE packlab_render packlab_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_render_pipelines PRIVATE
    PACKLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PACKLAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_render_pipelines
    PROPERTIES LABELS render ENVIRONMENT "OMP_WAIT_POLICY=passive" ENVIRONMENT_MODIFICATION "DISPLAY=unset:"
    DISCOVERY_TIMEOUT 60)

  # Pixel tests through the headless OSMesa canvas (headless/offscreen.hpp, target
  # packlab_headless_backend, defined later in headless/: names resolve at generate time).
  # The GLX shim goes first on the link line, as for the packlab executable (RENDERING.md).
  if(EXISTS ${PROJECT_SOURCE_DIR}/tests/render/test_render_pipelines_pixels.cpp)
    add_executable(test_render_pipelines_pixels ${PROJECT_SOURCE_DIR}/tests/render/test_render_pipelines_pixels.cpp)
    target_link_libraries(test_render_pipelines_pixels PRIVATE
      "-Wl,--no-as-needed" packlab_glx_shim packlab_headless_backend packlab_render packlab_core
      GTest::gtest GTest::gtest_main)
    vtk_module_autoinit(TARGETS test_render_pipelines_pixels MODULES
      VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::RenderingContextOpenGL2
      VTK::RenderingContext2D VTK::ChartsCore VTK::ViewsContext2D)
    gtest_discover_tests(test_render_pipelines_pixels
      PROPERTIES LABELS render ENVIRONMENT "OMP_WAIT_POLICY=passive" ENVIRONMENT_MODIFICATION "DISPLAY=unset:"
      DISCOVERY_TIMEOUT 60)
  endif()
endif()
