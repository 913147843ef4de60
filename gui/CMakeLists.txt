# packlab-gui: Qt 5 + QVTKOpenGLNativeWidget (Debian's VTK Qt module is built against Qt 5;
# RENDERING.md). It uses the render pipelines of core/render, never OSMesa or the GLX shim.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
find_package(VTK 9.1 REQUIRED COMPONENTS GUISupportQt RenderingOpenGL2 InteractionStyle ViewsContext2D
  RenderingContextOpenGL2 ChartsCore RenderingFreeType RenderingAnnotation)

set(CMAKE_AUTOMOC ON)
# Everything but main(), so that the GUI tests drive the same window.
add_library(packlab_gui_lib STATIC
  vtk_canvas.cpp
  packing_document.cpp
  view3d_widget.cpp
  view3d_camera.cpp
  slice_widget.cpp
  slice_overlay.cpp
  slice_export.cpp
  slice_export_dialog.cpp
  chart_widget.cpp
  param_form.cpp
  run_worker.cpp
  scene_panel.cpp
  metrics_panel.cpp
  document_names.cpp
  compare_view.cpp
  study_folder.cpp
  study_runner.cpp
  study_view.cpp
  main_window.cpp
  command_line.cpp
)
target_include_directories(packlab_gui_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The Study tab runs `packlab study`: beside packlab-gui when installed, the build's when built here.
target_compile_definitions(packlab_gui_lib PRIVATE PACKLAB_BUILD_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(packlab_gui_lib PUBLIC packlab_render packlab_core Qt5::Widgets
  VTK::GUISupportQt VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::ViewsContext2D VTK::ChartsCore
  VTK::RenderingContextOpenGL2 VTK::RenderingFreeType VTK::RenderingAnnotation)
vtk_module_autoinit(TARGETS packlab_gui_lib MODULES VTK::GUISupportQt VTK::RenderingOpenGL2 VTK::InteractionStyle
  VTK::ViewsContext2D VTK::ChartsCore VTK::RenderingContextOpenGL2 VTK::RenderingFreeType VTK::RenderingContext2D)

add_executable(packlab-gui main.cpp)
target_link_libraries(packlab-gui PRIVATE packlab_gui_lib)
install(TARGETS packlab-gui RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# GUI tests (label gui): QTest drives the window under Xvfb (Qt's offscreen platform has no GL;
# RENDERING.md). One CTest test per test function, one X server at a time.
if(PACKLAB_BUILD_TESTS)
  enable_testing()
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  find_program(PACKLAB_XVFB_RUN xvfb-run REQUIRED)
  set(_gui_tests "${PROJECT_SOURCE_DIR}/tests/gui")
  set(_gui_plugins "${PROJECT_BINARY_DIR}/tests/gui/plugins")
  packlab_add_plugin(gui_test_radius_plugin "${_gui_tests}/fixtures/radius_metric.cpp"
    OUTPUT_DIRECTORY "${_gui_plugins}" NO_INSTALL)
  add_executable(test_gui "${_gui_tests}/test_gui.cpp")
  target_link_libraries(test_gui PRIVATE packlab_gui_lib Qt5::Test)
  target_compile_definitions(test_gui PRIVATE PACKLAB_BINARY_DIR="${PROJECT_BINARY_DIR}" PACKLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PACKLAB_GUI_TEST_PLUGIN_DIR="${_gui_plugins}" PACKLAB_TEST_PLUGIN_ROOT="${PROJECT_BINARY_DIR}/tests/plugins")
  add_dependencies(test_gui gui_test_radius_plugin coordination voronoi vem packlab_test_plugins packlab)
  # The Study tab's tests run the real packlab study over the quick scene (its four metrics).
  add_executable(test_gui_study "${_gui_tests}/test_gui_study.cpp")
  target_link_libraries(test_gui_study PRIVATE packlab_gui_lib Qt5::Test)
  target_compile_definitions(test_gui_study PRIVATE PACKLAB_BINARY_DIR="${PROJECT_BINARY_DIR}" PACKLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_gui_study packlab vem pore_size density_fluctuation voronoi coordination)
  # RENDERING.md: OSMesa or the GLX shim in the GUI would capture its GL calls on a desktop with a
  # vendor driver. ldd lists every library the executable loads, directly or through others.
  add_test(NAME gui.links_no_osmesa
    COMMAND bash -c "! ldd \"$<TARGET_FILE:packlab-gui>\" | grep -E -i 'osmesa|glx_shim'")
  set_tests_properties(gui.links_no_osmesa PROPERTIES LABELS gui)
  foreach(_case opens_a_packing_in_3d hidden_3d_view_draws_when_shown slice_follows_the_slider picks_a_particle computes_a_metric_with_a_chart
          scene_form_refuses_invalid_values runs_a_tiny_scene_to_the_end runs_a_plain_scene cancel_stops_within_a_second
          cancel_while_refining_says_what_the_checkpoint_holds gui_run_writes_what_packlab_run_writes
          resumes_a_stopped_run_folder rerun_into_a_finished_folder_closes_its_old_packing every_pane_fits_at_1024x768
          slice_keeps_the_zoom_and_its_scale_bar view3d_fits_the_box_and_outlines_the_pick
          slice_picks_a_particle_like_3d slice_exports_at_a_chosen_size slice_exports_svg_and_pdf_from_the_dialog view3d_draws_fewer_spheres_while_dragging
          opens_every_packing_format live_run_keeps_the_users_view closing_during_a_run_stops_it corrupt_file_keeps_the_packing compares_two_packings
          compares_vem_histories_of_run_folders compare_marks_each_runs_own_stages
          compares_a_metric_by_name_before_it_has_results exports_the_view_as_png colours_by_coordination
          compare_shows_packings_at_once_named_by_folder packing_chooser_names_by_folder
          compare_chart_has_one_style_a_legend_outside_and_error_bars
          history_chart_marks_stage_kinds_and_draws_one_stage_quietly a_run_draws_its_first_stage_without_vtk_warnings
          run_progress_counts_every_stage_and_the_log_shows_cycle_lines
          view3d_colour_bar_on_a_background_and_a_one_species_legend slice_legend_names_one_species
          colour_bar_fits_integer_and_single_values plugin_on_the_path_shows_up colours_by_a_plugins_per_particle_series
          broken_plugins_keep_the_window screenshot_for_the_readme)
    add_test(NAME gui.${_case}
      COMMAND ${PACKLAB_XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:test_gui> ${_case})
    set_tests_properties(gui.${_case} PROPERTIES LABELS gui TIMEOUT 300 RESOURCE_LOCK xvfb
      ENVIRONMENT "OMP_WAIT_POLICY=passive;QT_QPA_PLATFORM=xcb;XDG_CONFIG_HOME=${PROJECT_BINARY_DIR}/tests/gui/config")
  endforeach()
  foreach(_case opens_a_study_folder opens_a_run_from_a_study_row watches_a_study_run_from_the_command_line
          starts_stops_and_resumes_a_study
          closing_during_a_study_asks_and_stops_it destroying_the_window_stops_its_study screenshots_of_the_study_tab)
    add_test(NAME gui.study.${_case}
      COMMAND ${PACKLAB_XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:test_gui_study> ${_case})
    set_tests_properties(gui.study.${_case} PROPERTIES LABELS gui TIMEOUT 600 RESOURCE_LOCK xvfb
      ENVIRONMENT "OMP_WAIT_POLICY=passive;QT_QPA_PLATFORM=xcb;XDG_CONFIG_HOME=${PROJECT_BINARY_DIR}/tests/gui/config")
  endforeach()
  # docs/gui.md's cancel measurement, run as the docs say (one trial on the quick scene): the
  # script runs and reports; the latency itself is not asserted.
  add_test(NAME gui.bench_cancel_smoke
    COMMAND bash ${PROJECT_SOURCE_DIR}/bench/gui_cancel.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/scenes/quick.toml 1)
  set_tests_properties(gui.bench_cancel_smoke PROPERTIES LABELS gui TIMEOUT 300 RESOURCE_LOCK xvfb
    PASS_REGULAR_EXPRESSION "cancel latency over 1 trials: median [0-9]+ ms" FAIL_REGULAR_EXPRESSION "FAIL")
endif()
