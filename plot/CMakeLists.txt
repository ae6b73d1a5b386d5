# Pictures of a results folder (maps, trajectories, error, tracking) and of a comparison of
# variants, drawn with cairo and written as PNG and SVG.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(flockmap_plot
  src/axes.cpp
  src/canvas.cpp
  src/colour_map.cpp
  src/compare_figure.cpp
  src/csv_table.cpp
  src/error_figure.cpp
  src/heat_map.cpp
  src/legend.cpp
  src/maps_figure.cpp
  src/plot_results.cpp
  src/raster.cpp
  src/results_data.cpp
  src/results_error.cpp
  src/run_label.cpp
  src/simplify.cpp
  src/tracking_figure.cpp
  src/trajectories_figure.cpp
)
target_include_directories(flockmap_plot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(flockmap_plot
  PUBLIC flockmap::scenario
  PRIVATE PkgConfig::CAIRO fmt::fmt flockmap::warnings)
add_library(flockmap::plot ALIAS flockmap_plot)
