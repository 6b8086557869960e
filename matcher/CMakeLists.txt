# matcher/: the thesis's matching pipeline, one stage per file pair. Takes plain arrays,
# returns plain data; includes nothing of codec/ or format/. Links Eigen, CGAL, nanoflann.
add_library(mc_matcher
  surface.cpp
  surface_distance.cpp  # corpus/bench: exact surface distances (mcbench, tests)
  closest_point.cpp     # codec predictor: exact closest points on a surface
  # preprocess (thesis ch. 2): begin
  manifold.cpp
  preprocess.cpp
  # preprocess: end
  # matcher-I (thesis ch. 3): begin
  voxelize.cpp
  gabor_descriptors.cpp
  curvature.cpp
  seed_points.cpp
  # matcher-I: end
  # matcher-II (thesis ch. 4): begin
  patch_extract.cpp
  icp.cpp
  nonrigid_fit.cpp  # codec predictor: images of deforming components
  parameterize.cpp
  laplacian_align.cpp
  patch_map.cpp
  patch_error.cpp
  pair_validate.cpp
  patch_pair.cpp
  # matcher-II: end
  # matcher-III (thesis ch. 5-7): begin
  patch_sync.cpp
  global_match.cpp
  # matcher-III: end
)
target_link_libraries(mc_matcher PUBLIC mc_base Eigen3::Eigen PRIVATE mc_warnings CGAL::CGAL
  nanoflann::nanoflann Threads::Threads)
target_include_directories(mc_matcher PUBLIC ${PROJECT_SOURCE_DIR})
